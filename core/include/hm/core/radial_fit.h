#pragma once

#include "hm/core/camera_model.h"
#include "hm/core/nao_head.h"
#include "hm/core/result.h"

#include <Eigen/Core>

#include <array>
#include <string>
#include <vector>

namespace hm {

/// A field junction other than the swept corner seen in the same frame: known field position,
/// detected (distorted) pixel.
struct RadialLandmark {
    Eigen::Vector2d field_mm = Eigen::Vector2d::Zero();
    Eigen::Vector2d px = Eigen::Vector2d::Zero();
    double sigma_px = 0.5;
};

/// One view of the radial sweep (docs/intrinsic.md): an L corner of known field position seen at head
/// angles read from the servos, with its detected pixel and the traced centre lines of its arms.
struct RadialObservation {
    std::string frame;            ///< where it came from, for messages
    int sweep = 0;                ///< views of one sweep share the robot's placement and servos
    CameraId camera = CameraId::Bottom;
    HeadAngles head;              ///< sensor reading
    Placement nominal_placement;  ///< where the robot was meant to stand
    Eigen::Vector2d corner_field_mm = Eigen::Vector2d::Zero();
    std::array<Eigen::Vector2d, 2> arm_field_dir{Eigen::Vector2d::UnitX(), Eigen::Vector2d::UnitY()};
    Eigen::Vector2d corner_px = Eigen::Vector2d::Zero(); ///< detected, distorted
    double corner_sigma_px = 0.3;                        ///< detector's own standard error
    /// Detected centre-line points of each arm (distorted px), arm i along arm_field_dir[i].
    std::array<std::vector<Eigen::Vector2d>, 2> arm_px;
    /// Other junctions of the field in the same frame. The swept corner alone cannot tell the
    /// focal length fy from the servo's pitch scale (both stretch its image rows with the pitch
    /// reading); two ground points at different distances in one image can, and they put data
    /// where the swept corner cannot be brought (the head's pitch limits).
    std::vector<RadialLandmark> landmarks;
};

/// How well a set of views covers the image (the r^4 and r^8 terms need the outer radii).
struct RadialCoverage {
    double score = 0.0;               ///< fraction of (radius ring x sector) cells holding a view, 0..1
    double max_radius_fraction = 0.0; ///< largest view radius / image corner radius
    int outer_views = 0;              ///< views beyond 70 % of the corner radius
    std::vector<std::string> warnings;
};

RadialCoverage radialCoverage(const std::vector<Eigen::Vector2d> &pixels, const Intrinsics &in);

/// Head angles of a radial sweep for an L corner at p_robot_mm (robot frame): first the corner on
/// the image centre, then rings of radii out to near the image corners, eight directions each
/// (both axes, both signs, the diagonals). Uses the camera model the caller believes (nominal
/// before any calibration). Shots the head cannot reach are skipped; fails when none remain.
Result<std::vector<HeadAngles>> planRadialSweep(const HeadGeometry &geometry,
                                                const CameraModel &model, CameraId camera,
                                                const Eigen::Vector3d &p_robot_mm);

struct RadialFitOptions {
    DistortionModel model = DistortionModel::PerAxisRadial;
    CameraId camera = CameraId::Bottom;
    /// Starting pinhole (nominal, or the configuration's); also gives the image size.
    Intrinsics initial;
    /// Nominal kinematics: the camera pose of each view follows from it and the head angles.
    HeadGeometry geometry = HeadGeometry::naoNominal();
    /// Prior standard deviation of the per-view head-angle corrections: the joint encoders'
    /// noise (a Nao's 12-bit encoders resolve about 0.09 deg). The servo's slow pitch error is
    /// a per-sweep quartic of the reading; a looser prior would let every view's correction
    /// swallow its corner, which then says nothing about the lens.
    double view_angle_prior_rad = 0.0026; // 0.15 deg
    int max_alternations = 30;
    /// The alternation counts as stalled once a round lowers the cost by less than this
    /// fraction: it converges linearly (each round undoes part of the coupling between lens and
    /// pinhole it cannot see), so the joint refinement finishes from there in a few steps.
    double alternation_tolerance = 0.02;
    int max_lm_iterations = 300;
    /// Use the arms' traced centre lines (plumb-line information) besides the corner pixel.
    bool use_arms = true;
    /// Arm points kept per arm and view (evenly spaced): enough for the curvature, bounded cost.
    int max_arm_points = 150;
    int min_views = 12;
    /// Prior on the higher distortion terms, as the displacement (px, 1 sigma) each alone may
    /// cause at the image corner: the r^4 term and the highest (r^8, or r^6 for Brown). 0 = none.
    double lens_prior_r4_px = 10.0;
    double lens_prior_top_px = 3.0;
};

/// Residual of a view, for the residual-by-radius plot.
struct RadialResidual {
    std::string frame;
    double radius = 0.0; ///< normalised ideal radius of the corner
    Eigen::Vector2d corner_px = Eigen::Vector2d::Zero();
    Eigen::Vector2d residual_px = Eigen::Vector2d::Zero(); ///< detected - predicted (corner)
    double arm_rms_px = 0.0;
};

/// A fitted lens with what it took and how sure it is.
struct RadialFit {
    DistortionModel model = DistortionModel::PerAxisRadial;
    Intrinsics intrinsics;
    Distortion distortion;
    /// Standard errors of fx, fy, u0, v0 and the distortion terms: per term the largest of the
    /// delete-one-view jackknife (linearised, cluster-robust by view: whatever a view's rows share
    /// -- its head-angle error, the detector's correlated error along a traced line -- counts once
    /// per view, not once per row), the delete-one-region jackknife (views whose corner lands in
    /// one cell of a 4 x 3 and of a 3 x 2 grid over the image left out together: the detector's
    /// error at that place and the servo's at that pitch, which neighbouring views share), with
    /// two or more sweeps the delete-one-sweep jackknife (what all views of one sweep share: its
    /// corner's appearance, the put-down, the servo as its terms leave it) and the textbook error
    /// below. They include what the jointly estimated pose terms (servo profile,
    /// mounts, placement, per-view head corrections) trade against the lens. Not covered: a bias
    /// common to the whole image (a detector bias, a model error), nor the pull of the lens
    /// priors where the data are weak. std_error_basis says which were used
    /// ("view-and-region-jackknife", with "-and-sweep" appended for several sweeps;
    /// "view-jackknife" when the corner fell in too few cells; "iid" with too few views).
    std::array<double, 4> intrinsics_std{0, 0, 0, 0}; ///< fx, fy, u0, v0
    std::array<double, 3> k_u_std{0, 0, 0};
    std::array<double, 3> k_v_std{0, 0, 0}; ///< equals k_u_std for Brown
    /// The textbook errors, (J^T J)^-1 scaled by the residual variance, every row an independent
    /// draw: optimistic when rows of a view share errors (kept for comparison).
    std::array<double, 4> intrinsics_std_iid{0, 0, 0, 0};
    std::array<double, 3> k_u_std_iid{0, 0, 0};
    std::array<double, 3> k_v_std_iid{0, 0, 0};
    std::string std_error_basis;

