#pragma once

#include "hm/core/field_model.h"

#include <Eigen/Core>
#include <opencv2/core/mat.hpp>

#include <vector>

namespace hm {

/// One arm of a detected line junction: the painted line leaving the junction in the image.
struct JunctionArm {
    Eigen::Vector2d direction = Eigen::Vector2d::UnitX(); ///< unit image direction away from it
    /// Sub-pixel centre-line points of the paint traced along the arm (distorted pixels), nearest
    /// first, spaced a few pixels apart. Long arms carry the lens's curvature (plumb line).
    std::vector<Eigen::Vector2d> points_px;
    double width_px = 0.0; ///< paint width near the junction
};

/// A junction of painted lines found in an image.
struct DetectedJunction {
    JunctionType type = JunctionType::L;
    /// Intersection of the two fitted centre lines (distorted pixels). For a T the stem meets the
    /// through line; for an X the two lines cross.
    Eigen::Vector2d pixel = Eigen::Vector2d::Zero();
    /// Standard error of pixel, from the scatter of the arm points about their fitted curves.
    double sigma_px = 0.0;
    /// Arms leaving the junction: 2 for L, 3 for T (the first two are the through line), 4 for X.
    std::vector<JunctionArm> arms;
    /// Angle between the two lines in the image, rad (pi/2 for a square corner seen head on).
    double angle_rad = 0.0;
};

struct CornerDetectorOptions {
    /// Minimum brightness of paint above the local background (grey levels); the actual threshold
    /// adapts to the image's contrast but never goes below this.
    double min_contrast = 18.0;
    /// Maximum paint width considered a line (wider white areas are robots, goals, clutter).
    double max_width_px = 60.0;
    /// Minimum angle between two lines to call their meeting a junction.
    double min_angle_rad = 0.25;
    /// How far from the junction the arms are fitted for the junction's position (px).
    double fit_length_px = 70.0;
    /// Longest trace along each arm (px); 0 traces until the paint ends or leaves the image.
    double max_trace_px = 0.0;
    /// An arm whose fitted centre line bends tighter than this radius is a curve (the centre
    /// circle), not a straight field line: its junction is rejected. The lens bends straight
    /// lines far less (radius thousands of px).
    double min_line_radius_px = 800.0;
    /// Keep only junctions on the carpet: below the field's boundary, the lower convex envelope
    /// of each column's topmost green run (walls, boards and windows above it are not field).
    /// Frames with hardly any green are searched everywhere.
    bool carpet_only = true;
    /// Also read T and X junctions off the skeleton's branch points where the straight-line
    /// candidates found none (line x centre-circle crossings, thin far lines).
    bool skeleton_junctions = true;
};

/// Finds L, T and X junctions of painted field lines in a BGR image: paint mask (white, brighter
/// than its surroundings, with far lines 1-2 px wide as bright ridges), skeleton, line segments,
/// then for every pair of lines that meet, the arms present around the meeting point decide
/// L / T / X (an arm the image border cuts to a few pixels counts where a ridge or paint runs on
/// to the border); areas too wide or too white around the meeting point (robots, goals, balls)
/// and arms without carpet on both sides (goal posts and bars) are rejected. Each junction is refined to sub-pixel
/// accuracy by tracing the paint's centre line along every arm with perpendicular edge profiles
/// and intersecting the two fitted (quadratic, so lens curvature does not bias it) centre lines.
/// Where those candidates found nothing, T and X junctions are also read off the skeleton's branch
/// points (options.skeleton_junctions): crossings of a line with the centre circle among them.
std::vector<DetectedJunction> detectJunctions(const cv::Mat &bgr,
                                              const CornerDetectorOptions &options = {});

/// The paint mask detectJunctions works on (0/255): white top-hat above the adaptive threshold,
/// unsaturated, opened by 2 px, with the strokes of thin far lines' ridges the opening removed.
cv::Mat linePaintMask(const cv::Mat &bgr, const CornerDetectorOptions &options = {});

/// Zhang-Suen thinning of a 0/255 mask into a one-pixel skeleton (0/255).
cv::Mat thinMask(const cv::Mat &mask);

/// Draws detections on a copy of the image (L red, T blue, X magenta, arms green).
cv::Mat drawJunctions(const cv::Mat &bgr, const std::vector<DetectedJunction> &junctions);

} // namespace hm
