#include "hm/core/intrinsic_plot.h"

#include "plot_axes.h"

#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>

namespace hm {

cv::Mat plotDistortionField(const CameraModel &model, const std::string &title)
{
    const Intrinsics &in = model.intrinsics();
    cv::Mat img(in.height, in.width, CV_8UC3, cv::Scalar(255, 255, 255));
    constexpr double kScale = 4.0;
    constexpr int kCell = 4;
    for (int v = 0; v < in.height; v += kCell)
        for (int u = 0; u < in.width; u += kCell) {
            auto d = distortionField(model, {double(u), double(v)});
            if (!d)
                continue;
            const int level = int(d->norm());
            const cv::Scalar c = level % 2 ? cv::Scalar(235, 225, 210) : cv::Scalar(255, 255, 255);
            cv::rectangle(img, cv::Rect(u, v, kCell, kCell), c, cv::FILLED);
        }
    for (int v = 16; v < in.height; v += 32)
        for (int u = 16; u < in.width; u += 32) {
            auto d = distortionField(model, {double(u), double(v)});
            if (!d)
                continue;
            cv::arrowedLine(img, cv::Point(u, v),
                            cv::Point(int(u + kScale * d->x()), int(v + kScale * d->y())),
                            cv::Scalar(160, 40, 0), 1, cv::LINE_AA, 0, 0.3);
        }
    plot::label(img, title, {8, 20}, {0, 0, 0}, 0.5);
    plot::label(img, "arrows: distorted - ideal x4; bands: 1 px steps", {8, in.height - 10}, {0, 0, 0});
    return img;
}

cv::Mat plotRadialResiduals(const RadialFit &fit, int width, int height)
{
    cv::Mat img(height, width, CV_8UC3, cv::Scalar(255, 255, 255));
    double rmax = 0.25, emax = 0.5;
    for (const RadialResidual &r : fit.residuals) {
        rmax = std::max(rmax, r.radius);
        emax = std::max({emax, std::abs(r.residual_px.x()), std::abs(r.residual_px.y()), r.arm_rms_px});
    }
    rmax = std::ceil(rmax / 0.25) * 0.25;
    emax = std::ceil(emax);
    const plot::Axes a{{60, 40, width - 80, height - 100}, 0.0, rmax, -emax, emax};
    plot::drawAxes(img, a, "residuals by radius (" + std::to_string(fit.views) + " views)",
                   "normalised radius of the corner", "px", 0.25, plot::niceStep(2 * emax, 4));
    cv::line(img, a.map(0, 0), a.map(rmax, 0), {120, 120, 120});
    for (const RadialResidual &r : fit.residuals) {
        cv::circle(img, a.map(r.radius, r.residual_px.x()), 3, {200, 60, 0}, cv::FILLED, cv::LINE_AA);
        cv::circle(img, a.map(r.radius, r.residual_px.y()), 3, {0, 120, 0}, cv::FILLED, cv::LINE_AA);
        cv::drawMarker(img, a.map(r.radius, r.arm_rms_px), {0, 0, 200}, cv::MARKER_TILTED_CROSS, 6);
    }
    plot::label(img, "corner u (blue), corner v (green), arm RMS (red x)", {a.area.x + 10, a.area.y + 16},
                {0, 0, 0}, 0.4);
    return img;
}

} // namespace hm