    int views = 0;
    int arm_points = 0;
    double rms_px = 0.0;          ///< corner residual RMS
    double arm_rms_px = 0.0;      ///< arm point residual RMS (across the line)
    double expected_rms_px = 0.0; ///< what the detector's noise predicts for rms_px
    double condition_number = 0.0; ///< of the column-scaled Jacobian of lens and pinhole terms
    int alternation_iterations = 0;
    double cost_after_alternation = 0.0;
    double cost_after_lm = 0.0;
    double lm_gain = 0.0; ///< cost after alternation / cost after the joint refinement
    int lm_iterations = 0;
    std::string stop_reason;
    double cv_rms_px = -1.0; ///< held-out residual RMS, when cross-validated
    RadialCoverage coverage;
    std::vector<RadialResidual> residuals;
    std::vector<std::string> warnings;

    CameraModel cameraModel() const { return CameraModel(intrinsics, distortion); }
};

/// Zhang's estimation by alternation (docs/intrinsic.md): with the pinhole and poses fixed, the
/// distortion terms are linear (eq. 1) and solved by QR; with the distortion fixed the pinhole
/// (fx, fy, u0, v0) and pose terms are re-estimated; repeated until the cost stops falling, then
/// everything is refined jointly by Levenberg-Marquardt. The pose of each view comes from the
/// nominal kinematics and the head reading, corrected by terms estimated jointly so that the
/// robot's errors do not leak into the lens: per sweep a head yaw and pitch offset, a pitch scale
/// and curvature (servo profile), a camera roll, the placement's x, y and the neck height; per
/// view a small yaw and pitch correction (encoder noise) under a prior. Fails on too few views,
/// a degenerate set, or a distortion that is not monotonic over the image.
Result<RadialFit> fitRadialDistortion(const std::vector<RadialObservation> &views,
                                      const RadialFitOptions &options);

/// Both models, each cross-validated on held-out views (folds by view); the one with the lower
/// held-out residual is chosen. Each fold's fit starts at its model's full solution and is
/// refined by the joint LM alone (the same cost on fewer views: it reaches the fold's own
/// minimum without repeating the alternation).
struct RadialModelChoice {
    RadialFit chosen;
    RadialFit per_axis;
    RadialFit brown;
};
Result<RadialModelChoice> fitRadialChoosingModel(const std::vector<RadialObservation> &views,
                                                 RadialFitOptions options, int folds = 4);

/// Distortion field of a camera at a distorted pixel: distorted - ideal (px).
Result<Eigen::Vector2d> distortionField(const CameraModel &model, const Eigen::Vector2d &px);

/// Difference between two cameras' distortion fields over a grid of the whole image.
struct FieldError {
    double rms_px = 0.0;
    double max_px = 0.0;
    int samples = 0;
};
FieldError distortionFieldError(const CameraModel &estimate, const CameraModel &truth,
                                int grid_step_px = 16);

} // namespace hm
