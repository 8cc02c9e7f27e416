#pragma once

#include "hm/core/camera_model.h"
#include "hm/core/field_model.h"
#include "hm/core/imageset.h"
#include "hm/core/nao_head.h"
#include "hm/core/result.h"
#include "hm/core/robot_config.h"

#include <opencv2/core/mat.hpp>

#include <array>
#include <optional>
#include <vector>

namespace hm {

/// A field mark (penalty cross, centre mark) found in an image.
struct MarkDetection {
    Eigen::Vector2d pixel = Eigen::Vector2d::Zero(); ///< intensity-weighted centre, distorted px
    double area_px = 0.0;
};

/// Finds the white compact blob nearest to `predicted_px` within `search_radius_px` whose area is
/// within a factor 4 of `expected_area_px` and that is surrounded by carpet: above the carpet by
/// half its threshold's margin it still neither reaches the search window's border nor covers
/// more than four times that area (the pieces of a faint line do both).
std::optional<MarkDetection> detectMark(const cv::Mat &bgr, const Eigen::Vector2d &predicted_px,
                                        double search_radius_px, double expected_area_px);

/// A robot the tool can drive: a camera and a head (the simulated robot in-process, or a robot
/// over the network).
class CameraHead
{
public:
    struct Grab {
        cv::Mat bgr;
        HeadAngles reading;
        double camera_height_mm = 0.0;
    };
    virtual ~CameraHead() = default;
    /// Commands the head and waits until it settled; returns the sensor reading.
    virtual Result<HeadAngles> moveHead(const HeadAngles &command) = 0;
    /// Grabs a frame from a camera at the current head position.
    virtual Result<Grab> grab(CameraId camera) = 0;
};

/// What the lens, kinematics and (optional) pitch profile let us assume about a camera.
struct OffsetModel {
    HeadGeometry nominal = HeadGeometry::naoNominal();
    CameraModel top_lens;
    CameraModel bottom_lens;
    std::optional<PitchProfile> bottom_profile; ///< angle-correction form, from the sweep fit
    /// The top camera's (angle-correction form, from the sweep fit), only to look for the mark in
    /// its views: the bottom profile holds the bottom camera's tilt, and the top camera's mount
    /// may be tilted degrees from it (random robot 38: 2.6 degrees, the mark 26 px off its
    /// prediction through the bottom profile). The offset is measured against the bottom profile.
    std::optional<PitchProfile> top_profile;
    Placement placement; ///< refined placement (from the sweep) or the nominal one

    const CameraModel &lens(CameraId id) const { return id == CameraId::Top ? top_lens : bottom_lens; }
};

/// One camera's look at the target mark.
struct OffsetSample {
    CameraId camera = CameraId::Bottom;
    HeadAngles reading;
    Eigen::Vector2d pixel = Eigen::Vector2d::Zero();
    double pitch_error_rad = 0.0; ///< geometric minus observed depression of the mark
    double yaw_error_rad = 0.0;   ///< geometric minus observed bearing of the mark
    int frame = -1;
    bool used = true; ///< false: set aside by combineOffsetSamples (another blob taken for the mark)
};

struct OffsetResult {
    /// Top/bottom offset in pitch: bottom tilt - top tilt (nominal 38.5°), at the mark centred
    /// in each camera.
    double pitch_rad = 0.0;
    double yaw_rad = 0.0;   ///< reached top yaw - reached bottom yaw when centring the same point
    double pitch_std_rad = 0.0;
    double yaw_std_rad = 0.0;
    /// The head readings (bottom, top) that put the mark on each camera's principal point, where
    /// the offset is evaluated: the yaw a mount's error adds depends on the head's pitch there.
    std::array<HeadAngles, 2> centred_readings{};
    /// The views the offset rests on: samples less those set aside.
    int usedSamples() const;
    std::vector<OffsetSample> samples; ///< every view, those set aside marked (`used`)
    int loop_iterations_top = 0;
    int loop_iterations_bottom = 0;
    std::vector<std::string> warnings;
};

/// Measures one view of a known field point: its geometric direction from the camera versus the
/// direction the nominal model reads from the pixel.
OffsetSample offsetSample(const OffsetModel &model, CameraId camera, const HeadAngles &reading,
                          const Eigen::Vector2d &pixel, const Eigen::Vector2d &target_field_xy);

/// Combines samples of both cameras into the offset (docs/extrinsic.md), correcting each for the servo
/// pitch error at its reading with the bottom profile, and for parallax. Views that are not
/// centred count as centred ones by a line through them per camera, taken at the principal
/// point: a mount's roll turns a pixel's depression with its column and its bearing with its
/// row, so a plain mean would carry the roll times the views' mean offset from the centre.
Result<OffsetResult> combineOffsetSamples(const OffsetModel &model,
                                          const std::vector<OffsetSample> &samples);

/// From a set's `offset` frames: detects the target mark in each and combines.
Result<OffsetResult> offsetFromImageSet(const ImageSet &set, const FieldModel &field,
                                        const OffsetModel &model);

/// The closed loop: for each camera, aim at the mark, detect it, correct the head, repeat until
/// the mark is within tolerance_px of the image centre; then combine.
Result<OffsetResult> centreAndMeasureOffset(CameraHead &robot, const FieldModel &field,
                                            const OffsetModel &model,
                                            const Eigen::Vector2d &target_field_xy,
                                            double tolerance_px = 0.5, int max_iterations = 12);

/// The field mark an offset measurement should use from a placement: the nearest mark 1-3.5 m
/// ahead that is not painted across a line.
std::optional<Eigen::Vector2d> offsetTargetMark(const FieldModel &field, const Placement &placement);

} // namespace hm
