#include "hm/core/corner_detector.h"

#include "skeleton_junctions.h"

#include <Eigen/Dense>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <array>
#include <cmath>
#include <numeric>

namespace hm {

namespace {

constexpr double kPi = 3.14159265358979323846;

// Spacing of centre-line samples along an arm. A few pixels: dense enough for a line fit, sparse
// enough that neighbouring samples' noise (through the blur) is nearly independent.
constexpr double kTraceStepPx = 3.0;
// Profile sampling step across the paint, px.
constexpr double kProfileStepPx = 0.5;
// A trace stops after this many consecutive profiles without a clean pair of edges (the paint ends,
// another line crosses, an occluder).
constexpr int kTraceMaxMisses = 3;
// A trace has left its line (kinkIndex) where its next points run straight (RMS about their line
// at most this, px, or that of the points before) in a direction turned by a junction's angle.
constexpr double kKinkRmsPx = 0.5;
// Shortest stretch of an arm cut by the image border that counts untraced (detectJunctions).
constexpr int kMinCutArmPx = 5;

struct Segment {
    Eigen::Vector2d a, b;
};

// A straight line grouped from collinear Hough segments: a point, a unit direction, the extent of
// its segments along the direction and a paint width estimate.
struct LineGroup {
    Eigen::Vector2d point = Eigen::Vector2d::Zero();
    Eigen::Vector2d dir = Eigen::Vector2d::UnitX();
    double t_min = 0.0;
    double t_max = 0.0;
    std::vector<Eigen::Vector2d> ends;
    double length() const { return t_max - t_min; }
};

double sampleBilinear(const cv::Mat &img, double x, double y)
{
    const int x0 = int(std::floor(x));
    const int y0 = int(std::floor(y));
    if (x0 < 0 || y0 < 0 || x0 + 1 >= img.cols || y0 + 1 >= img.rows)
        return std::numeric_limits<double>::quiet_NaN();
    const double fx = x - x0;
    const double fy = y - y0;
    const float *r0 = img.ptr<float>(y0);
    const float *r1 = img.ptr<float>(y0 + 1);
    return (1 - fy) * ((1 - fx) * r0[x0] + fx * r0[x0 + 1]) +
           fy * ((1 - fx) * r1[x0] + fx * r1[x0 + 1]);
}

bool maskAt(const cv::Mat &mask, const Eigen::Vector2d &p)
{
    const int x = int(std::lround(p.x()));
    const int y = int(std::lround(p.y()));
    if (x < 0 || y < 0 || x >= mask.cols || y >= mask.rows)
        return false;
    return mask.at<std::uint8_t>(y, x) != 0;
}

bool insideImage(const cv::Mat &img, const Eigen::Vector2d &p, double margin)
{
    return p.x() >= margin && p.y() >= margin && p.x() <= img.cols - 1 - margin &&
           p.y() <= img.rows - 1 - margin;
}

// Zhang-Suen thinning of a 0/255 mask into a one-pixel skeleton (the paint's centre lines).
cv::Mat thin(const cv::Mat &mask)
{
    cv::Mat img;
    cv::threshold(mask, img, 0, 1, cv::THRESH_BINARY);
    cv::copyMakeBorder(img, img, 1, 1, 1, 1, cv::BORDER_CONSTANT, 0);
    std::vector<cv::Point> remove;
    bool changed = true;
    while (changed) {
        changed = false;
        for (int pass = 0; pass < 2; ++pass) {
            remove.clear();
            for (int y = 1; y < img.rows - 1; ++y) {
                const std::uint8_t *up = img.ptr<std::uint8_t>(y - 1);
                const std::uint8_t *row = img.ptr<std::uint8_t>(y);
                const std::uint8_t *dn = img.ptr<std::uint8_t>(y + 1);
                for (int x = 1; x < img.cols - 1; ++x) {
                    if (!row[x])
                        continue;
                    const int p2 = up[x], p3 = up[x + 1], p4 = row[x + 1], p5 = dn[x + 1],
                              p6 = dn[x], p7 = dn[x - 1], p8 = row[x - 1], p9 = up[x - 1];
                    const int b = p2 + p3 + p4 + p5 + p6 + p7 + p8 + p9;
                    if (b < 2 || b > 6)
                        continue;
                    const int a = (!p2 && p3) + (!p3 && p4) + (!p4 && p5) + (!p5 && p6) +
                                  (!p6 && p7) + (!p7 && p8) + (!p8 && p9) + (!p9 && p2);
                    if (a != 1)
                        continue;
                    if (pass == 0 ? (p2 * p4 * p6 == 0 && p4 * p6 * p8 == 0)
                                  : (p2 * p4 * p8 == 0 && p2 * p6 * p8 == 0))
                        remove.emplace_back(x, y);
                }
            }
            for (const cv::Point &p : remove)
                img.at<std::uint8_t>(p) = 0;
            changed = changed || !remove.empty();
        }
    }
    return img(cv::Rect(1, 1, mask.cols, mask.rows)) * 255;
}

// White as paint is, in sun or in shade: the channels' spread small for the brightness (not the
// yellow of a goal or the green of the carpet).
bool paintWhite(const cv::Vec3b &c)
{
    const int hi = std::max({c[0], c[1], c[2]});
    const int lo = std::min({c[0], c[1], c[2]});
    return hi - lo < 40 + hi / 4;
}

// Bright ridges: pixels brighter than the grey image kRidgeOffsetPx to both sides, across one of
// four directions, by half the paint threshold, and white as paint is. A line 1-2 px wide, which
// the paint mask's opening (against speckle) removes, is one; inside a wider line's paint no
// pixel is.
constexpr int kRidgeOffsetPx = 2;

cv::Mat ridgePixels(const cv::Mat &bgr, const cv::Mat &grey, double threshold)
{
    cv::Mat ridge(grey.size(), CV_8UC1, cv::Scalar(0));
    const std::array<cv::Point, 4> across = {cv::Point(kRidgeOffsetPx, 0), cv::Point(0, kRidgeOffsetPx),
                                             cv::Point(kRidgeOffsetPx, kRidgeOffsetPx),
                                             cv::Point(kRidgeOffsetPx, -kRidgeOffsetPx)};
    const int m = kRidgeOffsetPx;
    for (int y = m; y < grey.rows - m; ++y) {
        const cv::Vec3b *c = bgr.ptr<cv::Vec3b>(y);
        for (int x = m; x < grey.cols - m; ++x) {
            if (!paintWhite(c[x]))
                continue;
            const float g = grey.at<float>(y, x);
            for (const cv::Point &o : across) {
                const float side = std::max(grey.at<float>(y + o.y, x + o.x), grey.at<float>(y - o.y, x - o.x));
                if (g - side > 0.5 * threshold) {
                    ridge.at<std::uint8_t>(y, x) = 255;
                    break;
                }
            }
        }
    }
    return ridge;
}

// Far lines 1-2 px wide that the paint mask lost, as strokes of ridge pixels: one-pixel gaps
// closed, kept where at least kMinStrokePx long, on average at most kMaxStrokeWidthPx wide, and
// mostly (kMinStrokeNew) off the paint (within a pixel) already there. Speckle and texture make
// short blobs; a far touch line runs across the whole view (point3 top of the real frames); the
// ridge along a line the mask has would only widen it by its blur.
constexpr double kMinStrokePx = 30.0;
constexpr double kMaxStrokeWidthPx = 3.0;
constexpr double kMinStrokeNew = 0.5;

cv::Mat thinLineStrokes(const cv::Mat &ridge, const cv::Mat &paint)
{
    cv::Mat closed;
    cv::morphologyEx(ridge, closed, cv::MORPH_CLOSE, cv::getStructuringElement(cv::MORPH_RECT, cv::Size(3, 3)));
    cv::Mat labels, stats, centroids;
    const int n = cv::connectedComponentsWithStats(closed, labels, stats, centroids, 8, CV_32S);
    cv::Mat near_paint;
    cv::dilate(paint, near_paint, cv::getStructuringElement(cv::MORPH_RECT, cv::Size(3, 3)));
    std::vector<int> fresh(std::size_t(std::max(n, 1)), 0);
    for (int y = 0; y < ridge.rows; ++y)
        for (int x = 0; x < ridge.cols; ++x)
            if (!near_paint.at<std::uint8_t>(y, x))
                ++fresh[std::size_t(labels.at<int>(y, x))];
    std::vector<char> keep(std::size_t(std::max(n, 1)), 0);
    for (int l = 1; l < n; ++l) {
        const double length = std::hypot(double(stats.at<int>(l, cv::CC_STAT_WIDTH)),
                                          double(stats.at<int>(l, cv::CC_STAT_HEIGHT)));
        const double area = double(stats.at<int>(l, cv::CC_STAT_AREA));
        keep[std::size_t(l)] = length >= kMinStrokePx && area <= kMaxStrokeWidthPx * length &&
                                       double(fresh[std::size_t(l)]) >= kMinStrokeNew * area
                                   ? 1
                                   : 0;
    }
    cv::Mat out(ridge.size(), CV_8UC1, cv::Scalar(0));
    for (int y = 0; y < ridge.rows; ++y)
        for (int x = 0; x < ridge.cols; ++x)
            if (keep[std::size_t(labels.at<int>(y, x))])
                out.at<std::uint8_t>(y, x) = 255;
    return out;
}

// Paint mask: bright relative to the local background (white top-hat) and unsaturated (white,
// not the yellow of a goal or the green of the carpet), with the thin far lines' strokes.
cv::Mat paintMask(const cv::Mat &bgr, const cv::Mat &grey, const CornerDetectorOptions &options,
                  cv::Mat *ridges = nullptr)
{
    const int k = 2 * int(options.max_width_px) + 1;
    cv::Mat opened, tophat;
    cv::morphologyEx(grey, opened, cv::MORPH_OPEN,
                     cv::getStructuringElement(cv::MORPH_RECT, cv::Size(k, k)));
    tophat = grey - opened;
    // The threshold follows the image's contrast: a fraction of the brightest paint, so a dim
    // real frame and a crisp rendered one both work.
    cv::Mat flat = tophat.reshape(1, 1).clone();
    std::vector<float> values(flat.begin<float>(), flat.end<float>());
    const std::size_t nth = std::size_t(0.995 * double(values.size() - 1));
    std::nth_element(values.begin(), values.begin() + long(nth), values.end());
    const double threshold = std::max(options.min_contrast, 0.4 * double(values[nth]));

    cv::Mat mask(grey.size(), CV_8UC1, cv::Scalar(0));
    for (int y = 0; y < grey.rows; ++y) {
        const float *t = tophat.ptr<float>(y);
        const cv::Vec3b *c = bgr.ptr<cv::Vec3b>(y);
        std::uint8_t *m = mask.ptr<std::uint8_t>(y);
        for (int x = 0; x < grey.cols; ++x) {
            m[x] = (t[x] > threshold && paintWhite(c[x])) ? 255 : 0;
        }
    }
    cv::morphologyEx(mask, mask, cv::MORPH_OPEN,
                     cv::getStructuringElement(cv::MORPH_RECT, cv::Size(2, 2)));
    cv::Mat ridge = ridgePixels(bgr, grey, threshold);
    mask |= thinLineStrokes(ridge, mask);
    if (ridges)
        *ridges = std::move(ridge);
    return mask;
}

// Carpet-coloured pixels (1, else 0): green above red, blue well below green (a real carpet is
// yellowish green and nearly black in shade; a white wall or a grey room tinted green is not),
// judged on a slightly blurred image, since a real carpet's green is speckled (fibres, JPEG).
cv::Mat carpetGreen(const cv::Mat &bgr)
{
    constexpr int kMinGreen = 20; // darker is not judged
    cv::Mat green(bgr.size(), CV_8UC1);
    cv::Mat smooth;
    cv::blur(bgr, smooth, cv::Size(5, 5));
    for (int y = 0; y < bgr.rows; ++y) {
        const cv::Vec3b *c = smooth.ptr<cv::Vec3b>(y);
        std::uint8_t *out = green.ptr<std::uint8_t>(y);
        for (int x = 0; x < bgr.cols; ++x) {
            const int b = c[x][0], g = c[x][1], r = c[x][2];
            out[x] = g > r + 2 && 5 * b < 3 * g && g > kMinGreen ? 1 : 0;
        }
    }
    return green;
}

// Per image column the row where the carpet begins: the topmost row from which the next rows
// are mostly green, then the lower convex envelope of those rows over the columns (the field seen
// from inside is convex in the image; goals and robots standing on it interrupt the green but not
// the envelope). Empty when hardly any of the frame is green (carpetGreen).
std::vector<double> carpetTop(const cv::Mat &green, const cv::Mat &paint)
{
    constexpr int kRun = 12;           // rows that must be mostly green below the boundary
    constexpr double kRunFraction = 0.7;
    const int w = green.cols, h = green.rows;
    if (cv::countNonZero(green) < 0.05 * double(w) * double(h))
        return {};
    // The carpet is the green reached from the bottom of the image: a scan upwards stops after
    // kMaxGap rows that are neither mostly green nor paint, so green specks in the room above (a
    // curtain, a dark corner the camera tints green) do not lift the boundary to them. Lines and
    // balls on the carpet are shorter than that gap (paint does not count towards it).
    const int max_gap = std::max(40, h / 10);
    std::vector<double> top(static_cast<std::size_t>(w), static_cast<double>(h));
    for (int x = 0; x < w; ++x) {
        int run = 0, gap = 0;
        bool started = false;
        // Scan upwards keeping a window sum of the kRun rows below each row.
        for (int y = h - 1; y >= 0; --y) {
            run += green.at<std::uint8_t>(y, x);
            if (y + kRun < h)
                run -= green.at<std::uint8_t>(y + kRun, x);
            if (y + kRun > h)
                continue;
            if (run >= int(kRunFraction * kRun)) {
                top[std::size_t(x)] = y;
                started = true;
                gap = 0;
            } else if (started && !paint.at<std::uint8_t>(y, x) && ++gap > max_gap) {
                break;
            }
        }
    }
    // A median over neighbouring columns removes narrow spikes both ways: a goal post or a ball
    // cutting the green short, a strip of window or foliage above the field lifting it.
    {
        constexpr int kHalf = 15;
        std::vector<double> smooth(top.size());
        std::vector<double> win;
        for (int x = 0; x < w; ++x) {
            win.clear();
            for (int k = std::max(0, x - kHalf); k <= std::min(w - 1, x + kHalf); ++k)
                win.push_back(top[std::size_t(k)]);
            std::nth_element(win.begin(), win.begin() + long(win.size() / 2), win.end());
            smooth[std::size_t(x)] = win[win.size() / 2];
        }
        top = std::move(smooth);
    }
    // Lower convex envelope (in image rows, y down) of the points (x, top): monotone chain.
    std::vector<Eigen::Vector2d> hull;
    for (int x = 0; x < w; ++x) {
        if (top[std::size_t(x)] >= h)
            continue;
        const Eigen::Vector2d p(x, top[std::size_t(x)]);
        while (hull.size() >= 2) {
            const Eigen::Vector2d &a = hull[hull.size() - 2], &b = hull.back();
            const double cross = (b.x() - a.x()) * (p.y() - a.y()) - (b.y() - a.y()) * (p.x() - a.x());
            if (cross <= 0.0)
                hull.pop_back();
            else
                break;
        }
        hull.push_back(p);
    }
    if (hull.empty())
        return {};
    std::vector<double> env(static_cast<std::size_t>(w), hull.front().y());
    for (std::size_t i = 0; i + 1 < hull.size(); ++i)
        for (int x = int(hull[i].x()); x <= int(hull[i + 1].x()); ++x) {
            const double t = (x - hull[i].x()) / std::max(1.0, hull[i + 1].x() - hull[i].x());
            env[std::size_t(x)] = hull[i].y() + t * (hull[i + 1].y() - hull[i].y());
        }
    for (int x = int(hull.back().x()); x < w; ++x)
        env[std::size_t(x)] = hull.back().y();
    // The envelope bridges dips (obstacles) but follows any column reaching high; a stretch of
    // green-tinted room wider than the median (a pillar, a door frame, foliage in a window) would
    // lift the whole boundary. It may rise at most kLift px above the wide median of the columns.
    constexpr int kWideHalf = 60;
    constexpr double kLift = 30.0;
    std::vector<double> win;
    for (int x = 0; x < w; ++x) {
        win.clear();
        for (int k = std::max(0, x - kWideHalf); k <= std::min(w - 1, x + kWideHalf); ++k)
            win.push_back(top[std::size_t(k)]);
        std::nth_element(win.begin(), win.begin() + long(win.size() / 2), win.end());
        env[std::size_t(x)] = std::max(env[std::size_t(x)], win[win.size() / 2] - kLift);
    }
    return env;
}

std::vector<LineGroup> groupSegments(std::vector<Segment> segments)
{
    std::sort(segments.begin(), segments.end(), [](const Segment &l, const Segment &r) {
        return (l.b - l.a).squaredNorm() > (r.b - r.a).squaredNorm();
    });
    constexpr double kAngleTol = 0.09; // rad: lens curvature bends a long line by a few degrees
    constexpr double kOffsetTol = 3.0; // px
    constexpr double kGapTol = 25.0;   // px along the line
    std::vector<LineGroup> groups;
    auto refit = [](LineGroup &g) {
        Eigen::Vector2d mean = Eigen::Vector2d::Zero();
        for (const auto &p : g.ends)
            mean += p;
        mean /= double(g.ends.size());
        Eigen::Matrix2d cov = Eigen::Matrix2d::Zero();
        for (const auto &p : g.ends)
            cov += (p - mean) * (p - mean).transpose();
        Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> es(cov);
        g.point = mean;
        g.dir = es.eigenvectors().col(1);
        g.t_min = 1e18;
        g.t_max = -1e18;
        for (const auto &p : g.ends) {
            const double t = g.dir.dot(p - mean);
            g.t_min = std::min(g.t_min, t);
            g.t_max = std::max(g.t_max, t);
        }
    };
    for (const Segment &s : segments) {
        const Eigen::Vector2d d = (s.b - s.a).normalized();
        bool merged = false;
        for (LineGroup &g : groups) {
            if (std::abs(d.x() * g.dir.y() - d.y() * g.dir.x()) > std::sin(kAngleTol))
                continue;
            const Eigen::Vector2d n(-g.dir.y(), g.dir.x());
            if (std::abs(n.dot(s.a - g.point)) > kOffsetTol ||
                std::abs(n.dot(s.b - g.point)) > kOffsetTol)
                continue;
            const double ta = g.dir.dot(s.a - g.point);
            const double tb = g.dir.dot(s.b - g.point);
            if (std::min(ta, tb) > g.t_max + kGapTol || std::max(ta, tb) < g.t_min - kGapTol)
                continue;
            g.ends.push_back(s.a);
            g.ends.push_back(s.b);
            refit(g);
            merged = true;
            break;
        }
        if (!merged) {
            LineGroup g;
            g.ends = {s.a, s.b};
            refit(g);
            groups.push_back(g);
        }
    }
    return groups;
}

// Width of the paint run through p across direction n, from the mask (coarse; for gating).
double maskRunWidth(const cv::Mat &mask, const Eigen::Vector2d &p, const Eigen::Vector2d &n,
                    double max_px)
{
    if (!maskAt(mask, p))
        return 0.0;
    double w = 1.0;
    for (double sign : {-1.0, 1.0}) {
        for (double s = 1.0; s < max_px; s += 1.0) {
            if (!maskAt(mask, p + sign * s * n))
                break;
            w += 1.0;
        }
    }
    return w;
}

// Fraction of samples along a ray from x (distances s0..s1) that lie on paint, allowing the
// centre to wander by tol px sideways (the line is not exactly where the coarse estimate says).
double paintFraction(const cv::Mat &mask, const Eigen::Vector2d &x, const Eigen::Vector2d &d,
                     double s0, double s1, double tol)
{
    const Eigen::Vector2d n(-d.y(), d.x());
    int on = 0, total = 0;
    for (double s = s0; s <= s1; s += 1.5) {
        const Eigen::Vector2d p = x + s * d;
        if (!insideImage(mask, p, 1.0))
            break;
        ++total;
        bool hit = false;
        for (double o = -tol; o <= tol && !hit; o += 1.0)
            hit = maskAt(mask, p + o * n);
        on += hit ? 1 : 0;
    }
    if (total < 4)
        return 0.0;
    return double(on) / double(total);
}

struct ProfileHit {
    bool ok = false;
    Eigen::Vector2d centre = Eigen::Vector2d::Zero();
    double width = 0.0;
};

// Both edges of the paint on a profile across the line through p (normal n), sub-pixel. The
// edges are searched only near where a line of the expected width centred on p would have them,
// so a neighbouring line in an acute corner does not capture the profile.
ProfileHit profileEdges(const cv::Mat &grey, const Eigen::Vector2d &p, const Eigen::Vector2d &n,
                        double width, double min_edge)
{
    ProfileHit hit;
    const double half_range = 0.5 * width + 6.0;
    const int count = int(2.0 * half_range / kProfileStepPx) + 1;
    std::vector<double> v(static_cast<std::size_t>(count));
    for (int i = 0; i < count; ++i) {
        const double o = -half_range + i * kProfileStepPx;
        const Eigen::Vector2d q = p + o * n;
        v[std::size_t(i)] = sampleBilinear(grey, q.x(), q.y());
        if (std::isnan(v[std::size_t(i)]))
            return hit;
    }
    // Central-difference gradient over +-1 px, smoothing the sensor noise a little.
    std::vector<double> g(std::size_t(count), 0.0);
    for (int i = 2; i + 2 < count; ++i)
        g[std::size_t(i)] = (v[std::size_t(i + 2)] - v[std::size_t(i - 2)]) / (4.0 * kProfileStepPx);
    auto index = [&](double offset) {
        return std::clamp(int(std::lround((offset + half_range) / kProfileStepPx)), 2, count - 3);
    };
    const double slack = std::max(2.5, 0.3 * width);
    int imax = -1, imin = -1;
    for (int i = index(-0.5 * width - slack); i <= index(-0.5 * width + slack); ++i)
        if (imax < 0 || g[std::size_t(i)] > g[std::size_t(imax)])
            imax = i;
    for (int i = index(0.5 * width - slack); i <= index(0.5 * width + slack); ++i)
        if (imin < 0 || g[std::size_t(i)] < g[std::size_t(imin)])
            imin = i;
    if (imax < 3 || imin < 3 || imax + 3 >= count || imin + 3 >= count || imin <= imax)
        return hit;
    if (g[std::size_t(imax)] < min_edge || -g[std::size_t(imin)] < min_edge)
        return hit;
    auto refine = [&](int i) {
        const double a = g[std::size_t(i - 1)], b = g[std::size_t(i)], c = g[std::size_t(i + 1)];
        const double den = a - 2.0 * b + c;
        const double off = std::abs(den) > 1e-12 ? 0.5 * (a - c) / den : 0.0;
        return -half_range + (i + std::clamp(off, -0.5, 0.5)) * kProfileStepPx;
    };
    const double e0 = refine(imax);
    const double e1 = refine(imin);
    hit.ok = e1 > e0;
    hit.centre = p + 0.5 * (e0 + e1) * n;
    hit.width = e1 - e0;
    return hit;
}

// Direction (unit, along the trace) and residual RMS of the straight line through pts[a, b).
std::pair<Eigen::Vector2d, double> lineThrough(const std::vector<Eigen::Vector2d> &pts,
                                               std::size_t a, std::size_t b)
{
    Eigen::Vector2d mean = Eigen::Vector2d::Zero();
    for (std::size_t k = a; k < b; ++k)
        mean += pts[k];
    mean /= double(b - a);
    Eigen::Matrix2d cov = Eigen::Matrix2d::Zero();
    for (std::size_t k = a; k < b; ++k)
        cov += (pts[k] - mean) * (pts[k] - mean).transpose();
    Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> es(cov);
    Eigen::Vector2d d = es.eigenvectors().col(1);
    if (d.dot(pts[b - 1] - pts[a]) < 0.0)
        d = -d;
    const double dof = double(std::max<std::size_t>(1, b - a - 2));
    const double rms = std::sqrt(std::max(0.0, es.eigenvalues()[0]) / dof);
    return {d, rms};
}

// Where a traced arm leaves its line: the first point from which the next kKinkRun points lie on
// a straight line (RMS at most kKinkRmsPx) turned by at least min_turn rad from the straight line
// through the preceding dozen points. Where the trace reaches another line at an acute angle (a T
// or L seen from the side: the goal area's corners), the other line's paint crosses the profile
// window at a shallow angle and still looks like one line of about the right width, and the
// trace follows it: those points belong to the other line and would make the arm's fit bend like
// a curve (and the junction be rejected as a crossing of the centre circle). min_turn is the
// smallest angle at which the detector takes two lines for a junction. A lens-bent line or the
// centre circle that turns that much between the two stretches also turns within the first,
// which must run straight; a real frame's wiggle (noise, blur, JPEG) is not straight either.
// Returns pts.size() when the arm does not kink.
std::size_t kinkIndex(const std::vector<Eigen::Vector2d> &pts, double min_turn)
{
    constexpr std::size_t kWindow = 12, kMinBefore = 5, kKinkRun = 6;
    const double min_cos = std::cos(min_turn);
    const double straight_cos = std::cos(0.25 * min_turn);
    for (std::size_t i = kMinBefore; i + kKinkRun <= pts.size(); ++i) {
        const std::size_t from = i > kWindow ? i - kWindow : 0;
        const auto [before, rms_before] = lineThrough(pts, from, i);
        const auto [after, rms_after] = lineThrough(pts, i, i + kKinkRun);
        if (before.dot(after) > min_cos || rms_after > std::max(kKinkRmsPx, rms_before))
            continue;
        // A corner, not a bend: the points before run straight (their halves turn by less than
        // a quarter of min_turn). A curve turning by min_turn between the two stretches turns
        // by more than that within the first one, whatever its radius.
        const std::size_t mid = (from + i) / 2;
        if (lineThrough(pts, from, mid).first.dot(lineThrough(pts, mid, i).first) >= straight_cos)
            return i;
    }
    return pts.size();
}

// Traces the paint's centre line from x along d, starting s0 px out.
JunctionArm traceArm(const cv::Mat &grey, const Eigen::Vector2d &x, Eigen::Vector2d d, double s0,
                     double width, double min_edge, double max_len, double max_width,
                     double min_turn)
{
    JunctionArm arm;
    arm.direction = d;
    arm.width_px = width;
    Eigen::Vector2d pred = x + s0 * d;
    int misses = 0;
    double w = width;
    int accepted = 0;
    // Near the junction the other line's paint may still spoil profiles (acute corners): misses
    // there do not end the trace.
    const double grace_px = s0 + 4.0 * width + 10.0;
    while (misses < kTraceMaxMisses || (arm.points_px.empty() && (pred - x).norm() < grace_px)) {
        if ((pred - x).norm() > max_len)
            break;
        const Eigen::Vector2d n(-d.y(), d.x());
        const double half = 0.5 * w + 6.0;
        if (!insideImage(grey, pred + half * n, 1.0) || !insideImage(grey, pred - half * n, 1.0))
            break;
        const ProfileHit h = profileEdges(grey, pred, n, w, min_edge);
        const bool good = h.ok && h.width > 0.5 * w && h.width < 1.7 * w + 2.0 &&
                          h.width < max_width && (h.centre - pred).norm() < std::max(2.0, 0.35 * w);
        if (good) {
            arm.points_px.push_back(h.centre);
            ++accepted;
            w = accepted < 3 ? h.width : 0.8 * w + 0.2 * h.width;
            misses = 0;
            // Direction from the recent points: follows the lens's bending of long lines.
            const std::size_t n_pts = arm.points_px.size();
            if (n_pts >= 4) {
                const std::size_t from = n_pts > 12 ? n_pts - 12 : 0;
                const Eigen::Vector2d chord = arm.points_px.back() - arm.points_px[from];
                if (chord.norm() > 6.0) {
                    const Eigen::Vector2d nd = chord.normalized();
                    if (nd.dot(d) > 0.9)
                        d = nd;
                }
            }
            pred = h.centre + kTraceStepPx * d;
        } else {
            ++misses;
            pred += kTraceStepPx * d;
        }
    }
    if (!arm.points_px.empty())
        arm.width_px = w;
    arm.points_px.resize(kinkIndex(arm.points_px, min_turn));
    return arm;
}

// Fit s = a + b t + c t^2 in the frame (origin o, tangent d, normal n) to points.
struct CurveFit {
    Eigen::Vector2d o, d, n;
    Eigen::Vector3d coef = Eigen::Vector3d::Zero();
    double sigma_a = 1.0;  ///< standard error of a (px)
    double scatter = 0.0;  ///< residual RMS of the points (px)
    double sigma_c = 0.0;  ///< standard error of the curvature coefficient c (1/px)
    bool ok = false;

