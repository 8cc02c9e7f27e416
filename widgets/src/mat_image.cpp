#include "hm/widgets/mat_image.h"

#include <opencv2/imgproc.hpp>

namespace hm::widgets {

QImage toQImage(const cv::Mat &image)
{
    if (image.empty())
        return {};
    cv::Mat rgb;
    if (image.type() == CV_8UC3)
        cv::cvtColor(image, rgb, cv::COLOR_BGR2RGB);
    else if (image.type() == CV_8UC1)
        cv::cvtColor(image, rgb, cv::COLOR_GRAY2RGB);
    else
        return {};
    return QImage(rgb.data, rgb.cols, rgb.rows, int(rgb.step), QImage::Format_RGB888).copy();
}

} // namespace hm::widgets
