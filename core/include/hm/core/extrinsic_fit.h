#pragma once

#include "hm/core/camera_model.h"
#include "hm/core/field_model.h"
#include "hm/core/imageset.h"
#include "hm/core/nao_head.h"
#include "hm/core/result.h"
#include "hm/core/robot_config.h"

#include <array>
#include <functional>
#include <optional>
#include <string>
#include <vector>

namespace hm {

/// Line crossings found on the centre column of one pitch-sweep frame.
struct SweepFrame {
    int frame = -1; ///< index in the image set
    CameraId camera = CameraId::Bottom;
    HeadAngles reading;
    double camera_height_mm = 0.0;
    Eigen::Vector2d foot_robot_mm = Eigen::Vector2d::Zero(); ///< camera centre on the ground
    std::vector<double> v_px;            ///< detected (distorted) rows
    std::vector<double> pixel_angle_rad; ///< each row's angle below the optical axis
    /// Each row's angle change per pixel of the lens's fy and of its v0 (rad / px), and its ray's
    /// bearing and depression change per pixel of u0 (the scanned column is then not the centre
    /// column): how the lens's own uncertainty reaches the fit (ExtrinsicOptions::lens_std_px).
    std::vector<double> pixel_angle_dfy, pixel_angle_dv0;
    std::vector<double> ray_bearing_du0, ray_depression_du0;
};

/// The measurement of one pitch sweep (one robot placement).
struct SweepMeasurement {
    std::string set_dir;
    Placement nominal_placement;
    std::vector<SweepFrame> frames;
    int frames_without_lines = 0;
    std::vector<std::string> warnings;

