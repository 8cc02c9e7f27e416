#pragma once

#include "hm/core/corner_detector.h"
#include "hm/core/landmark_profiles.h"
#include "hm/core/lut.h"
#include "hm/core/nao_head.h"
#include "hm/core/result.h"

#include <Eigen/Core>
#include <opencv2/core/mat.hpp>

#include <optional>
#include <string>
#include <vector>

namespace hm {

/// The horizon in a frame: the image of the ground plane's points at infinity, from a posed
/// camera. Through a distorting lens it is a curve, kept as v per column.
class Horizon
{
public:
    static Horizon fromView(const CameraView &view);
    /// Image row of the horizon at column u (may lie above or below the image).
    double vAt(double u) const;
    /// Samples of the curve, by increasing u, in and up to a frame's size around the image;
    /// empty when the horizon is farther out (then vAt is far above or below the frame).
    const std::vector<Eigen::Vector2d> &points() const { return m_points; }

private:
    std::vector<Eigen::Vector2d> m_points;
    double m_outside_v = 0.0;
};

/// A limit a candidate failed: the measured value and the bound it broke.
struct LandmarkCheck {
    std::string quantity;
    double measured = 0.0;
    std::optional<double> min;
    std::optional<double> max;
    /// measured is only a lower bound (a part cut by the frame is at least this wide): it can
    /// break a maximum, never a minimum.
    bool at_least = false;

    /// "aspect 1.3 is below the minimum 2.5", "size_ratio at least 12 is above the maximum 3".
    std::string describe() const;
};

/// A possible landmark, with why it was accepted or rejected.
struct LandmarkCandidate {
    std::string profile;
    LandmarkKind kind = LandmarkKind::GoalPost;
    bool accepted = false;
    /// Every limit it broke, in profile order; the first is the reason shown.
    std::vector<LandmarkCheck> failed;
    /// "accepted" or the first failed check, described.
    std::string reason;
    /// Every quantity that could be measured, in landmarkQuantities() order.
    std::vector<std::pair<std::string, double>> measured;
    /// Limits of the profile that could not be checked, with why ("distance_mm: no camera view").
    /// A quantity known only as a lower bound (a part cut by the frame) that does not break the
    /// limit's maximum is listed here too, with the bound.
    std::vector<std::string> unchecked;

    /// Goal post: centre of the base; ball: centre; L-corner: the junction; border: midpoint.
    Eigen::Vector2d pixel = Eigen::Vector2d::Zero();
    /// Goal post and ball: bounding box (inclusive). Border: the samples' extent.
    int min_u = 0, min_v = 0, max_u = 0, max_v = 0;
    /// Border: the line's end points. L-corner: the far ends of the arms. Goal post: top, base.
    std::vector<Eigen::Vector2d> ends;

    std::optional<double> value(const std::string &quantity) const;
};

struct LandmarkOptions {
    /// Blobs smaller than this are noise, not candidates (pixels).
    int min_blob_area_px = 6;
    /// Field border: every n-th column is scanned from the top for the first run of field.
    int border_column_step_px = 4;
    /// A border sample is the top of a window of this many rows that is mostly field.
    int border_window_px = 8;
    double border_window_share = 0.75;
    /// RANSAC inlier distance for border lines (px).
    double border_inlier_px = 3.0;
    /// At most this many border lines (two meet at a field corner).
    int max_border_lines = 2;
    /// The crossbar joins a goal's posts into one blob: an opening with a vertical bar of this
    /// share of the blob's height removes it.
    double crossbar_open_share = 0.25;
    /// A goal-post part too wide for a post (size_ratio above its maximum) is split into runs of
    /// columns solid from their lowest pixel up for this share of a post's image height there.
    double post_column_share = 0.8;
    /// L-corners: arm_bend_px is measured over an arm's traced points this far from its first.
    double arm_bend_reach_px = 40.0;
    CornerDetectorOptions corners;
};

struct Landmarks {
    std::vector<LandmarkCandidate> candidates;
    std::optional<Horizon> horizon;
    /// Column samples of the field's top edge (before the line fit).
    std::vector<Eigen::Vector2d> border_samples;

    std::vector<const LandmarkCandidate *> accepted(LandmarkKind kind) const;
    /// Row of the field border at column u: the lowest accepted border line there (the field is
    /// below every border line); empty without an accepted border line.
    std::optional<double> borderVAt(double u) const;
};

/// Recognition (docs/colour.md): field border lines from the top edge of the field colour (column
/// scan + RANSAC), goal posts and balls from blobs of their profile's classes (a goal blob loses
/// its crossbar to a vertical opening and falls apart into posts, measured along their principal axes),
/// L-corners from the line junctions of detectJunctions() on the frame at full, 1/sqrt(2) and half
/// resolution. Every candidate is measured and checked against its profile;
/// quantities that need the horizon or ground distances use the view when given and are listed
/// as unchecked without it.
///
/// classes: the class image of the frame at full resolution (CV_8UC1); bgr: the frame (CV_8UC3,
/// same size; may be empty, then no L-corners are looked for).
Result<Landmarks> recogniseLandmarks(const LandmarkProfiles &profiles, const ColourLut &lut,
                                     const cv::Mat &classes, const cv::Mat &bgr,
                                     const std::optional<CameraView> &view,
                                     const LandmarkOptions &options = {});

/// Draws the landmarks on an overlay (BGR, frame size): accepted candidates bold in their kind's
/// colour with their profile name, rejected ones thin and grey with the quantity that rejected
/// them; the horizon dashed when known.
void drawLandmarks(cv::Mat &overlay, const Landmarks &landmarks);

} // namespace hm
