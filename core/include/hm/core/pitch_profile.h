#pragma once

#include "hm/core/camera_model.h"
#include "hm/core/nao_head.h"
#include "hm/core/robot_config.h"

#include <Eigen/Core>

namespace hm {

/// p(t) = sum c_j t^j with t = (x - centre) / scale.
double evaluateProfilePolynomial(const PitchProfile &profile, double x);

/// The profile's basis at x: t^0, t^1, ... (one per coefficient), t = (x - centre) / scale, so
/// that the polynomial is coefficients . basis and its variance basis^T C basis.
Eigen::VectorXd profileBasis(const PitchProfile &profile, double x);

/// Standard error of the profile polynomial at x: from the coefficients' covariance when the
/// profile holds it, else from their standard errors alone (an approximation that leaves out
/// their correlation).
double profileStdErrorAt(const PitchProfile &profile, double x);

/// The head pitch the camera really has for a sensor reading (AngleCorrection form).
double correctedPitchRad(const PitchProfile &profile, double reading_rad);

/// Angle of a distorted pixel's ray below the camera's optical axis, measured in the camera's
/// vertical plane (the paper's pixel angle: atan of the ideal normalised y).
Result<double> pixelAngleBelowAxisRad(const CameraModel &lens, const Eigen::Vector2d &pixel);

/// The camera as calibrated: nominal head chain, the profile's corrected pitch and height offset,
/// the mount's roll and tilt beyond the nominal (MountCorrection) and the lens. The mount's tilt
/// is part of the profile's correction: the camera turns by it about its own centre, by the rest
/// about the neck. Only for the AngleCorrection form (it is a pose); see triangulate() for both.
CameraView adjustedView(const HeadGeometry &nominal, CameraId camera, const HeadAngles &reading,
                        const CameraModel &lens, const PitchProfile &profile,
                        const MountCorrection &mount = {});

/// The lens calibration a configuration holds for a camera at this image size, or null (config
/// may be null).
const LensCalibration *calibratedLens(const RobotConfig *config, CameraId camera, int width, int height);

/// The lens a configuration calibrated for a camera at this image size, with the pitch sweep's
/// fy where the extrinsic fit refined it (LensCalibration::inUse), else the nominal Nao V6
/// pinhole (config may be null).
CameraModel configuredLens(const RobotConfig *config, CameraId camera, int width, int height);

/// The same lens as the intrinsic fit left it, without the sweep's fy: what the extrinsic fit
/// starts from.
CameraModel intrinsicFitLens(const RobotConfig *config, CameraId camera, int width, int height);

/// The camera as a configuration calibrated it, at a head reading: its lens, its angle-correction
/// profile (pitch and height) and its mount's roll and tilt, each where the configuration holds it (a
/// polynomial-form profile is not a pose: the reading is taken as it is).
CameraView calibratedView(const RobotConfig &config, CameraId camera, const HeadAngles &reading,
                          int width, int height,
                          const HeadGeometry &nominal = HeadGeometry::naoNominal());

/// Ground point of a pixel with a calibrated profile of either form. For the paper's polynomial
/// form, the distance from the camera's foot point is P(alpha) along the pixel's bearing.
/// The mount's roll turns the pixel's ray in either form; its tilt (adjustedView) counts in the
/// angle-correction form.
GroundPoint triangulate(const HeadGeometry &nominal, CameraId camera, const HeadAngles &reading,
                        const CameraModel &lens, const PitchProfile &profile,
                        const Eigen::Vector2d &pixel, const MountCorrection &mount = {});

} // namespace hm
