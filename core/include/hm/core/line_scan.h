#pragma once

#include "hm/core/nao_head.h"

#include <opencv2/core/mat.hpp>

#include <functional>
#include <vector>

namespace hm {

/// A white field line crossing one image column: the sub-pixel row of the paint's centre.
struct LineCrossingPx {
    double u_px = 0.0;
    double v_px = 0.0;       ///< centre of the line along the column (midpoint of the two edges)
    double width_px = 0.0;   ///< distance between the two edges
    double contrast = 0.0;   ///< luma of the paint minus luma of the carpet around it
};

struct LineScanOptions {
    /// Minimum luma step between carpet and paint (0..255). Real frames in daylight and shadow
    /// show 30..120; sensor noise is a few levels.
    double min_contrast = 18.0;
    /// Paint must be unsaturated: chroma distance from grey at most this fraction of the luma.
    double max_paint_chroma = 0.35;
    /// The carpet on both sides must be green: G exceeds R and B by this margin (0..255).
    double min_green_margin = 4.0;
    /// Expected line width in pixels at a row (from the camera model); a crossing outside
    /// [1/width_tolerance, width_tolerance] times it is rejected. Empty: accept 1.2..80 px.
    std::function<double(double v_px)> expected_width_px;
    double width_tolerance = 2.5;
    /// Scan only rows in [first_row, last_row] (clamped to the image); -1 = whole column.
    int first_row = -1;
    int last_row = -1;
};

/// Expected width (px) of a painted line of the given width crossing the column u at row v, from a
/// posed camera: the line width over the ground distance one pixel step covers there. Near the
/// horizon (or off the ground) it answers 3 px: lines are thin there. `view` must outlive it.
std::function<double(double v_px)> lineWidthOnColumn(const CameraView &view, double u_px,
                                                     double line_width_mm);

/// Finds white-on-green line crossings along image column u (BGR CV_8UC3). The luma profile of
/// the two columns around u is averaged; each crossing is bounded by a rising and a falling edge,
/// located to sub-pixel precision by a parabola through the gradient extremum. A crossing must be
/// brighter than the carpet on both sides, unsaturated, and bordered by green: white robots,
/// yellow posts and the ball's black patches fail one of these or the width test.
std::vector<LineCrossingPx> scanColumnForLines(const cv::Mat &bgr, double u_px,
                                               const LineScanOptions &options = {});

/// The same along an image row (for lines running top-down in the image).
std::vector<LineCrossingPx> scanRowForLines(const cv::Mat &bgr, double v_px,
                                            const LineScanOptions &options = {});

} // namespace hm
