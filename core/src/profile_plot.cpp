#include "hm/core/profile_plot.h"

#include "hm/core/pitch_profile.h"
#include "hm/core/units.h"

#include "plot_axes.h"

#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <optional>
#include <string>
#include <vector>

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
    const auto &profile = camera == CameraId::Top ? fit.top_angle : fit.bottom_angle;
    const std::optional<ProfileUncertainty> worst = angleProfileWorstStd(fit, camera);
    const bool with_correction = profile && worst;
    // Panels (a) and (b), and (c) where the fit has the correction's uncertainty.
    const int room = height - 40 - gap * (with_correction ? 2 : 1) - 50;
    const int top_h = int((with_correction ? 0.5 : 0.62) * room);
    const int bottom_h = with_correction ? (room - top_h) / 2 : room - top_h;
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
    if (!with_correction)
        return img;

    // (c) The correction's standard error against the head pitch reading (angleProfileStdRad:
    // the coefficients' covariance and the rival degrees' spread), as a band about zero, with the
    // 0.1 degrees a calibration aims at for reference.
    const double q0 = profile->min_alpha_rad, q1 = profile->max_alpha_rad;
    constexpr int kSteps = 200;
    std::vector<double> qs, sd;
    for (int k = 0; k <= kSteps; ++k) {
        const double q = q0 + (q1 - q0) * k / kSteps;
        qs.push_back(radToDeg(q));
        sd.push_back(radToDeg(angleProfileStdRad(fit, camera, q)));
    }
    const double ylim = std::max(0.12, 1.2 * radToDeg(worst->max_std_rad));
    Axes c{{left, 40 + top_h + gap + bottom_h + gap, width - left - right, bottom_h},
           std::floor(qs.front()), std::ceil(qs.back()), -ylim, ylim};
    char title[160];
    std::snprintf(title, sizeof title,
                  "(c) +-1 standard error of the pitch correction (largest %.3f deg at %.1f deg)",
                  radToDeg(worst->max_std_rad), radToDeg(worst->at_reading_rad));
    drawAxes(img, c, title, "head pitch reading (deg)", "deg", c.x1 - c.x0 > 30 ? 5.0 : 2.0,
             plot::niceStep(2.0 * ylim, 4));
    std::vector<cv::Point> band;
    for (std::size_t k = 0; k < qs.size(); ++k)
        band.push_back(c.map(qs[k], sd[k]));
    for (std::size_t k = qs.size(); k-- > 0;)
        band.push_back(c.map(qs[k], -sd[k]));
    cv::fillPoly(img, std::vector<std::vector<cv::Point>>{band}, cv::Scalar(190, 230, 190));
    for (double level : {0.1, -0.1})
        cv::line(img, c.map(c.x0, level), c.map(c.x1, level), cv::Scalar(150, 150, 150), 1);
    cv::putText(img, "0.1 deg", c.map(c.x0, 0.1) + cv::Point(4, -4), cv::FONT_HERSHEY_SIMPLEX, 0.4,
                cv::Scalar(120, 120, 120), 1, cv::LINE_AA);
    for (std::size_t k = 1; k < qs.size(); ++k)
        for (double sign : {1.0, -1.0})
            cv::line(img, c.map(qs[k - 1], sign * sd[k - 1]), c.map(qs[k], sign * sd[k]), cv::Scalar(30, 160, 30), 1,
                     cv::LINE_AA);
    return img;
}

} // namespace hm
