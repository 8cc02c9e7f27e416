#pragma once

#include "hm/core/lut.h"
#include "hm/core/result.h"

#include <opencv2/core/mat.hpp>

namespace hm {

enum class Resolution {
    Full, ///< one class per pixel
    Half  ///< one class per 2x2 pixels: every other row, one per YUYV pixel pair
};

/// Size of the class image for a frame of the given size.
cv::Size classImageSize(cv::Size frame, Resolution resolution);
/// Frame pixels per class-image pixel along each axis (1 or 2).
inline int resolutionStep(Resolution resolution) { return resolution == Resolution::Half ? 2 : 1; }

/// Classifies a YUYV 4:2:2 frame (CV_8UC2, even width) straight from its bytes: no colour
/// conversion, one table lookup per pixel, the pair's chroma shared by both pixels. The class
/// image (CV_8UC1 of ClassId) is the caller's buffer: when it already has the size it is reused,
/// so a loop over frames allocates nothing after the first. At half resolution a pair's two Y are
/// averaged and odd rows are skipped.
Status classifyYuyv(const ColourLut &lut, const cv::Mat &yuyv, Resolution resolution,
                    cv::Mat &classes);
/// Same for a BGR frame (CV_8UC3, decoded PNG/JPEG): each pixel converted with yuvFromBgr, so a
/// pixel keeps its own chroma. At half resolution the top-left pixel of each 2x2 block is used.
Status classifyBgr(const ColourLut &lut, const cv::Mat &bgr, Resolution resolution,
                   cv::Mat &classes);
/// Dispatches on the frame's type (CV_8UC2 = YUYV, CV_8UC3 = BGR).
Status classifyFrame(const ColourLut &lut, const cv::Mat &frame, Resolution resolution,
                     cv::Mat &classes);

/// Draws a class image in the classes' display colours (BGR, CV_8UC3, same size); unknown pixels
/// are taken from `under` (a BGR frame of the class image's size) darkened, or black.
cv::Mat renderClasses(const ColourLut &lut, const cv::Mat &classes, const cv::Mat &under = {});

} // namespace hm
