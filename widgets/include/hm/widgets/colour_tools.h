#pragma once

#include "hm/widgets/camera_frame.h"

#include "hm/core/lut.h"

#include <QPointF>

#include <optional>
#include <vector>

namespace hm::widgets {

/// What a left click on a camera image does.
enum class ImageTool {
    Look,     ///< turn the head so that the pixel comes to the image centre
    Classify, ///< the clicked colour (and its YUV radius) becomes the current class
    Brush,    ///< every colour under the brush while dragging, one undo step per stroke
    Erase,    ///< the colours under the brush back to unknown
    Fill,     ///< the connected region of similar colour around the click
};

/// The pixel's colour as the table sees it: from the YUYV bytes (the pair's shared chroma) when
/// the frame has them, else the BGR pixel converted. Empty outside the image.
std::optional<hm::Yuv> colourAt(const CameraFrame &frame, const QPointF &pixel);
/// The distinct colours of the pixels within radius_px of a point (at least the pixel itself).
std::vector<hm::Yuv> brushColours(const CameraFrame &frame, const QPointF &centre, double radius_px);
/// The connected region around seed whose neighbouring pixels differ by at most tolerance
/// levels per channel (a flood fill on the picture), as a mask (CV_8UC1, 255 inside).
cv::Mat regionMask(const CameraFrame &frame, const QPointF &seed, int tolerance);
std::vector<hm::Yuv> regionColours(const CameraFrame &frame, const QPointF &seed, int tolerance);

} // namespace hm::widgets
