#include "plot_axes.h"

#include <opencv2/imgproc.hpp>

#include <cmath>
#include <cstdio>

namespace hm::plot {

cv::Point Axes::map(double x, double y) const
{
    const double fx = (x - x0) / (x1 - x0), fy = (y - y0) / (y1 - y0);
    return {area.x + int(std::lround(fx * area.width)),
            area.y + area.height - int(std::lround(fy * area.height))};
}

void label(cv::Mat &img, const std::string &text, cv::Point at, const cv::Scalar &colour, double scale)
{
    cv::putText(img, text, at, cv::FONT_HERSHEY_SIMPLEX, scale, colour, 1, cv::LINE_AA);
}

void drawAxes(cv::Mat &img, const Axes &a, const std::string &title, const std::string &xlabel,
              const std::string &ylabel, double xstep, double ystep)
{
    const cv::Scalar grid(225, 225, 225), ink(40, 40, 40);
    for (double x = std::ceil(a.x0 / xstep) * xstep; x <= a.x1 + 1e-9; x += xstep) {
        cv::line(img, a.map(x, a.y0), a.map(x, a.y1), grid, 1);
        char buf[32];
        std::snprintf(buf, sizeof buf, "%g", std::abs(x) < 1e-12 ? 0.0 : x);
        label(img, buf, a.map(x, a.y0) + cv::Point(-10, 18), ink, 0.4);
    }
    for (double y = std::ceil(a.y0 / ystep) * ystep; y <= a.y1 + 1e-9; y += ystep) {
        cv::line(img, a.map(a.x0, y), a.map(a.x1, y), grid, 1);
        char buf[32];
        std::snprintf(buf, sizeof buf, "%g", std::abs(y) < 1e-12 ? 0.0 : y);
        label(img, buf, a.map(a.x0, y) + cv::Point(-48, 4), ink, 0.4);
    }
    cv::rectangle(img, a.area, ink, 1);
    label(img, title, {a.area.x, a.area.y - 10}, ink, 0.55);
    label(img, xlabel, {a.area.x + a.area.width / 2 - 60, a.area.y + a.area.height + 36}, ink);
    label(img, ylabel, {4, a.area.y + a.area.height / 2}, ink);
}

double niceStep(double span, int ticks)
{
    if (!(span > 0.0))
        return 1.0;
    const double raw = span / ticks;
    const double p = std::pow(10.0, std::floor(std::log10(raw)));
    for (double m : {1.0, 2.0, 5.0})
        if (m * p >= raw)
            return m * p;
    return 10.0 * p;
}

} // namespace hm::plot
