#include "hm/core/profile_plot.h"

#include "hm/core/units.h"

#include "plot_axes.h"

#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>

namespace hm {

using plot::Axes;
using plot::drawAxes;

cv::Mat plotPitchProfile(const ExtrinsicFit &fit, CameraId camera, int width, int height)
{
    cv::Mat img(height, width, CV_8UC3, cv::Scalar(255, 255, 255));
    std::vector<const SweepResidual *> pts;
    for (const SweepResidual &r : fit.residuals)
        if (r.camera == camera && !r.outlier && r.true_distance_mm > 0)
            pts.push_back(&r);
    if (pts.empty()) {
        cv::putText(img, "no points for the " + toString(camera) + " camera", {20, 40},
                    cv::FONT_HERSHEY_SIMPLEX, 0.7, cv::Scalar(0, 0, 160), 1, cv::LINE_AA);
        return img;
    }
    double amin = 1e9, amax = -1e9, dmax = 0, emax = 0;
    for (const SweepResidual *r : pts) {
        amin = std::min(amin, radToDeg(r->alpha_rad));
        amax = std::max(amax, radToDeg(r->alpha_rad));
        dmax = std::max(dmax, r->true_distance_mm);
        emax = std::max(emax, std::abs(100.0 * (r->fitted_distance_mm - r->true_distance_mm) / r->true_distance_mm));
    }
    const int left = 70, right = 20, gap = 70;
    const int top_h = int(0.58 * height) - 50, bottom_h = height - top_h - gap - 90;
    Axes a{{left, 40, width - left - right, top_h}, std::floor(amin), std::ceil(amax), 0.0,
           std::min(6000.0, dmax * 1.1)};
    drawAxes(img, a, "(a) " + toString(camera) + " camera: ground distance against equivalent angle",
             "equivalent angle (deg)", "mm", amax - amin > 30 ? 5.0 : 2.0, 1000.0);
    for (const SweepResidual *r : pts) {
        const double x = radToDeg(r->alpha_rad);
        cv::circle(img, a.map(x, std::min(a.y1, r->raw_distance_mm)), 2, cv::Scalar(60, 60, 220), -1, cv::LINE_AA);
        cv::circle(img, a.map(x, r->true_distance_mm), 3, cv::Scalar(200, 120, 30), -1, cv::LINE_AA);
        cv::circle(img, a.map(x, r->fitted_distance_mm), 1, cv::Scalar(30, 160, 30), -1, cv::LINE_AA);
    }
    const int ly = 60;
    cv::putText(img, "measured (line distance)", {width - 300, ly}, cv::FONT_HERSHEY_SIMPLEX, 0.45, cv::Scalar(200, 120, 30), 1, cv::LINE_AA);
    cv::putText(img, "fitted profile", {width - 300, ly + 18}, cv::FONT_HERSHEY_SIMPLEX, 0.45, cv::Scalar(30, 160, 30), 1, cv::LINE_AA);
    cv::putText(img, "raw (servo reading)", {width - 300, ly + 36}, cv::FONT_HERSHEY_SIMPLEX, 0.45, cv::Scalar(60, 60, 220), 1, cv::LINE_AA);

    const double elim = std::max(1.0, std::ceil(emax));
    Axes b{{left, 40 + top_h + gap, width - left - right, bottom_h}, a.x0, a.x1, -elim, elim};
    drawAxes(img, b, "(b) error of the fitted profile per point", "equivalent angle (deg)", "%",
             a.x1 - a.x0 > 30 ? 5.0 : 2.0, elim > 4 ? 2.0 : 1.0);
    cv::line(img, b.map(b.x0, 0), b.map(b.x1, 0), cv::Scalar(120, 120, 120), 1);
    for (const SweepResidual *r : pts) {
        const double e = 100.0 * (r->fitted_distance_mm - r->true_distance_mm) / r->true_distance_mm;
        cv::circle(img, b.map(radToDeg(r->alpha_rad), e), 2, cv::Scalar(30, 160, 30), -1, cv::LINE_AA);
    }
    return img;
}

} // namespace hm
