#pragma once

#include <opencv2/core/mat.hpp>

namespace hm {

/// BGR (CV_8UC3) -> YUYV 4:2:2 (CV_8UC2: Y0 U Y1 V per pixel pair), BT.601 full range as the Nao
/// cameras deliver it. Width must be even.
cv::Mat bgrToYuyv(const cv::Mat &bgr);
/// YUYV 4:2:2 (CV_8UC2) -> BGR (CV_8UC3).
cv::Mat yuyvToBgr(const cv::Mat &yuyv);

} // namespace hm