    Eigen::Vector2d at(double t) const
    {
        return o + t * d + (coef[0] + coef[1] * t + coef[2] * t * t) * n;
    }
    Eigen::Vector2d tangent(double t) const
    {
        return (d + (coef[1] + 2.0 * coef[2] * t) * n).normalized();
    }
};

CurveFit fitCurve(const std::vector<Eigen::Vector2d> &pts, const Eigen::Vector2d &o,
                  const Eigen::Vector2d &d)
{
    CurveFit f;
    f.o = o;
    f.d = d;
    f.n = Eigen::Vector2d(-d.y(), d.x());
    if (pts.size() < 4)
        return f;
    double tmin = 1e18, tmax = -1e18;
    for (const auto &p : pts) {
        const double t = d.dot(p - o);
        tmin = std::min(tmin, t);
        tmax = std::max(tmax, t);
    }
    // The curvature term only where the points span enough to measure it; over short spans it
    // would just add noise to the extrapolation to the junction.
    const int terms = (pts.size() >= 10 && tmax - tmin > 40.0) ? 3 : 2;
    Eigen::MatrixXd A(long(pts.size()), terms);
    Eigen::VectorXd b(long(pts.size()));
    const double scale = std::max(1.0, std::max(std::abs(tmin), std::abs(tmax)));
    for (std::size_t i = 0; i < pts.size(); ++i) {
        const double t = d.dot(pts[i] - o) / scale;
        A(long(i), 0) = 1.0;
        A(long(i), 1) = t;
        if (terms == 3)
            A(long(i), 2) = t * t;
        b(long(i)) = f.n.dot(pts[i] - o);
    }
    const Eigen::VectorXd x = A.colPivHouseholderQr().solve(b);
    const Eigen::VectorXd r = A * x - b;
    const long dof = std::max<long>(1, long(pts.size()) - terms);
    f.scatter = std::sqrt(r.squaredNorm() / double(dof));
    const Eigen::MatrixXd cov = (A.transpose() * A).inverse() * f.scatter * f.scatter;
    f.sigma_a = std::sqrt(std::max(0.0, cov(0, 0)));
    f.coef[0] = x[0];
    f.coef[1] = x[1] / scale;
    if (terms == 3) {
        f.coef[2] = x[2] / (scale * scale);
        f.sigma_c = std::sqrt(std::max(0.0, cov(2, 2))) / (scale * scale);
    }
    f.ok = true;
    return f;
}

// Fraction of an arm's traced points (within reach px of x) with carpet beside them on both
// sides, 4 px beyond the paint's edges (clear of its blur): green at least kGreenMargin above red
// and blue, which a real carpet is in sun and in shade (yellowish) and a rendered one is (bluish),
// and a goal's net, a curtain or a wall is not.
constexpr int kGreenMargin = 8;

double carpetBeside(const cv::Mat &bgr, const JunctionArm &arm, double reach, const Eigen::Vector2d &x)
{
    const Eigen::Vector2d n(-arm.direction.y(), arm.direction.x());
    const double off = 0.5 * arm.width_px + 4.0;
    auto greenAt = [&](const Eigen::Vector2d &p) {
        const int u = int(std::lround(p.x())), v = int(std::lround(p.y()));
        if (u < 0 || v < 0 || u >= bgr.cols || v >= bgr.rows)
            return false;
        const cv::Vec3b c = bgr.at<cv::Vec3b>(v, u);
        return int(c[1]) >= std::max(int(c[0]), int(c[2])) + kGreenMargin;
    };
    int total = 0, both = 0;
    for (const Eigen::Vector2d &p : arm.points_px) {
        if ((p - x).norm() > reach)
            break;
        ++total;
        both += greenAt(p + off * n) && greenAt(p - off * n) ? 1 : 0;
    }
    return total > 0 ? double(both) / double(total) : 1.0;
}

// Whether every arm of a runs along one of b's near the junction, the same way: most of its
// points within reach px of a's crossing lie within half b's arm's width (+3 px) of that arm's
// points. The same junction found twice, b seeing more of it; two junctions on one line (an L
// and the T at the line's other end) have that line's arms pointing at each other.
bool armsAlong(const DetectedJunction &a, const DetectedJunction &b, double reach)
{
    for (const JunctionArm &arm : a.arms) {
        bool along = false;
        for (const JunctionArm &other : b.arms) {
            if (other.points_px.empty() || arm.direction.dot(other.direction) < std::cos(kPi / 6.0))
                continue;
            const double tol = 0.5 * other.width_px + 3.0;
            int near = 0, total = 0;
            for (const Eigen::Vector2d &p : arm.points_px) {
                if ((p - a.pixel).norm() > reach)
                    continue;
                ++total;
                near += std::any_of(other.points_px.begin(), other.points_px.end(),
                                    [&](const Eigen::Vector2d &q) { return (p - q).norm() <= tol; })
                            ? 1
                            : 0;
            }
            along = along || (total > 0 && 2 * near >= total);
        }
        if (!along)
            return false;
    }
    return !a.arms.empty();
}

struct Candidate {
    Eigen::Vector2d x;
    std::array<Eigen::Vector2d, 2> dir; ///< line directions
    std::array<std::array<bool, 2>, 2> arm; ///< [line][+/-]
    std::array<double, 2> width;
    int arms = 0;
};

} // namespace

std::vector<DetectedJunction> detectJunctions(const cv::Mat &bgr,
                                              const CornerDetectorOptions &options)
{
    std::vector<DetectedJunction> out;
    if (bgr.empty() || bgr.type() != CV_8UC3)
        return out;
    cv::Mat grey8, grey;
    cv::cvtColor(bgr, grey8, cv::COLOR_BGR2GRAY);
    grey8.convertTo(grey, CV_32F);
    cv::Mat ridges;
    const cv::Mat mask = paintMask(bgr, grey, options, &ridges);
    const cv::Mat skeleton = thin(mask);

    std::vector<cv::Vec4i> raw;
    cv::HoughLinesP(skeleton, raw, 1.0, kPi / 180.0, 12, 12.0, 3.0);
    std::vector<Segment> segments;
    for (const cv::Vec4i &l : raw)
        segments.push_back({Eigen::Vector2d(l[0], l[1]), Eigen::Vector2d(l[2], l[3])});
    const std::vector<LineGroup> lines = groupSegments(segments);

    const cv::Mat green = carpetGreen(bgr);
    const std::vector<double> carpet = options.carpet_only ? carpetTop(green, mask) : std::vector<double>{};
    auto onCarpet = [&](const Eigen::Vector2d &x) {
        if (carpet.empty())
            return true;
        const int col = std::clamp(int(std::lround(x.x())), 0, int(carpet.size()) - 1);
        return x.y() >= carpet[std::size_t(col)] - 3.0;
    };

    // Edge strength a profile must show: a fraction of the paint's contrast threshold per pixel.
    const double min_edge = 0.25 * options.min_contrast;

    std::vector<Candidate> candidates;
    for (std::size_t i = 0; i < lines.size(); ++i) {
        for (std::size_t j = i + 1; j < lines.size(); ++j) {
            const LineGroup &a = lines[i];
            const LineGroup &b = lines[j];
            if (a.length() < 15.0 || b.length() < 15.0)
                continue;
            const double sin_angle = std::abs(a.dir.x() * b.dir.y() - a.dir.y() * b.dir.x());
            if (sin_angle < std::sin(options.min_angle_rad))
                continue;
            // Intersection of the two lines.
            Eigen::Matrix2d m;
            m.col(0) = a.dir;
            m.col(1) = -b.dir;
            const Eigen::Vector2d ts = m.inverse() * (b.point - a.point);
            const Eigen::Vector2d x = a.point + ts[0] * a.dir;
            if (!insideImage(grey, x, 2.0) || !onCarpet(x))
                continue;
            constexpr double kReach = 20.0; // px a junction may lie beyond a segment's end
            if (ts[0] < a.t_min - kReach || ts[0] > a.t_max + kReach)
                continue;
            const double tb = b.dir.dot(x - b.point);
            if (tb < b.t_min - kReach || tb > b.t_max + kReach)
                continue;

            Candidate c;
            c.x = x;
            c.dir = {a.dir, b.dir};
            for (int k = 0; k < 2; ++k) {
                const LineGroup &g = k == 0 ? a : b;
                const double t_mid = 0.5 * (g.t_min + g.t_max);
                const Eigen::Vector2d n(-g.dir.y(), g.dir.x());
                c.width[std::size_t(k)] =
                    std::max(2.0, maskRunWidth(mask, g.point + t_mid * g.dir, n,
                                               options.max_width_px));
            }
            if (std::max(c.width[0], c.width[1]) >= options.max_width_px)
                continue;
            // An arm starts where the other line's paint ends.
            c.arms = 0;
            for (int k = 0; k < 2; ++k) {
                const double other_half = 0.5 * c.width[std::size_t(1 - k)];
                const double s0 = other_half / sin_angle + 3.0;
                for (int s = 0; s < 2; ++s) {
                    const Eigen::Vector2d d = (s == 0 ? 1.0 : -1.0) * c.dir[std::size_t(k)];
                    const bool present = paintFraction(mask, x, d, s0, s0 + 18.0, 2.0) > 0.8;
                    c.arm[std::size_t(k)][std::size_t(s)] = present;
                    c.arms += present ? 1 : 0;
                }
            }
            const bool both_lines = (c.arm[0][0] || c.arm[0][1]) && (c.arm[1][0] || c.arm[1][1]);
            if (!both_lines)
                continue;
            // Between the arms there must be carpet: a white robot, goal or ball fills it.
            bool clutter = false;
            for (int s0i = 0; s0i < 2 && !clutter; ++s0i) {
                for (int s1i = 0; s1i < 2 && !clutter; ++s1i) {
                    const Eigen::Vector2d d0 = (s0i == 0 ? 1.0 : -1.0) * c.dir[0];
                    const Eigen::Vector2d d1 = (s1i == 0 ? 1.0 : -1.0) * c.dir[1];
                    const Eigen::Vector2d bis = (d0 + d1).normalized();
                    const double half_angle = 0.5 * std::acos(std::clamp(d0.dot(d1), -1.0, 1.0));
                    const double h = 0.5 * std::max(c.width[0], c.width[1]);
                    const double s = (h + 3.0) / std::max(0.1, std::sin(half_angle)) + 2.0;
                    if (paintFraction(mask, x, bis, s, s + 8.0, 0.0) > 0.34)
                        clutter = true;
                }
            }
            if (clutter)
                continue;
            candidates.push_back(c);
        }
    }

    // One candidate per place: the most arms, then the longest lines (found first).
    std::vector<bool> dropped(candidates.size(), false);
    for (std::size_t i = 0; i < candidates.size(); ++i) {
        for (std::size_t j = 0; j < candidates.size(); ++j) {
            if (i == j || dropped[j] || dropped[i])
                continue;
            const double tol = 0.5 * std::max(candidates[i].width[0], candidates[i].width[1]) + 6.0;
            if ((candidates[i].x - candidates[j].x).norm() < tol &&
                (candidates[j].arms > candidates[i].arms ||
                 (candidates[j].arms == candidates[i].arms && j < i)))
                dropped[i] = true;
        }
    }

    for (std::size_t ci = 0; ci < candidates.size(); ++ci) {
        if (dropped[ci])
            continue;
        const Candidate &c = candidates[ci];
        const double sin_angle =
            std::abs(c.dir[0].x() * c.dir[1].y() - c.dir[0].y() * c.dir[1].x());
        // Trace every present arm, then fit each line from its arms' points near the junction.
        std::array<std::vector<JunctionArm>, 2> arms_of;
        std::array<std::vector<Eigen::Vector2d>, 2> near;
        bool lost = false;
        for (int k = 0; k < 2 && !lost; ++k) {
            // Profiles start where the other line's paint (and its blur) is clear of this line's
            // profile window: in an acute corner that is far from the junction, and points closer
            // would pull the fitted centre line towards the other line.
            const double s0 =
                (0.5 * c.width[std::size_t(1 - k)] + 0.5 * c.width[std::size_t(k)] + 5.0) /
                sin_angle;
            for (int s = 0; s < 2; ++s) {
                if (!c.arm[std::size_t(k)][std::size_t(s)])
                    continue;
                const Eigen::Vector2d d = (s == 0 ? 1.0 : -1.0) * c.dir[std::size_t(k)];
                const double max_len = options.max_trace_px > 0.0 ? options.max_trace_px : 1e9;
                JunctionArm arm = traceArm(grey, c.x, d, s0, c.width[std::size_t(k)], min_edge,
                                           max_len, options.max_width_px, options.min_angle_rad);
                if (arm.points_px.size() < 4) {
                    lost = true;
                    break;
                }
                // Arms run on the carpet: one climbing above the field's boundary is a goal
                // post or a wall standing on the line, not paint.
                std::size_t on = 0, n_near = 0;
                for (const auto &p : arm.points_px)
                    if ((p - c.x).norm() <= options.fit_length_px + s0) {
                        near[std::size_t(k)].push_back(p);
                        ++n_near;
                        on += onCarpet(p) ? 1 : 0;
                    }
                if (double(on) < 0.75 * double(n_near)) {
                    lost = true;
                    break;
                }
                // Paint lies on the carpet, so carpet is beside it on both sides; a goal post
                // or its base bar (the goal's net, the room behind) is not, even where the
                // carpet's boundary, misled by a dark goal, passes above it.
                if (!carpet.empty() && carpetBeside(bgr, arm, options.fit_length_px + s0, c.x) < 0.5) {
                    lost = true;
                    break;
                }
                arms_of[std::size_t(k)].push_back(std::move(arm));
            }
        }
        if (lost)
            continue;
        std::array<CurveFit, 2> fit;
        for (int k = 0; k < 2; ++k) {
            if (near[std::size_t(k)].size() < 4)
                lost = true;
            else
                fit[std::size_t(k)] = fitCurve(near[std::size_t(k)], c.x, c.dir[std::size_t(k)]);
            lost = lost || !fit[std::size_t(k)].ok;
        }
        // A line that bends like the centre circle meets the other line in a curve-line
        // crossing, not a junction of straight lines: its position and type mean nothing here.
        // Only a bend the points measure clearly (4 standard errors) counts: over a short arm
        // the noise alone gives radii of a few hundred px.
        for (int k = 0; k < 2 && !lost; ++k) {
            const CurveFit &cf = fit[std::size_t(k)];
            lost = 2.0 * std::abs(cf.coef[2]) * options.min_line_radius_px > 1.0 &&
                   std::abs(cf.coef[2]) > 4.0 * cf.sigma_c;
        }
        if (lost)
            continue;
        // Newton on (t0, t1): curve0(t0) = curve1(t1).
        Eigen::Vector2d t(0.0, 0.0);
        for (int it = 0; it < 8; ++it) {
            const Eigen::Vector2d r = fit[0].at(t[0]) - fit[1].at(t[1]);
            Eigen::Matrix2d J;
            J.col(0) = fit[0].d + (fit[0].coef[1] + 2 * fit[0].coef[2] * t[0]) * fit[0].n;
            J.col(1) = -(fit[1].d + (fit[1].coef[1] + 2 * fit[1].coef[2] * t[1]) * fit[1].n);
            t -= J.inverse() * r;
        }
        DetectedJunction dj;
        dj.pixel = fit[0].at(t[0]);
        if (!std::isfinite(dj.pixel.x()) || (dj.pixel - c.x).norm() > 10.0)
            continue;
        // Covariance of the intersection from each line's offset uncertainty along its normal.
        Eigen::Matrix2d N;
        N.row(0) = fit[0].n.transpose();
        N.row(1) = fit[1].n.transpose();
        const Eigen::Matrix2d Ni = N.inverse();
        const Eigen::Matrix2d cov =
            Ni * Eigen::Vector2d(fit[0].sigma_a * fit[0].sigma_a, fit[1].sigma_a * fit[1].sigma_a)
                     .asDiagonal() *
            Ni.transpose();
        dj.sigma_px = std::sqrt(0.5 * cov.trace());
        const Eigen::Vector2d tan0 = fit[0].tangent(t[0]);
        const Eigen::Vector2d tan1 = fit[1].tangent(t[1]);
        dj.angle_rad = std::acos(std::clamp(std::abs(tan0.dot(tan1)), 0.0, 1.0));
        // An arm the coarse crossing missed where the image border leaves only a few pixels of
        // it (a thin line running on past a wide one to the border, 5-10 px away: point3 top of
        // the real frames), tested again from the refined crossing. Too short to trace or to
        // keep as a stroke, it counts when, from where the other line's paint ends along it up
        // to the border, a ridge or paint runs all the way (at least kMinCutArmPx).
        for (int k = 0; k < 2; ++k) {
            const Eigen::Vector2d tan = k == 0 ? tan0 : tan1;
            const Eigen::Vector2d across(-tan.y(), tan.x());
            for (int s = 0; s < 2; ++s) {
                if (c.arm[std::size_t(k)][std::size_t(s)])
                    continue;
                const Eigen::Vector2d d =
                    (tan.dot(c.dir[std::size_t(k)]) >= 0.0 ? 1.0 : -1.0) * (s == 0 ? 1.0 : -1.0) * tan;
                const double s0 = 0.5 * c.width[std::size_t(1 - k)] / sin_angle + 3.0;
                if (insideImage(grey, dj.pixel + (s0 + 18.0) * d, 1.0))
                    continue; // room to see it whole: the coarse test's verdict stands
                // Out of the other line's paint: from a half width of a line 2 px wide on, to
                // where the mask ends.
                double q = 1.0 / sin_angle;
                while (insideImage(grey, dj.pixel + q * d, 1.0) && maskAt(mask, dj.pixel + q * d))
                    q += 1.0;
                q += 1.0;
                JunctionArm cut;
                cut.direction = d;
                cut.width_px = c.width[std::size_t(k)];
                int total = 0, on = 0;
                for (; insideImage(grey, dj.pixel + q * d, double(kRidgeOffsetPx)); q += 1.0) {
                    const Eigen::Vector2d p = dj.pixel + q * d;
                    ++total;
                    bool hit = false;
                    for (double o = -1.0; o <= 1.0 && !hit; o += 1.0)
                        hit = maskAt(mask, p + o * across) || maskAt(ridges, p + o * across);
                    on += hit ? 1 : 0;
                    cut.points_px.push_back(p);
                }
                if (total < kMinCutArmPx || on < 0.8 * total)
                    continue;
                arms_of[std::size_t(k)].push_back(std::move(cut));
            }
        }
        // Order: for a T the through line first.
        int through = arms_of[0].size() >= arms_of[1].size() ? 0 : 1;
        for (int kk = 0; kk < 2; ++kk) {
            const int k = kk == 0 ? through : 1 - through;
            const Eigen::Vector2d tan = k == 0 ? tan0 : tan1;
            for (JunctionArm &arm : arms_of[std::size_t(k)]) {
                arm.direction = tan.dot(arm.direction) >= 0.0 ? tan : Eigen::Vector2d(-tan);
                dj.arms.push_back(std::move(arm));
            }
        }
        const std::size_t n0 = arms_of[std::size_t(through)].size();
        const std::size_t n1 = arms_of[std::size_t(1 - through)].size();
        if (n0 == 1 && n1 == 1)
            dj.type = JunctionType::L;
        else if (n0 == 2 && n1 == 1)
            dj.type = JunctionType::T;
        else
            dj.type = JunctionType::X;
        out.push_back(std::move(dj));
    }
    // T and X junctions from the skeleton's branch points where the straight-line candidates found
    // none: crossings with the centre circle, thin far lines the Hough segments miss.
    if (!options.skeleton_junctions)
        return out;
    // Where both find the same one, the straight-line candidate's stands, except a T the skeleton
    // sees as an X: it follows a curve (the centre circle crossing a line), where the straight-line
    // test beside a curving arm finds paint on one side only and takes the X for a T, placed up to
    // ~15 px off where the crossing is shallow. (Near the border the skeleton's cut arms
    // (borderJunction) can take an L for a T; the straight-line stage's L stands there.)
    for (DetectedJunction &sj : detail::skeletonJunctions(mask, skeleton, onCarpet, options)) {
        const auto near = std::find_if(out.begin(), out.end(), [&](const DetectedJunction &d) {
            return (d.pixel - sj.pixel).norm() < 10.0;
        });
        const auto seen = std::find_if(out.begin(), out.end(), [&](const DetectedJunction &d) {
            return d.type == JunctionType::T && sj.type == JunctionType::X && armsAlong(d, sj, options.fit_length_px);
        });
        if (seen != out.end())
            *seen = std::move(sj);
        else if (near == out.end())
            out.push_back(std::move(sj));
    }
    return out;
}

cv::Mat linePaintMask(const cv::Mat &bgr, const CornerDetectorOptions &options)
{
    if (bgr.empty() || bgr.type() != CV_8UC3)
        return {};
    cv::Mat grey8, grey;
    cv::cvtColor(bgr, grey8, cv::COLOR_BGR2GRAY);
    grey8.convertTo(grey, CV_32F);
    return paintMask(bgr, grey, options);
}

cv::Mat thinMask(const cv::Mat &mask)
{
    return thin(mask);
}

cv::Mat drawJunctions(const cv::Mat &bgr, const std::vector<DetectedJunction> &junctions)
{
    cv::Mat img = bgr.clone();
    for (const DetectedJunction &j : junctions) {
        for (const JunctionArm &a : j.arms)
            for (const auto &p : a.points_px)
                cv::circle(img, cv::Point(int(std::lround(p.x())), int(std::lround(p.y()))), 1,
                           cv::Scalar(0, 255, 0), cv::FILLED);
        const cv::Scalar colour = j.type == JunctionType::L   ? cv::Scalar(0, 0, 255)
                                  : j.type == JunctionType::T ? cv::Scalar(255, 0, 0)
                                                              : cv::Scalar(255, 0, 255);
        const cv::Point c(int(std::lround(j.pixel.x())), int(std::lround(j.pixel.y())));
        cv::circle(img, c, 7, colour, 2);
        cv::putText(img, toString(j.type), c + cv::Point(9, -9), cv::FONT_HERSHEY_SIMPLEX, 0.6,
                    colour, 2);
    }
    return img;
}

} // namespace hm
