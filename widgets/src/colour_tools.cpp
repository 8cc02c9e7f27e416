#include "hm/widgets/colour_tools.h"

#include "hm/core/lut_commands.h"

#include <opencv2/imgproc.hpp>

#include <cmath>

namespace hm::widgets {

namespace {

bool inside(const CameraFrame &f, int u, int v)
{
    return u >= 0 && v >= 0 && u < f.bgr.cols && v < f.bgr.rows;
}

} // namespace

std::optional<hm::Yuv> colourAt(const CameraFrame &frame, const QPointF &pixel)
{
    const int u = int(std::lround(pixel.x())), v = int(std::lround(pixel.y()));
    if (!inside(frame, u, v))
        return std::nullopt;
    if (!frame.yuyv.empty()) {
        const auto *pair = frame.yuyv.ptr<std::uint8_t>(v) + 2 * (u & ~1);
        return hm::Yuv{pair[(u & 1) ? 2 : 0], pair[1], pair[3]};
    }
    const auto *p = frame.bgr.ptr<std::uint8_t>(v) + 3 * u;
    return hm::yuvFromBgr(p[0], p[1], p[2]);
}

std::vector<hm::Yuv> brushColours(const CameraFrame &frame, const QPointF &centre, double radius_px)
{
    cv::Mat mask = cv::Mat::zeros(frame.bgr.size(), CV_8UC1);
    const int u = int(std::lround(centre.x())), v = int(std::lround(centre.y()));
    if (!inside(frame, u, v))
        return {};
    cv::circle(mask, cv::Point(u, v), std::max(0, int(std::lround(radius_px))), cv::Scalar(255), cv::FILLED);
    auto samples = hm::yuvSamples(frame.yuyv.empty() ? frame.bgr : frame.yuyv, mask);
    return samples ? *samples : std::vector<hm::Yuv>{};
}

cv::Mat regionMask(const CameraFrame &frame, const QPointF &seed, int tolerance)
{
    const int u = int(std::lround(seed.x())), v = int(std::lround(seed.y()));
    if (!inside(frame, u, v))
        return {};
    // floodFill's mask is two pixels larger than the image; 255 marks what it filled.
    cv::Mat mask = cv::Mat::zeros(frame.bgr.rows + 2, frame.bgr.cols + 2, CV_8UC1);
    cv::Mat copy = frame.bgr.clone();
    const cv::Scalar diff(tolerance, tolerance, tolerance);
    cv::floodFill(copy, mask, cv::Point(u, v), cv::Scalar(), nullptr, diff, diff,
                  4 | cv::FLOODFILL_MASK_ONLY | (255 << 8));
    return mask(cv::Rect(1, 1, frame.bgr.cols, frame.bgr.rows)).clone();
}

std::vector<hm::Yuv> regionColours(const CameraFrame &frame, const QPointF &seed, int tolerance)
{
    const cv::Mat mask = regionMask(frame, seed, tolerance);
    if (mask.empty())
        return {};
    auto samples = hm::yuvSamples(frame.yuyv.empty() ? frame.bgr : frame.yuyv, mask);
    return samples ? *samples : std::vector<hm::Yuv>{};
}

} // namespace hm::widgets