    std::size_t points() const;
};

/// Lenses to turn pixels into angles: nominal pinholes unless a calibration says better.
struct SweepLenses {
    CameraModel top;
    CameraModel bottom;
    const CameraModel &lens(CameraId id) const { return id == CameraId::Top ? top : bottom; }
};

/// Finds the line crossings of the centre column in every pitch-sweep frame of a set. Fails when
/// the set has no pitch-sweep frames or no nominal placement, or when more than 60 % of its
/// frames show no line (the view ahead blocked, or bare carpet).
Result<SweepMeasurement> measurePitchSweep(const ImageSet &set, const SweepLenses &lenses,
                                           const HeadGeometry &nominal,
                                           const std::function<void(int, int)> &progress = {});

struct ExtrinsicOptions {
    int max_degree = 6;                 ///< highest polynomial degree cross-validation may pick
    double search_xy_mm = 200.0;        ///< placement search half-width around the nominal spot
    double search_heading_rad = 0.1745; ///< 10 degrees
    int folds = 5;                      ///< cross-validation folds (by frame)
    std::optional<int> degree;          ///< force a degree instead of cross-validating
    std::optional<PitchProfile::Form> form; ///< force a form
    /// Standard errors of each camera's lens fy, v0 and u0 (px; [bottom, top][fy, v0, u0]), from
    /// its calibration. The fit takes the lens as given; what these errors would move it by is
    /// added to the covariance of everything it estimates (a principal point 1 px off turns every
    /// ray by 1 / f: v0's the profile takes up, u0's the mount yaw and the heading). 0: the lens
    /// is exact (the nominal lens's errors are not known).
    std::array<std::array<double, 3>, 2> lens_std_px{};
    /// One servo turns both cameras, so their pitch corrections differ by the mounts' tilts, a
    /// constant: where both cameras were swept over the same readings, their profiles' slopes are
    /// tied to agree within this standard deviation (rad per rad; the model's mount errors bend
    /// each camera's profile by up to ~0.1 deg over a sweep). The top camera's sweep, which sees
    /// the ground far ahead where the bottom camera looks at the robot's feet, then steadies the
    /// bottom camera's steep end, and the bottom's sweep the top's far end. 0: independent profiles.
    double servo_tie_slope_std = 0.003;
    /// Refine each calibrated lens's fy (lens_std_px's fy above 0) from the sweep and combine it
    /// with the lens's own (ExtrinsicFit::lens_fy_px); else the lens's fy is taken as given.
    bool refine_lens_fy = true;
    /// Where both cameras were swept over common readings, split each camera's correction into
    /// its mount's tilt (+-half the profiles' difference) and the servo's error, so that the
    /// camera's centre moves with the servo's part only (ExtrinsicFit::mount_tilt_rad).
    bool split_mount_tilts = true;
};

/// One row of the cross-validation table.
struct ProfileCandidate {
    PitchProfile::Form form = PitchProfile::Form::AngleCorrection;
    int degree = 0;
    double cv_mean_pct = 0.0; ///< held-out mean |distance error| in percent
    double cv_max_pct = 0.0;
    /// Angle form: held-out RMS angle residual per camera (bottom, top), degrees; -1 where the
    /// camera was not swept or for the polynomial form. Each camera's degree is chosen on it.
    std::array<double, 2> cv_rms_deg{-1.0, -1.0};
};

/// One observation after the fit.
struct SweepResidual {
    int set = 0;
    int frame = -1;
    CameraId camera = CameraId::Bottom;
    double reading_pitch_rad = 0.0;
    double alpha_rad = 0.0;        ///< equivalent angle (reading + nominal tilt + pixel angle)
    double true_distance_mm = 0.0; ///< from the camera foot to the associated line (refined placement)
    double fitted_distance_mm = 0.0;
    double raw_distance_mm = 0.0;  ///< nominal kinematics, no profile
    std::string element;           ///< the field line it was associated with
    double residual_rad = 0.0;     ///< angle residual: the line's true depression minus the fit's
    bool outlier = false;
};

struct ExtrinsicFit {
    std::vector<Placement> placements; ///< refined, one per sweep (heading includes the yaw error)
    double height_offset_mm = 0.0;
    /// Standard errors of each placement (x mm, y mm, heading rad) and of the height offset, from
    /// the joint system of placements, height and profile (clustered by frame); empty / 0 when it
    /// is singular.
    std::vector<std::array<double, 3>> placement_std;
    double height_offset_std_mm = 0.0;
    /// The cameras' mount roll and yaw beyond the nominal (bottom, top; radians), estimated with
    /// the profile so that lines met obliquely are not misread: a rolled camera's centre column
    /// looks sideways away from the image centre. The bottom camera's yaw is in the placement's
    /// heading (0 here); the top's is relative to it. Standard errors beside them; 0 for a camera
    /// not swept.
    std::array<double, 2> mount_roll_rad{0.0, 0.0}, mount_yaw_rad{0.0, 0.0};
    std::array<double, 2> mount_roll_std_rad{0.0, 0.0}, mount_yaw_std_rad{0.0, 0.0};
    /// Each mount's tilt beyond the nominal (bottom, top; radians), part of its camera's pitch
    /// correction that turns the camera about its own centre rather than the neck
    /// (ExtrinsicOptions::split_mount_tilts): +-half their difference, which the two profiles
    /// show; their common part is not seen apart from the servo's error and stays 0, with the
    /// standard error of a mount's tolerance over sqrt(2). Zero where not split.
    std::array<double, 2> mount_tilt_rad{0.0, 0.0}, mount_tilt_std_rad{0.0, 0.0};
    PitchProfile::Form form = PitchProfile::Form::AngleCorrection; ///< chosen by cross-validation
    /// Degree of the chosen bottom profile (else the top's); each camera's own degree is in its
    /// profile: the angle form picks it per camera, the polynomial form one for both.
    int degree = 0;
    /// The chosen profile per camera (present for each camera the sweeps saw).
    std::optional<PitchProfile> top, bottom;
    /// Both forms at their best degree, for the report.
    std::optional<PitchProfile> top_angle, bottom_angle, top_polynomial, bottom_polynomial;
    /// Top/bottom offset in pitch from the sweep (nominal offset minus the top's extra
    /// correction), when both cameras were swept.
    std::optional<double> offset_pitch_rad;
    /// Each calibrated lens's fy as the sweep alone sees it: px beyond the lens's, and its standard
    /// error (bottom, top; 0 where not refined, ExtrinsicOptions::refine_lens_fy): the larger of
    /// the frames' scatter and the lines' (each field element left out in turn).
    std::array<double, 2> lens_fy_sweep_px{0.0, 0.0}, lens_fy_sweep_std_px{0.0, 0.0};
    /// The frames' scatter alone, the noise floor: more than five of these (with the lens's own)
    /// between the sweep's fy and the lens's, and one of the two is wrong; the lens's stays.
    std::array<double, 2> lens_fy_sweep_frames_std_px{0.0, 0.0};
    /// Covariance of the sweep's two fy shifts, px^2 (0 unless both are refined): the sweep sees
    /// both cameras through one placement and height, so their errors go together.
    double lens_fy_sweep_cov_px2 = 0.0;
    /// The fy the fit used, px beyond the lens's: the sweep's and the lenses' own combined as one
    /// linear system (the sweep's shifts correlated, the lenses' independent), and its standard
    /// error (0 where not refined). The profile, placement and mounts are those of lenses with
    /// this fy.
    std::array<double, 2> lens_fy_px{0.0, 0.0}, lens_fy_std_px{0.0, 0.0};
    double offset_pitch_std_rad = 0.0;
    /// Covariance of each angle-form profile's coefficients (bottom, top; empty for a camera not
    /// swept or when the system is singular), with the placement's, the lens's and the mounts'
    /// uncertainty; the correction's standard error at a reading is angleProfileStdRad.
    std::array<Eigen::MatrixXd, 2> angle_profile_covariance;
    /// The part of it the lens's fy, v0 and u0 errors make (ExtrinsicOptions::lens_std_px; zero-sized
    /// or zero for a lens taken as exact).
    std::array<Eigen::MatrixXd, 2> angle_profile_lens_covariance;
    /// The part the model's leaving out of the cameras' mount tilt and of the bottom camera's
    /// mount yaw makes, at a Nao's mount tolerance (1 deg each): the tilt turns the ray as the
    /// servo's constant error does but does not move the camera centre about the neck; the
    /// bottom camera's yaw turns its rays by an amount that changes with the head's pitch, which
    /// the heading carries only on average.
    std::array<Eigen::MatrixXd, 2> angle_profile_mount_covariance;
    /// Per camera, the angle-form profiles at the other degrees whose held-out residuals are not
    /// significantly worse than the chosen one's (paired over frames, within two standard
    /// errors): the data cannot tell them apart, and angleProfileStdRad counts their spread.
    std::array<std::vector<PitchProfile>, 2> angle_profile_rivals;
    std::vector<ProfileCandidate> candidates;
    std::vector<SweepResidual> residuals;
    /// Line points left out where two paints lie too close along the ray to be told apart.
    int crowded_points = 0;
    double rms_residual_mm = 0.0;
    double rms_residual_rad = 0.0;
    int points = 0;
    int outliers = 0;
    double condition_number = 0.0;
    std::string stop_reason;
    std::vector<std::string> warnings;
};

/// Standard error (radians) of the fitted angle correction of `camera` at a head pitch reading:
/// the noise's and the lens's part from angle_profile_covariance and the spread of
/// angle_profile_rivals; 0 when the fit has no covariance for that camera.
double angleProfileStdRad(const ExtrinsicFit &fit, CameraId camera, double reading_rad);
/// The lens's part of it alone (angle_profile_lens_covariance): what the lens's fy, v0 and u0
/// errors move the correction by.
double angleProfileLensStdRad(const ExtrinsicFit &fit, CameraId camera, double reading_rad);
/// Standard error of the correction's change from one reading to another, p(to) - p(from):
/// what the top/bottom offset, which differences the bottom profile between the two cameras'
/// readings, inherits from it. 0 when the fit has no covariance for that camera.
double angleProfileChangeStdRad(const ExtrinsicFit &fit, CameraId camera, double from_rad, double to_rad);
/// The mounts' part alone (angle_profile_mount_covariance).
double angleProfileMountStdRad(const ExtrinsicFit &fit, CameraId camera, double reading_rad);

/// Where over its swept range a camera's angle correction is least certain.
struct ProfileUncertainty {
    double max_std_rad = 0.0;
    double at_reading_rad = 0.0;
};
std::optional<ProfileUncertainty> angleProfileWorstStd(const ExtrinsicFit &fit, CameraId camera);
/// The same for the lens's part alone, the mounts' part alone, and for the rest (the sweep's
/// noise and rival degrees: what more frames would shrink).
std::optional<ProfileUncertainty> angleProfileLensWorstStd(const ExtrinsicFit &fit, CameraId camera);
std::optional<ProfileUncertainty> angleProfileMountWorstStd(const ExtrinsicFit &fit, CameraId camera);
std::optional<ProfileUncertainty> angleProfileSweepWorstStd(const ExtrinsicFit &fit, CameraId camera);

/// Each swept camera's degree of the chosen profile, for a summary line:
/// ", bottom degree 3, top degree 2".
std::string profileDegrees(const ExtrinsicFit &fit);

/// Fits the pitch profile jointly with each sweep's placement (docs/extrinsic.md): a coarse grid
/// over placements around the nominal one, each scored by the best constant pitch bias, then a
/// robust Levenberg–Marquardt over placement, camera height, the cameras' mount roll and yaw and
/// the profile (QR on the linearised system); line association and outlier rejection are redone
/// at every step. Form and degree by cross-validation on held-out frames.
Result<ExtrinsicFit> fitExtrinsic(const std::vector<SweepMeasurement> &sweeps,
                                  const FieldModel &field, const HeadGeometry &nominal,
                                  const ExtrinsicOptions &options = {});


} // namespace hm
