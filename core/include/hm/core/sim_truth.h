#pragma once

#include "hm/core/camera_model.h"
#include "hm/core/field_model.h"
#include "hm/core/nao_head.h"
#include "hm/core/result.h"

#include <cstdint>
#include <string>
#include <vector>

namespace hm {

/// The servo's pitch error: true pitch = sensor reading + error(reading). Nonlinear in the
/// reading: a polynomial in (reading - centre) plus a sinusoid (gear backlash / gravity load).
struct PitchErrorProfile {
    double centre_rad = 0.0;
    std::vector<double> poly_rad; ///< c0 + c1 d + c2 d^2 + ..., d = reading - centre
    double sine_amplitude_rad = 0.0;
    double sine_period_rad = 1.0;
    double sine_phase_rad = 0.0;

    double errorRad(double reading_rad) const;
};

/// One camera's hidden truth.
struct CameraTruth {
    Intrinsics intrinsics;
    Distortion distortion;
    CameraMount mount; ///< true mount (tilt differs from nominal: that is the top/bottom offset)

    CameraModel model() const { return CameraModel(intrinsics, distortion); }
};

/// Something on the field that is not a field element: another robot or the ball.
struct Distractor {
    enum class Kind { Robot, Ball };
    Kind kind = Kind::Ball;
    Eigen::Vector2d field_xy_mm = Eigen::Vector2d::Zero();
    double size_mm = 100.0; ///< ball diameter, or robot body width
};

/// How the picture is degraded: sensor noise, optical blur, lighting.
struct ImagingTruth {
    double noise_sigma = 2.0;        ///< grey levels (0..255), per channel
    double blur_sigma_px = 0.6;      ///< Gaussian blur of the optics
    double lighting_gradient = 0.15; ///< relative brightness change across the image
    double lighting_angle_rad = 0.5; ///< direction of the gradient in the image
    double vignetting = 0.25;        ///< relative darkening at the image corners
    double carpet_texture = 0.06;    ///< relative amplitude of the carpet's texture
};

/// Everything the simulated robot knows and the fitting code must never read.
struct SimTruth {
    std::string robot_id = "sim-01";
    std::string field_preset = "spl2012";
    Placement placement;         ///< where the robot really stands
    Placement nominal_placement; ///< where the team meant to put it (recorded in sweeps)
    /// Nominal kinematics the robot reports (head angles + these give the recorded camera height).
    HeadGeometry nominal_geometry = HeadGeometry::naoNominal();
    double neck_height_mm = 0.0; ///< true neck height (differs from the nominal one)
    PitchErrorProfile pitch_error;
    double yaw_error_rad = 0.0;       ///< fixed yaw offset of the servo
    double encoder_noise_rad = 0.0;   ///< std dev of the sensor reading's noise
    double pixel_noise_sigma_px = 0.0; ///< std dev of detection noise a test may assume (info)
    CameraTruth top;
    CameraTruth bottom;
    ImagingTruth imaging;
    std::vector<Distractor> distractors;

    /// A nominal Nao V6 on the field's own penalty mark (x < 0) facing the opponent goal, no
    /// errors, no noise.
    static SimTruth nominal(const FieldModel &field);
    /// A plausible random robot on that field: servo pitch error up to ±5° and nonlinear,
    /// placement error up to 150 mm and 5° from the nominal spot, realistic Nao V6 lens
    /// distortion, mount errors, neck height error, noise. Deterministic per seed.
    static SimTruth random(std::uint64_t seed, const FieldModel &field);

    const CameraTruth &camera(CameraId id) const { return id == CameraId::Top ? top : bottom; }
    /// The true geometry: nominal chain with the true neck height and true mounts.
    HeadGeometry trueGeometry() const;
    /// Sensor reading -> true joint angles.
    HeadAngles trueAngles(const HeadAngles &reading) const;
    /// The camera's true pose and lens.
    CameraView trueView(CameraId camera, const HeadAngles &reading) const;
    /// Top/bottom offset that the closed-loop centring would measure: bottom tilt - top tilt.
    double offsetPitchRad() const;
    /// Top/bottom yaw offset that a perfect centring loop measures with the cameras at these head
    /// readings: how far each camera's mount turns its optical axis's ground bearing from the
    /// nominal chain's, bottom minus top. A mount's yaw is about the head's vertical axis, so once
    /// the head pitches it turns the axis's bearing by about cos(tilt) / cos(tilt + pitch) of
    /// itself (0.78 for the bottom camera at a reading of -28 deg): the difference of the mounts'
    /// yaws only where both factors are near 1.
    double offsetYawRad(const HeadAngles &bottom_reading, const HeadAngles &top_reading) const;
    /// A camera's true mount minus the nominal chain's: its tilt, roll and yaw errors (and offset).
    CameraMount mountError(CameraId camera) const;
    /// The pitch correction a perfect extrinsic fit finds for a camera at a head pitch reading
    /// (the angle-correction form): the servo's pitch error there plus the camera's tilt error.
    double trueCorrectionRad(CameraId camera, double reading_rad) const;
    /// How far a lens model puts a pixel's ray from where the camera's true lens does: the
    /// model's angle right of and below the optical axis minus the truth's (rad). A principal
    /// point 1 px off turns the rays by about 1/f; a pitch profile fitted through that lens takes
    /// up the vertical part, and a top/bottom offset measured through it both cameras' parts.
    Eigen::Vector2d lensAngleErrorRad(CameraId camera, const CameraModel &lens,
                                      const Eigen::Vector2d &pixel) const;
    /// The same robot put down at another nominal placement: the put-down error (nominal to
    /// true, in the robot's own frame) comes along, as it would with the same person placing it.
    SimTruth putDownAt(const Placement &nominal) const;
};

Result<SimTruth> readTruth(const std::string &path);
Status writeTruth(const std::string &path, const SimTruth &truth);

} // namespace hm
