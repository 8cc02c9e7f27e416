#include "hm/core/line_scan.h"

#include "hm/core/robust_stats.h"

#include <opencv2/core.hpp>

#include <algorithm>
#include <cmath>

namespace hm {

namespace {

struct Sample {
    double y;     ///< luma
    double g_margin; ///< G - max(R, B)
    double chroma;   ///< distance from grey
};

// One scan line as samples, averaging the two pixel lines around a fractional position.
std::vector<Sample> sampleLine(const cv::Mat &bgr, double pos, bool column)
{
    const int n = column ? bgr.rows : bgr.cols;
    const int limit = column ? bgr.cols : bgr.rows;
    int a = int(std::floor(pos));
    a = std::clamp(a, 0, limit - 1);
    const int b = std::min(a + 1, limit - 1);
    const double wb = std::clamp(pos - a, 0.0, 1.0);
    std::vector<Sample> s(static_cast<std::size_t>(n));
    for (int i = 0; i < n; ++i) {
        const cv::Vec3b pa = column ? bgr.at<cv::Vec3b>(i, a) : bgr.at<cv::Vec3b>(a, i);
        const cv::Vec3b pb = column ? bgr.at<cv::Vec3b>(i, b) : bgr.at<cv::Vec3b>(b, i);
        double c[3];
        for (int k = 0; k < 3; ++k)
            c[k] = (1 - wb) * pa[k] + wb * pb[k];
        const double B = c[0], G = c[1], R = c[2];
        Sample &x = s[std::size_t(i)];
        x.y = 0.299 * R + 0.587 * G + 0.114 * B;
        x.g_margin = G - std::max(R, B);
        const double m = (R + G + B) / 3.0;
        x.chroma = std::sqrt(((R - m) * (R - m) + (G - m) * (G - m) + (B - m) * (B - m)) / 3.0);
    }
    return s;
}

// Sub-pixel position of an extremum of g at index i (parabola through i-1, i, i+1). Gradient g[i]
// lives between samples i and i+1, hence the +0.5.
double refineEdge(const std::vector<double> &g, int i)
{
    const int n = int(g.size());
    if (i <= 0 || i >= n - 1)
        return i + 0.5;
    const double a = g[std::size_t(i - 1)], b = g[std::size_t(i)], c = g[std::size_t(i + 1)];
    const double den = a - 2 * b + c;
    const double off = std::abs(den) > 1e-12 ? 0.5 * (a - c) / den : 0.0;
    return i + 0.5 + std::clamp(off, -0.5, 0.5);
}

std::vector<LineCrossingPx> scan(const cv::Mat &bgr, double pos, bool column,
                                 const LineScanOptions &opt)
{
    std::vector<LineCrossingPx> out;
    if (bgr.empty() || bgr.type() != CV_8UC3)
        return out;
    const std::vector<Sample> s = sampleLine(bgr, pos, column);
    const int n = int(s.size());
    int lo = opt.first_row < 0 ? 0 : std::clamp(opt.first_row, 0, n - 1);
    int hi = opt.last_row < 0 ? n - 1 : std::clamp(opt.last_row, 0, n - 1);
    if (hi - lo < 4)
        return out;
    std::vector<double> g(std::size_t(n - 1), 0.0);
    for (int i = 0; i + 1 < n; ++i)
        g[std::size_t(i)] = s[std::size_t(i + 1)].y - s[std::size_t(i)].y;

    // Rising edges: local maxima of the gradient above half the contrast threshold.
    const double edge_min = 0.5 * opt.min_contrast;
    for (int i = lo + 1; i < hi - 1; ++i) {
        const double gi = g[std::size_t(i)];
        if (gi < edge_min || gi < g[std::size_t(i - 1)] || gi < g[std::size_t(i + 1)])
            continue;
        // Matching falling edge: the strongest negative gradient within the widest allowed width.
        const double rise = refineEdge(g, i);
        double max_w = 80.0, min_w = 1.2;
        if (opt.expected_width_px) {
            const double w = opt.expected_width_px(rise);
            if (!(w > 0))
                continue;
            max_w = opt.width_tolerance * w + 1.5;
            min_w = std::max(0.8, w / opt.width_tolerance - 0.5);
        }
        int best = -1;
        double best_g = -edge_min;
        for (int j = i + 1; j < std::min(hi - 1, i + int(std::ceil(max_w)) + 2); ++j) {
            const double gj = g[std::size_t(j)];
            if (gj < best_g && gj <= g[std::size_t(j - 1)] && gj <= g[std::size_t(j + 1)]) {
                best_g = gj;
                best = j;
            }
        }
        if (best < 0)
            continue;
        const double fall = refineEdge(g, best);
        const double width = fall - rise;
        if (width < min_w || width > max_w)
            continue;
        // Paint: the samples strictly between the edges. Carpet: a margin beyond each edge.
        const int p0 = int(std::ceil(rise)), p1 = int(std::floor(fall));
        if (p1 < p0)
            continue;
        std::vector<double> paint_y, paint_c;
        for (int k = p0; k <= p1; ++k) {
            paint_y.push_back(s[std::size_t(k)].y);
            paint_c.push_back(s[std::size_t(k)].chroma);
        }
        const int margin = std::max(2, int(std::ceil(0.5 * width)));
        auto carpet = [&](int from, int step) {
            std::vector<double> y, gm;
            for (int k = 1; k <= margin + 1; ++k) {
                const int idx = from + step * k;
                if (idx < 0 || idx >= n)
                    break;
                y.push_back(s[std::size_t(idx)].y);
                gm.push_back(s[std::size_t(idx)].g_margin);
            }
            return std::make_pair(median(y), y.empty() ? -1e9 : median(gm));
        };
        const auto [above_y, above_g] = carpet(int(std::floor(rise)), -1);
        const auto [below_y, below_g] = carpet(int(std::ceil(fall)), +1);
        const double py = median(paint_y);
        const double carpet_y = std::max(above_y, below_y);
        const double contrast = py - carpet_y;
        if (contrast < opt.min_contrast)
            continue;
        // Paint is bright all the way across: a texture step on the carpet paired with a real
        // line's falling edge would give a band that is carpet for a large part, which the median
        // alone does not see. Its low decile must stand well clear of the carpet (border pixels
        // of a thin, blurred line are half paint and still pass).
        std::vector<double> sorted_y = paint_y;
        std::sort(sorted_y.begin(), sorted_y.end());
        const double low = sorted_y[sorted_y.size() / 10];
        if (low < carpet_y + 0.3 * contrast)
            continue;
        if (median(paint_c) > opt.max_paint_chroma * py)
            continue;
        if (above_g < opt.min_green_margin || below_g < opt.min_green_margin)
            continue;
        LineCrossingPx c;
        if (column) {
            c.u_px = pos;
            c.v_px = 0.5 * (rise + fall);
        } else {
            c.u_px = 0.5 * (rise + fall);
            c.v_px = pos;
        }
        c.width_px = width;
        c.contrast = contrast;
        out.push_back(c);
        i = best; // continue after this line
    }
    return out;
}

} // namespace

std::function<double(double v_px)> lineWidthOnColumn(const CameraView &view, double u_px,
                                                     double line_width_mm)
{
    return [&view, u_px, line_width_mm](double v) {
        const GroundPoint a = view.pixelToGround({u_px, v});
        const GroundPoint b = view.pixelToGround({u_px, v + 1.0});
        if (!a.onGround() || !b.onGround())
            return 3.0;
        const double mm_per_px = (b.robot_xy_mm - a.robot_xy_mm).norm();
        return mm_per_px > 1e-6 ? line_width_mm / mm_per_px : 3.0;
    };
}

std::vector<LineCrossingPx> scanColumnForLines(const cv::Mat &bgr, double u_px,
                                               const LineScanOptions &options)
{
    return scan(bgr, u_px, true, options);
}

std::vector<LineCrossingPx> scanRowForLines(const cv::Mat &bgr, double v_px,
                                            const LineScanOptions &options)
{
    return scan(bgr, v_px, false, options);
}

} // namespace hm
