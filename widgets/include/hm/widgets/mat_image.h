#pragma once

#include <QImage>

#include <opencv2/core/mat.hpp>

namespace hm::widgets {

/// Deep copy of a BGR (CV_8UC3) or grey (CV_8UC1) image into a QImage.
QImage toQImage(const cv::Mat &image);

} // namespace hm::widgets
