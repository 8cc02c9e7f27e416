#pragma once

#include "hm/core/corner_detector.h"
#include "hm/core/field_model.h"
#include "hm/core/imageset.h"
#include "hm/core/radial_fit.h"
#include "hm/core/result.h"
#include "hm/core/robot_config.h"
#include "hm/core/sim_truth.h"

#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <vector>

namespace hm {

/// What the head angles and the nominal model predict for one view of a sweep.
struct CornerPrediction {
    bool visible = false;
    Eigen::Vector2d pixel = Eigen::Vector2d::Zero();
    std::array<Eigen::Vector2d, 2> arm_dir_px{Eigen::Vector2d::UnitX(), Eigen::Vector2d::UnitY()};
};

CornerPrediction predictCorner(const CameraView &view, const Placement &placement,
                               const Junction &corner);

/// Follows one L corner through the views of a sweep: the views are matched in the order given;
/// each view's detection is the L whose pixel lies nearest the prediction corrected by the offset
/// seen in the nearest already-matched view (the offset grows smoothly with the lens and servo
/// errors), and whose arms point the predicted ways. Returns per view the index of the matched
/// detection or -1 when the corner was lost there.
std::vector<int> trackCorner(const std::vector<std::vector<DetectedJunction>> &detections,
                             const std::vector<CornerPrediction> &predictions,
                             double gate_px = 80.0);

/// The radial-sweep views of one camera in an image set, measured: detection, tracking, arms
/// matched to the field arms. Problems (lost corner, unreadable frame) are listed by frame and the
/// view is left out. A set may hold several sweeps (the robot put down again, elsewhere or at the
/// same spot): `frames` then picks one sweep's frames (indices into set.frames, from
/// radialSweeps); empty, every radial-sweep frame of the camera is measured as one sweep.
struct RadialSweepMeasurement {
    std::vector<RadialObservation> views;
    std::vector<std::string> problems;
    Junction corner; ///< the field corner the sweep centred
    int frames = 0;  ///< radial-sweep frames measured (of that camera, of that sweep)
};

Result<RadialSweepMeasurement> measureRadialSweep(const ImageSet &set, CameraId camera,
                                            const FieldModel &field, int sweep_id,
                                            const Intrinsics &nominal,
                                            const HeadGeometry &geometry = HeadGeometry::naoNominal(),
                                            const std::vector<std::size_t> &frames = {});

/// One put-down of the robot for a radial sweep: the nominal placement it recorded and its
/// frames of one camera (indices into set.frames, in set order).
struct RadialSweepFrames {
    Placement placement;
    std::vector<std::size_t> frames;
};

/// The radial sweeps of one camera in a set, in the order taken. A sweep is that camera's
/// radial-sweep frames from one put-down of the robot, so it has one put-down error. A put-down
/// ends where a frame (of any camera or purpose) records another placement than the frame before
/// it that records one: a later sweep at the same spot (A, B, A) is a sweep of its own. Fails
/// naming the first radial-sweep frame that records no placement.
Result<std::vector<RadialSweepFrames>> radialSweeps(const ImageSet &set, CameraId camera);

/// Exact observations of a simulated sweep with Gaussian pixel noise sigma_px (corner and each
/// arm point across the line), from the truth's true view; readings carry the truth's encoder
/// noise. For tests and benchmarks that separate the fit from the detector.
std::vector<RadialObservation> simulateRadialObservations(const SimTruth &truth,
                                                          const FieldModel &field, CameraId camera,
                                                          const Junction &corner,
                                                          const std::vector<HeadAngles> &commands,
                                                          double sigma_px, std::uint64_t seed);

/// The L junction whose nominal prediction lies nearest the image centre of this view (a radial
/// sweep's centred view shows the corner it sweeps). measureRadialSweep takes the nearest over all
/// of a camera's views, so the centred view may come anywhere in the set.
std::optional<Junction> sweepTarget(const FieldModel &field, const CameraView &first_view,
                                    const Placement &placement);

/// The intrinsic adjust of one camera from radial sweeps.
struct CameraIntrinsicResult {
    CameraId camera = CameraId::Bottom;
    RadialModelChoice choice;
    int frames = 0;                    ///< radial-sweep frames of this camera
    int sweeps = 0;                    ///< nominal placements they were taken from, over all sets
    std::vector<std::string> problems; ///< lost corners, unreadable frames
};

/// The intrinsic adjust from image sets: every radial-sweep frame of each camera measured
/// (each nominal placement of each set one sweep), both models fitted and cross-validated per camera, the chosen lens
/// written into the configuration (over `existing`, keeping everything else). Starts from the
/// existing configuration's pinhole when it has one for the frame size, else the nominal Nao V6.
struct IntrinsicCalibration {
    RobotConfig config;
    std::vector<CameraIntrinsicResult> cameras;
    std::vector<std::string> problems;
};

/// `only` restricts the fit to one camera (the other camera's lens in `existing` is kept);
/// `digests`, when given, supplies digests already computed in this run.
Result<IntrinsicCalibration> calibrateIntrinsics(
    const std::vector<std::string> &dirs, const std::optional<RobotConfig> &existing,
    const std::function<void(int, int)> &progress = {},
    const std::optional<CameraId> &only = std::nullopt, ImageSetDigests *digests = nullptr);

} // namespace hm
