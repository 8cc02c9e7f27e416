#include "hm/core/landmarks.h"

#include "hm/core/blobs.h"
#include "hm/core/units.h"

#include <Eigen/Eigenvalues>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <map>
#include <random>
#include <set>
#include <tuple>

namespace hm {

namespace {

/// Measured quantities of one candidate, and why the others could not be measured.
struct Measures {
    std::map<std::string, double> values;
    std::map<std::string, std::string> missing;
    /// Quantities known only as a lower bound (also in missing, with why).
    std::map<std::string, double> at_least;

    void set(const char *q, double v) { values[q] = v; }
    void miss(const char *q, const std::string &why) { missing[q] = why; }
    /// The quantity is at least v (cut by the frame): it breaks a maximum v already exceeds,
    /// and is unchecked otherwise.
    void atLeast(const char *q, double v, const std::string &why)
    {
        missing[q] = why;
        at_least[q] = v;
    }
};

std::string formatNumber(double v)
{
    char buffer[32];
    if (std::abs(v) >= 100.0 || v == std::round(v))
        std::snprintf(buffer, sizeof buffer, "%.0f", v);
    else
        std::snprintf(buffer, sizeof buffer, "%.3g", v);
    return buffer;
}

/// Checks the measures against the profile's limits and fills the candidate's verdict.
void judge(LandmarkCandidate &c, const LandmarkProfile &profile, const Measures &m)
{
    c.profile = profile.name;
    c.kind = profile.kind;
    for (const LandmarkQuantity &q : landmarkQuantities(profile.kind)) {
        auto it = m.values.find(q.name);
        if (it != m.values.end())
            c.measured.emplace_back(q.name, it->second);
    }
    for (const LandmarkLimit &limit : profile.limits) {
        auto it = m.values.find(limit.quantity);
        if (it == m.values.end()) {
            auto why = m.missing.find(limit.quantity);
            std::string text = limit.quantity + ": " + (why != m.missing.end() ? why->second : "not measured");
            if (auto lb = m.at_least.find(limit.quantity); lb != m.at_least.end()) {
                if (limit.max && lb->second > *limit.max) {
                    LandmarkCheck check{limit.quantity, lb->second, limit.min, limit.max};
                    check.at_least = true;
                    c.failed.push_back(check);
                    continue;
                }
                text += ", at least " + formatNumber(lb->second);
            }
            c.unchecked.push_back(text);
            continue;
        }
        const double v = it->second;
        if ((limit.min && v < *limit.min) || (limit.max && v > *limit.max))
            c.failed.push_back(LandmarkCheck{limit.quantity, v, limit.min, limit.max});
    }
    c.accepted = c.failed.empty();
    c.reason = c.accepted ? "accepted" : c.failed.front().describe();
}

/// Share of pixels of class `want` among the pixels of a rectangle that lie inside the image and
/// are not in `skip` (a class mask); -1 when there are none.
double classShare(const cv::Mat &classes, cv::Rect r, ClassId want,
                  const std::vector<bool> *skip = nullptr, cv::Rect hole = {})
{
    r &= cv::Rect(0, 0, classes.cols, classes.rows);
    std::size_t hit = 0, total = 0;
    for (int v = r.y; v < r.y + r.height; ++v) {
        const ClassId *row = classes.ptr<ClassId>(v);
        for (int u = r.x; u < r.x + r.width; ++u) {
            if (hole.contains(cv::Point(u, v)))
                continue;
            if (skip && (*skip)[row[u]])
                continue;
            ++total;
            hit += row[u] == want;
        }
    }
    return total ? double(hit) / double(total) : -1.0;
}

/// Share of pixels of any class in `want` among a rectangle's pixels inside the image; -1 when
/// there are none.
double classShare(const cv::Mat &classes, cv::Rect r, const std::vector<bool> &want,
                  const std::vector<bool> &skip)
{
    r &= cv::Rect(0, 0, classes.cols, classes.rows);
    std::size_t hit = 0, total = 0;
    for (int v = r.y; v < r.y + r.height; ++v) {
        const ClassId *row = classes.ptr<ClassId>(v);
        for (int u = r.x; u < r.x + r.width; ++u) {
            if (skip[row[u]])
                continue;
            ++total;
            hit += want[row[u]];
        }
    }
    return total ? double(hit) / double(total) : -1.0;
}

void measureHorizon(Measures &m, const char *q, const std::optional<Horizon> &horizon, double u,
                    double below_v)
{
    if (horizon)
        m.set(q, below_v - horizon->vAt(u));
    else
        m.miss(q, "no camera view");
}

void measureBorder(Measures &m, const char *q, const Landmarks &found, double u, double below_v)
{
    if (auto bv = found.borderVAt(u))
        m.set(q, below_v - *bv);
    else
        m.miss(q, "no field border found");
}

/// Width in pixels that an object of width size_mm standing at a ground point has, measured
/// across the viewing direction.
std::optional<double> expectedWidthPx(const CameraView &view, const Eigen::Vector2d &ground_xy,
                                      double size_mm)
{
    const Eigen::Vector2d c = view.robotFromCamera().translation().head<2>();
    Eigen::Vector2d along = ground_xy - c;
    if (along.norm() < 1e-6)
        return std::nullopt;
    along.normalize();
    const Eigen::Vector2d across(-along.y(), along.x());
    const auto a = view.groundToPixel(ground_xy + 0.5 * size_mm * across);
    const auto b = view.groundToPixel(ground_xy - 0.5 * size_mm * across);
    if (!a || !b)
        return std::nullopt;
    return (*a - *b).norm();
}

// ---- field border ------------------------------------------------------------------------------

std::vector<Eigen::Vector2d> borderSamples(const cv::Mat &classes, ClassId field,
                                           const LandmarkOptions &o)
{
    std::vector<Eigen::Vector2d> out;
    const int w = std::max(1, o.border_window_px);
    const int need = int(std::ceil(o.border_window_share * w));
    for (int u = o.border_column_step_px / 2; u < classes.cols; u += std::max(1, o.border_column_step_px)) {
        int count = 0;
        for (int v = 0; v < classes.rows; ++v) {
            count += classes.at<ClassId>(v, u) == field;
            if (v >= w)
                count -= classes.at<ClassId>(v - w, u) == field;
            if (v + 1 >= w && count >= need) {
                // The window [v - w + 1, v] is mostly field; its first field pixel is the edge.
                int top = v - w + 1;
                while (top < v && classes.at<ClassId>(top, u) != field)
                    ++top;
                if (top > 0) // field up to the image's top edge: the border is above the frame
                    out.emplace_back(double(u), double(top));
                break;
            }
        }
    }
    return out;
}

struct FittedLine {
    Eigen::Vector2d point, dir; // dir unit, dir.x() >= 0
    std::vector<int> inliers;
};

FittedLine fitTotalLeastSquares(const std::vector<Eigen::Vector2d> &pts, const std::vector<int> &idx)
{
    FittedLine f;
    Eigen::Vector2d mean = Eigen::Vector2d::Zero();
    for (int i : idx)
        mean += pts[std::size_t(i)];
    mean /= double(idx.size());
    Eigen::Matrix2d cov = Eigen::Matrix2d::Zero();
    for (int i : idx)
        cov += (pts[std::size_t(i)] - mean) * (pts[std::size_t(i)] - mean).transpose();
    Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> es(cov);
    f.point = mean;
    f.dir = es.eigenvectors().col(1);
    if (f.dir.x() < 0)
        f.dir = -f.dir;
    return f;
}

std::vector<int> inliersOf(const std::vector<Eigen::Vector2d> &pts, const std::vector<int> &pool,
                           const Eigen::Vector2d &p, const Eigen::Vector2d &dir, double tol)
{
    const Eigen::Vector2d n(-dir.y(), dir.x());
    std::vector<int> out;
    for (int i : pool)
        if (std::abs(n.dot(pts[std::size_t(i)] - p)) <= tol)
            out.push_back(i);
    return out;
}

void findBorder(Landmarks &found, const LandmarkProfile &profile, const cv::Mat &classes,
                ClassId field, const LandmarkOptions &o)
{
    if (found.border_samples.empty())
        found.border_samples = borderSamples(classes, field, o);
    const std::vector<Eigen::Vector2d> &pts = found.border_samples;
    std::vector<int> pool(pts.size());
    for (std::size_t i = 0; i < pts.size(); ++i)
        pool[i] = int(i);
    std::mt19937 rng(12345); // deterministic: one frame always gives the same lines
    for (int line = 0; line < o.max_border_lines && pool.size() >= 2; ++line) {
        std::vector<int> best;
        std::uniform_int_distribution<std::size_t> pick(0, pool.size() - 1);
        const int trials = int(std::min<std::size_t>(400, pool.size() * pool.size()));
        for (int t = 0; t < trials; ++t) {
            const Eigen::Vector2d &a = pts[std::size_t(pool[pick(rng)])];
            const Eigen::Vector2d &b = pts[std::size_t(pool[pick(rng)])];
            if ((b - a).norm() < 1.0)
                continue;
            auto in = inliersOf(pts, pool, a, (b - a).normalized(), o.border_inlier_px);
            if (in.size() > best.size())
                best = std::move(in);
        }
        if (best.size() < 2)
            break;
        FittedLine f = fitTotalLeastSquares(pts, best);
        for (int refine = 0; refine < 2; ++refine) {
            auto in = inliersOf(pts, pool, f.point, f.dir, o.border_inlier_px);
            if (in.size() < 2)
                break;
            f = fitTotalLeastSquares(pts, in);
            best = std::move(in);
        }
        double t_min = 1e18, t_max = -1e18, sq = 0.0;
        const Eigen::Vector2d n(-f.dir.y(), f.dir.x());
        for (int i : best) {
            const double t = f.dir.dot(pts[std::size_t(i)] - f.point);
            t_min = std::min(t_min, t);
            t_max = std::max(t_max, t);
            sq += std::pow(n.dot(pts[std::size_t(i)] - f.point), 2);
        }
        LandmarkCandidate c;
        c.ends = {f.point + t_min * f.dir, f.point + t_max * f.dir};
        c.pixel = 0.5 * (c.ends[0] + c.ends[1]);
        c.min_u = int(std::floor(std::min(c.ends[0].x(), c.ends[1].x())));
        c.max_u = int(std::ceil(std::max(c.ends[0].x(), c.ends[1].x())));
        c.min_v = int(std::floor(std::min(c.ends[0].y(), c.ends[1].y())));
        c.max_v = int(std::ceil(std::max(c.ends[0].y(), c.ends[1].y())));
        Measures m;
        m.set("points", double(best.size()));
        m.set("inlier_share", double(best.size()) / double(pool.size()));
        m.set("length_px", t_max - t_min);
        m.set("residual_px", std::sqrt(sq / double(best.size())));
        std::size_t above = 0;
        for (const Eigen::Vector2d &q : pts)
            above += n.dot(q - f.point) * (n.y() > 0 ? 1.0 : -1.0) < -o.border_inlier_px;
        m.set("above_share", double(above) / double(pts.size()));
        measureHorizon(m, "below_horizon_px", found.horizon, c.pixel.x(), c.pixel.y());
        if (found.horizon) {
            const double h0 = found.horizon->vAt(c.ends[0].x()), h1 = found.horizon->vAt(c.ends[1].x());
            const double dh = std::atan2(h1 - h0, c.ends[1].x() - c.ends[0].x());
            const double dl = std::atan2(f.dir.y(), f.dir.x());
            double a = std::abs(radToDeg(dl - dh));
            a = std::fmod(a, 180.0);
            m.set("angle_to_horizon_deg", std::min(a, 180.0 - a));
        } else {
            m.miss("angle_to_horizon_deg", "no camera view");
        }
        judge(c, profile, m);
        found.candidates.push_back(std::move(c));
        std::set<int> used(best.begin(), best.end());
        std::vector<int> rest;
        for (int i : pool)
            if (!used.count(i))
                rest.push_back(i);
        pool = std::move(rest);
    }
}

// ---- blobs of a profile's classes ---------------------------------------------------------------

/// Class image with the profile's classes as 1 and everything else as 0, and its blobs.
void blobsOf(const cv::Mat &classes, const LandmarkProfile &profile, const ColourLut &lut,
             int min_area, BlobFinder &finder)
{
    cv::Mat map(1, 256, CV_8UC1, cv::Scalar(0));
    for (const std::string &name : profile.classes)
        map.at<std::uint8_t>(0, *lut.classes().find(name)) = 1;
    cv::Mat mask;
    cv::LUT(classes, map, mask);
    finder.find(mask, min_area);
}

/// Runs of a too-wide part's columns that stand like a post: solid from the column's lowest pixel
/// up for at least post_column_share of the image height height_mm has standing there (or up to
/// the frame's top when the post would leave it). Each run, each column cut at that height, is
/// returned as a mask of the blob's box with its area and box.
std::vector<std::tuple<cv::Mat, int, cv::Rect>> postColumns(const cv::Mat &part, const Blob &blob,
                                                            const CameraView &view, double height_mm,
                                                            const LandmarkOptions &o)
{
    std::vector<int> base(std::size_t(part.cols), -1), keep(std::size_t(part.cols), 0);
    for (int u = 0; u < part.cols; ++u) {
        int vb = -1;
        for (int v = part.rows - 1; v >= 0; --v)
            if (part.at<std::uint8_t>(v, u)) {
                vb = v;
                break;
            }
        if (vb < 0)
            continue;
        int run = 0;
        while (vb - run >= 0 && part.at<std::uint8_t>(vb - run, u))
            ++run;
        const GroundPoint g = view.pixelToGround(Eigen::Vector2d(blob.min_u + u, blob.min_v + vb));
        if (!g.onGround())
            continue;
        const auto top = view.robotToPixel(Eigen::Vector3d(g.robot_xy_mm.x(), g.robot_xy_mm.y(), height_mm));
        if (!top)
            continue;
        const double post_px = double(blob.min_v + vb) - top->y();
        if (post_px <= 0.0)
            continue;
        const int image_vb = blob.min_v + vb;
        const double need = std::min(o.post_column_share * post_px, double(image_vb + 1));
        if (run >= need) {
            base[std::size_t(u)] = vb;
            keep[std::size_t(u)] = int(std::min<double>(run, std::ceil(post_px)));
        }
    }
    std::vector<std::tuple<cv::Mat, int, cv::Rect>> out;
    for (int u = 0; u < part.cols;) {
        if (!keep[std::size_t(u)]) {
            ++u;
            continue;
        }
        int end = u;
        while (end + 1 < part.cols && keep[std::size_t(end + 1)])
            ++end;
        cv::Mat sub = cv::Mat::zeros(part.size(), CV_8UC1);
        int area = 0, top = part.rows, bottom = 0;
        for (int x = u; x <= end; ++x) {
            const int vb = base[std::size_t(x)], h = keep[std::size_t(x)];
            sub(cv::Rect(x, vb - h + 1, 1, h)).setTo(255);
            area += h;
            top = std::min(top, vb - h + 1);
            bottom = std::max(bottom, vb);
        }
        if (area >= o.min_blob_area_px)
            out.emplace_back(sub, area, cv::Rect(u, top, end - u + 1, bottom - top + 1));
        u = end + 1;
    }
    return out;
}

void findGoalPosts(Landmarks &found, const LandmarkProfile &profile, const cv::Mat &classes,
                   const ColourLut &lut, const std::vector<bool> &ground,
                   const std::optional<CameraView> &view,
                   const LandmarkOptions &o)
{
    BlobFinder finder;
    blobsOf(classes, profile, lut, o.min_blob_area_px, finder);
    const std::vector<Blob> &blobs = finder.blobs();
    std::vector<bool> own(256, false);
    for (const std::string &name : profile.classes)
        own[*lut.classes().find(name)] = true;
    // Each blob's pixels in a mask of its bounding box.
    std::vector<cv::Mat> masks(blobs.size());
    for (std::size_t b = 0; b < blobs.size(); ++b)
        masks[b] = cv::Mat::zeros(blobs[b].height(), blobs[b].width(), CV_8UC1);
    for (const Run &r : finder.runs()) {
        if (r.blob < 0)
            continue;
        const Blob &b = blobs[std::size_t(r.blob)];
        masks[std::size_t(r.blob)](cv::Rect(r.start - b.min_u, r.row - b.min_v, r.end - r.start, 1)).setTo(1);
    }
    cv::Mat labels, stats, centroids;
    for (std::size_t b = 0; b < blobs.size(); ++b) {
        const Blob &blob = blobs[b];
        cv::Mat &mask = masks[b];
        // The crossbar joins the posts into one blob. Posts stand upright and the crossbar lies
        // across, so an opening with a vertical bar a quarter of the blob's height removes the
        // crossbar (thin vertically) and keeps the posts; the rest falls apart into posts.
        // Small holes first (a post's shaded side is speckled with unclassified pixels), or the
        // opening would cut the post's columns at every hole.
        // Both on a copy padded with empty pixels: OpenCV's default border would count as set
        // for the erosion and keep a crossbar that touches the box's edge.
        // Odd, so that the kernel is centred: with an even length OpenCV's erosion and dilation
        // shift by a pixel against each other.
        const int k_len = std::max(3, int(std::lround(o.crossbar_open_share * mask.rows))) | 1;
        const int pad = k_len + 3;
        cv::Mat padded;
        cv::copyMakeBorder(mask, padded, pad, pad, pad, pad, cv::BORDER_CONSTANT, cv::Scalar(0));
        cv::morphologyEx(padded, padded, cv::MORPH_CLOSE,
                         cv::getStructuringElement(cv::MORPH_RECT, cv::Size(5, 5)));
        cv::morphologyEx(padded, padded, cv::MORPH_OPEN,
                         cv::getStructuringElement(cv::MORPH_RECT, cv::Size(1, k_len)));
        padded(cv::Rect(pad, pad, mask.cols, mask.rows)).copyTo(mask);
        const int parts = cv::connectedComponentsWithStats(mask, labels, stats, centroids, 4, CV_32S);
        // One part (a mask of the blob's box, its area and box in it): measured and judged.
        auto measure = [&](const cv::Mat &part, int area, const cv::Rect &box) {
            // Principal axes of the part: a post leans in the image (perspective, lens), so its
            // length and width are measured along them, not along the image axes.
            const cv::Moments mo = cv::moments(part, true);
            Eigen::Matrix2d cov;
            cov << mo.mu20 / mo.m00, mo.mu11 / mo.m00, mo.mu11 / mo.m00, mo.mu02 / mo.m00;
            Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> es(cov);
            Eigen::Vector2d dir = es.eigenvectors().col(1);
            if (dir.y() < 0)
                dir = -dir;
            const double length = std::sqrt(12.0 * std::max(0.0, es.eigenvalues()(1))) ;
            const double width = std::max(1.0, std::sqrt(12.0 * std::max(0.0, es.eigenvalues()(0))));
            const Eigen::Vector2d centre(blob.min_u + mo.m10 / mo.m00, blob.min_v + mo.m01 / mo.m00);
            // Base and top: the part's extreme pixels along the axis (a post's foot or a
            // remnant of the crossbar make it no rectangle).
            // Pixels in the image's first or last column: how far up the axis the part touches
            // a side (a post leaning out of the frame leaves it through the side, its top unseen).
            double t_min = 0.0, t_max = 0.0, t_side = std::numeric_limits<double>::infinity();
            for (int v = 0; v < part.rows; ++v) {
                const std::uint8_t *row = part.ptr<std::uint8_t>(v);
                for (int u = 0; u < part.cols; ++u)
                    if (row[u]) {
                        const double t = dir.dot(Eigen::Vector2d(blob.min_u + u, blob.min_v + v) - centre);
                        t_min = std::min(t_min, t);
                        t_max = std::max(t_max, t);
                        const int image_u = blob.min_u + u;
                        if (image_u == 0 || image_u == classes.cols - 1)
                            t_side = std::min(t_side, t);
                    }
            }
            LandmarkCandidate c;
            c.min_u = blob.min_u + box.x;
            c.min_v = blob.min_v + box.y;
            c.max_u = c.min_u + box.width - 1;
            c.max_v = c.min_v + box.height - 1;
            c.pixel = centre + t_max * dir; // the base: the lower end of the axis
            const Eigen::Vector2d top = centre + t_min * dir;
            c.ends = {top, c.pixel};
            Measures m;
            m.set("area_px", area);
            m.set("width_px", width);
            m.set("height_px", length);
            // The top is cut when the part reaches the upper edge (a dark first row may stay
            // unclassified), or a side within a width of its upper end where a post standing at
            // the base would leave the frame through that side: with a view, the image of the
            // world's vertical through the base leaves the frame there before it reaches the
            // horizon, no lower than the part's upper end (a white ball cut by the side, whose
            // upper end lies below where a post there would leave the frame, is no post).
            const bool top_cut_above = c.min_v <= 1;
            bool top_cut_side = t_side <= t_min + std::max(2.0, width);
            if (top_cut_side && view && found.horizon) {
                const GroundPoint g = view->pixelToGround(c.pixel);
                bool leaves = false;
                if (g.onGround()) {
                    for (double h = 20.0; h <= 5000.0; h += 20.0) {
                        const auto p = view->robotToPixel(Eigen::Vector3d(g.robot_xy_mm.x(), g.robot_xy_mm.y(), h));
                        if (!p || p->y() < found.horizon->vAt(p->x()) || p->y() < 0.0)
                            break;
                        if (p->x() < 0.0 || p->x() > classes.cols - 1.0) {
                            // ... and the part reaches up to where it leaves: a post is seen
                            // all the way to the side.
                            leaves = (centre + t_min * dir).y() <= p->y() + std::max(4.0, width);
                            break;
                        }
                    }
                }
                top_cut_side = leaves;
            }
            const bool top_cut = top_cut_above || top_cut_side;
            const char *top_cut_why = top_cut_above ? "top cut by the image's upper edge"
                                                    : "top cut by the image's side";
            if (top_cut) // only a lower bound: the rest of the post is outside the frame
                m.miss("aspect", top_cut_why);
            else
                m.set("aspect", length / width);
            m.set("fill_ratio", std::min(1.0, double(area) / std::max(1.0, length * width)));
            // Lean: the axis against the image of the world's vertical at the base (with a view),
            // or against the image's vertical.
            Eigen::Vector2d up_dir(0.0, -1.0);
            if (view) {
                const GroundPoint g = view->pixelToGround(c.pixel);
                if (g.onGround()) {
                    const auto p0 = view->robotToPixel(Eigen::Vector3d(g.robot_xy_mm.x(), g.robot_xy_mm.y(), 0.0));
                    const auto p1 = view->robotToPixel(Eigen::Vector3d(g.robot_xy_mm.x(), g.robot_xy_mm.y(), 100.0));
                    if (p0 && p1 && (*p1 - *p0).norm() > 1e-6)
                        up_dir = (*p1 - *p0).normalized();
                }
            }
            if (top_cut && length < 2.0 * width) // a stub: its axis says nothing about its lean
                m.miss("lean_deg", top_cut_above ? "too short a stub below the image's upper edge"
                                                 : "too short a stub beside the image's side");
            else
                m.set("lean_deg", radToDeg(std::acos(std::clamp(std::abs(up_dir.dot(dir)), 0.0, 1.0))));
            const bool base_cut = c.max_v >= classes.rows - 1;
            const int band = std::max(3, int(std::lround(width / 2)));
            const int band_w = std::max(3, int(std::lround(width)));
            if (base_cut) {
                m.miss("ground_below", "base at the image's lower edge");
            } else {
                const cv::Rect under(int(std::lround(c.pixel.x())) - band_w / 2,
                                     int(std::lround(c.pixel.y())) + 1, band_w, band);
                // The post's own pixels do not count (its foot may reach below the axis' end).
                m.set("ground_below", std::max(0.0, classShare(classes, under, ground, own)));
            }
            measureBorder(m, "base_below_border_px", found, c.pixel.x(), c.pixel.y());
            measureHorizon(m, "base_below_horizon_px", found.horizon, c.pixel.x(), c.pixel.y());
            if (!found.horizon)
                m.miss("top_above_horizon_px", "no camera view");
            else if (top_cut)
                m.miss("top_above_horizon_px", top_cut_why);
            else
                m.set("top_above_horizon_px", found.horizon->vAt(top.x()) - top.y());
            if (!view) {
                m.miss("size_ratio", "no camera view");
                m.miss("aspect_share", "no camera view");
                m.miss("distance_mm", "no camera view");
            } else if (base_cut) {
                m.miss("size_ratio", "base at the image's lower edge");
                m.miss("aspect_share", "base at the image's lower edge");
                m.miss("distance_mm", "base at the image's lower edge");
            } else {
                const GroundPoint g = view->pixelToGround(c.pixel);
                const bool side_cut = c.min_u <= 0 || c.max_u >= classes.cols - 1;
                if (!g.onGround()) {
                    m.miss("size_ratio", "base above the horizon");
                    m.miss("aspect_share", "base above the horizon");
                    m.miss("distance_mm", "base above the horizon");
                } else {
                    m.set("distance_mm", g.distance_mm);
                    // Cut by the side, the part is at least as wide as seen: a wall cut by the
                    // side, already far wider than a post there, is no post.
                    const auto w = profile.size_mm > 0 ? expectedWidthPx(*view, g.robot_xy_mm, profile.size_mm)
                                                       : std::nullopt;
                    if (!w)
                        m.miss("size_ratio", profile.size_mm > 0 ? "the post's width does not project"
                                                                 : "no size_mm in the profile");
                    else if (side_cut)
                        m.atLeast("size_ratio", width / *w, "cut by the image's side");
                    else
                        m.set("size_ratio", width / *w);
                    // The aspect a post of the profile's size has standing at the base: its
                    // height's image over its width's. The distance cancels, so a pitch error
                    // of a few degrees, which moves a far base's distance by half or double,
                    // hardly changes it.
                    const auto p0 = view->robotToPixel(Eigen::Vector3d(g.robot_xy_mm.x(), g.robot_xy_mm.y(), 0.0));
                    const auto p1 = view->robotToPixel(
                        Eigen::Vector3d(g.robot_xy_mm.x(), g.robot_xy_mm.y(), profile.height_mm));
                    if (!w || profile.height_mm <= 0)
                        m.miss("aspect_share", "no size_mm or height_mm in the profile");
                    else if (!p0 || !p1)
                        m.miss("aspect_share", "the post's top does not project");
                    else if (side_cut) // the width only a lower bound, the aspect an upper one
                        m.miss("aspect_share", "cut by the image's side");
                    else if (const double expected = (*p1 - *p0).norm() / *w; top_cut)
                        m.atLeast("aspect_share", length / width / expected, top_cut_why);
                    else
                        m.set("aspect_share", length / width / expected);
                }
            }
            judge(c, profile, m);
            return c;
        };
        for (int k = 1; k < parts; ++k) {
            const int area = stats.at<int>(k, cv::CC_STAT_AREA);
            if (area < o.min_blob_area_px)
                continue;
            const cv::Mat part = labels == k;
            LandmarkCandidate c = measure(part, area,
                                          cv::Rect(stats.at<int>(k, cv::CC_STAT_LEFT), stats.at<int>(k, cv::CC_STAT_TOP),
                                                   stats.at<int>(k, cv::CC_STAT_WIDTH), stats.at<int>(k, cv::CC_STAT_HEIGHT)));
            const bool too_wide = std::any_of(c.failed.begin(), c.failed.end(), [](const LandmarkCheck &f) {
                return f.quantity == "size_ratio" && f.max && f.measured > *f.max;
            });
            found.candidates.push_back(std::move(c));
            // A post in front of a background of its colour (a white post before a white wall or
            // curtain) is part of a blob far wider than a post. Its columns stand out: each is
            // solid from its lowest pixel up for a good part of a post's height there, where
            // the background's speckled columns break off. Runs of such columns, cut at a post's
            // height, are candidates of their own (measured and judged like any part).
            if (too_wide && view && profile.height_mm > 0)
                for (const auto &[sub, sub_area, sub_box] : postColumns(part, blob, *view, profile.height_mm, o))
                    found.candidates.push_back(measure(sub, sub_area, sub_box));
        }
    }
}

void findBalls(Landmarks &found, const LandmarkProfile &profile, const cv::Mat &classes,
               const ColourLut &lut, ClassId field, const std::optional<CameraView> &view,
               const LandmarkOptions &o)
{
    BlobFinder finder;
    blobsOf(classes, profile, lut, o.min_blob_area_px, finder);
    for (const Blob &b : finder.blobs()) {
        LandmarkCandidate c;
        c.min_u = b.min_u;
        c.max_u = b.max_u;
        c.min_v = b.min_v;
        c.max_v = b.max_v;
        c.pixel = Eigen::Vector2d(b.centroid_u, b.centroid_v);
        Measures m;
        m.set("area_px", b.area_px);
        m.set("width_px", b.width());
        m.set("height_px", b.height());
        m.set("aspect", double(b.height()) / double(b.width()));
        m.set("fill_ratio", b.fillRatio());
        const int ring = std::max(2, std::max(b.width(), b.height()) / 4);
        const cv::Rect box(b.min_u, b.min_v, b.width(), b.height());
        const cv::Rect around(b.min_u - ring, b.min_v - ring, b.width() + 2 * ring,
                              b.height() + 2 * ring);
        const double share = classShare(classes, around, field, nullptr, box);
        if (share >= 0)
            m.set("field_around", share);
        else
            m.miss("field_around", "the ring lies outside the image");
        measureBorder(m, "below_border_px", found, b.centroid_u, b.centroid_v);
        const Eigen::Vector2d contact(b.centroid_u, double(b.max_v));
        measureHorizon(m, "below_horizon_px", found.horizon, contact.x(), contact.y());
        if (!view) {
            m.miss("size_ratio", "no camera view");
            m.miss("distance_mm", "no camera view");
        } else {
            const GroundPoint g = view->pixelToGround(contact);
            if (!g.onGround() || b.max_v >= classes.rows - 1) {
                const char *why = g.onGround() ? "cut by the image's lower edge" : "above the horizon";
                m.miss("size_ratio", why);
                m.miss("distance_mm", why);
            } else {
                m.set("distance_mm", g.distance_mm);
                if (auto w = expectedWidthPx(*view, g.robot_xy_mm, profile.size_mm);
                    w && profile.size_mm > 0)
                    m.set("size_ratio", double(b.width()) / *w);
                else
                    m.miss("size_ratio", "no size_mm in the profile");
            }
        }
        judge(c, profile, m);
        found.candidates.push_back(std::move(c));
    }
}

/// Junctions at full resolution and at 1/sqrt(2) and 1/2 of it. The junction detector finds a
/// corner only where the paint is a few pixels wide: much thinner and the paint mask and the
/// skeleton lose it; wider, and the skeleton of the two lines bends into the corner or the line
/// segments found on it end short of the corner by more than the detector's fixed reach (20 px),
/// both of which grow with the paint's width. With a factor of 2 between the scales corners
/// fell between them (rendered misses at 5.5-7 px paint from the top camera, 16 px from the
/// bottom one); with sqrt(2) each width has a scale near the detector's best. A junction that
/// repeats one found at a finer scale is dropped.
std::vector<DetectedJunction> junctionsAtScales(const cv::Mat &bgr, const LandmarkOptions &o)
{
    std::vector<DetectedJunction> out = detectJunctions(bgr, o.corners);
    for (const double scale : {std::sqrt(0.5), 0.5}) {
        cv::Mat small;
        if (scale == 0.5)
            cv::pyrDown(bgr, small);
        else
            cv::resize(bgr, small, cv::Size(), scale, scale, cv::INTER_AREA);
        const double sx = double(bgr.cols) / small.cols, sy = double(bgr.rows) / small.rows;
        // Pixel centres: (0,0) is the centre of the top-left pixel at every scale.
        const auto up = [&](const Eigen::Vector2d &p) {
            return Eigen::Vector2d((p.x() + 0.5) * sx - 0.5, (p.y() + 0.5) * sy - 0.5);
        };
        const std::size_t finer = out.size();
        for (DetectedJunction j : detectJunctions(small, o.corners)) {
            j.pixel = up(j.pixel);
            j.sigma_px *= sx;
            for (JunctionArm &arm : j.arms) {
                arm.width_px *= sx;
                for (Eigen::Vector2d &p : arm.points_px)
                    p = up(p);
            }
            bool repeat = false;
            for (std::size_t i = 0; i < finer && !repeat; ++i)
                repeat = (out[i].pixel - j.pixel).norm() < std::max(8.0, 2.0 * o.corners.max_width_px / 4);
            if (!repeat)
                out.push_back(std::move(j));
        }
    }
    return out;
}

/// Paint width of an arm near its junction: the median, over the arm's first traced points, of
/// the run of paint classes across the arm in the class image. The detector's width_px is the
/// width where its trace ended, which for an arm running towards the camera is several times the
/// width at the corner; what is looked at around and behind the corner must scale with the
/// latter. Falls back to the detector's width where the class image shows no run.
double paintWidthNearJunction(const cv::Mat &classes, const std::vector<bool> &paint,
                              const JunctionArm &arm, const LandmarkOptions &o)
{
    const Eigen::Vector2d n(-arm.direction.y(), arm.direction.x());
    const auto isPaint = [&](const Eigen::Vector2d &p) {
        const int u = int(std::lround(p.x())), v = int(std::lround(p.y()));
        return u >= 0 && v >= 0 && u < classes.cols && v < classes.rows && paint[classes.at<ClassId>(v, u)];
    };
    std::vector<double> runs;
    for (std::size_t i = 0; i < std::min<std::size_t>(5, arm.points_px.size()); ++i) {
        const Eigen::Vector2d &p = arm.points_px[i];
        if (!isPaint(p))
            continue;
        double run = 1.0;
        for (const double side : {-1.0, 1.0})
            for (double s = 1.0; s < o.corners.max_width_px && isPaint(p + side * s * n); s += 1.0)
                run += 1.0;
        runs.push_back(run);
    }
    if (runs.empty())
        return arm.width_px;
    std::nth_element(runs.begin(), runs.begin() + long(runs.size() / 2), runs.end());
    return runs[runs.size() / 2];
}

void findLCorners(Landmarks &found, const LandmarkProfile &profile, const cv::Mat &classes,
                  const cv::Mat &bgr, const ColourLut &lut, ClassId field,
                  const std::optional<CameraView> &view, const LandmarkOptions &o,
                  const std::vector<DetectedJunction> &junctions)
{
    std::vector<bool> paint(256, false);
    for (const std::string &name : profile.classes)
        paint[*lut.classes().find(name)] = true;
    (void)bgr;
    for (const DetectedJunction &j : junctions) {
        LandmarkCandidate c;
        c.pixel = j.pixel;
        c.min_u = c.max_u = int(std::lround(j.pixel.x()));
        c.min_v = c.max_v = int(std::lround(j.pixel.y()));
        for (const JunctionArm &arm : j.arms)
            c.ends.push_back(arm.points_px.empty() ? j.pixel + 10.0 * arm.direction
                                                   : arm.points_px.back());
        if (j.type != JunctionType::L) {
            // Not an L at all: reported so that a user sees the T and X junctions were found.
            c.profile = profile.name;
            c.kind = profile.kind;
            c.accepted = false;
            c.failed.push_back(LandmarkCheck{"arms", double(j.arms.size()), 2.0, 2.0});
            c.reason = c.failed.front().describe() + " (a " + toString(j.type) + " junction, not an L)";
            found.candidates.push_back(std::move(c));
            continue;
        }
        Measures m;
        m.set("angle_deg", radToDeg(j.angle_rad));
        double arm_px = 1e18, width_px = 0.0;
        for (std::size_t a = 0; a < j.arms.size(); ++a) {
            arm_px = std::min(arm_px, (c.ends[a] - j.pixel).norm());
            width_px = std::max(width_px, paintWidthNearJunction(classes, paint, j.arms[a], o));
        }
        m.set("arm_px", arm_px);
        // Near the junction the arms of a corner are straight (the lens bends a line by well
        // under a pixel over 40 px); where a line meets the centre circle, or at the tight end
        // of the circle's ellipse far away, an arm runs along the arc.
        double bend = -1.0;
        for (const JunctionArm &arm : j.arms) {
            std::size_t n = 0;
            while (n < arm.points_px.size() && (arm.points_px[n] - arm.points_px.front()).norm() <= o.arm_bend_reach_px)
                ++n;
            if (n < 3)
                continue;
            const Eigen::Vector2d a = arm.points_px.front(), chord = arm.points_px[n - 1] - a;
            if (chord.norm() <= 0.0)
                continue;
            const Eigen::Vector2d across(-chord.y() / chord.norm(), chord.x() / chord.norm());
            for (std::size_t i = 0; i < n; ++i)
                bend = std::max(bend, std::abs(across.dot(arm.points_px[i] - a)));
        }
        if (bend >= 0.0)
            m.set("arm_bend_px", bend);
        else
            m.miss("arm_bend_px", "arms traced too short");
        // A T whose through line leaves the frame right behind the junction looks like an L:
        // the frame must leave room where the missing arm would be.
        double room = 1e18;
        for (const JunctionArm &arm : j.arms) {
            const Eigen::Vector2d d = -arm.direction;
            double t = 1e18;
            if (d.x() > 1e-9)
                t = std::min(t, (classes.cols - 1 - j.pixel.x()) / d.x());
            if (d.x() < -1e-9)
                t = std::min(t, -j.pixel.x() / d.x());
            if (d.y() > 1e-9)
                t = std::min(t, (classes.rows - 1 - j.pixel.y()) / d.y());
            if (d.y() < -1e-9)
                t = std::min(t, -j.pixel.y() / d.y());
            room = std::min(room, std::max(0.0, t));
        }
        m.set("room_px", room);
        // Behind each arm, where a T's through line would go on, there must be open carpet: a
        // T whose third arm is hidden by a post, a robot or the ball shows an occluder there,
        // one whose third arm is too thin for the line detector shows paint.
        double behind = 1.0;
        bool behind_seen = true;
        for (const JunctionArm &arm : j.arms) {
            const double s0 = 2.0 * width_px + 3.0;
            int inside = 0, carpet = 0;
            for (double s = s0; s <= s0 + 20.0; s += 1.0) {
                const Eigen::Vector2d q = j.pixel - s * arm.direction;
                const int u = int(std::lround(q.x())), v = int(std::lround(q.y()));
                if (u < 0 || v < 0 || u >= classes.cols || v >= classes.rows)
                    continue;
                ++inside;
                carpet += classes.at<ClassId>(v, u) == field;
            }
            if (inside < 5)
                behind_seen = false;
            else
                behind = std::min(behind, double(carpet) / inside);
        }
        if (behind_seen)
            m.set("behind_field", behind);
        else
            m.miss("behind_field", "the frame ends behind an arm");
        // Around the corner, what is not paint must be carpet: robots, goals and the ball's black
        // patches make corner-like junctions too, but not on open carpet.
        const int r = int(std::ceil(std::max(12.0, 4.0 * width_px)));
        const int cu = c.min_u, cv = c.min_v;
        std::size_t fld = 0, other = 0;
        for (int v = std::max(0, cv - r); v <= std::min(classes.rows - 1, cv + r); ++v) {
            const ClassId *row = classes.ptr<ClassId>(v);
            for (int u = std::max(0, cu - r); u <= std::min(classes.cols - 1, cu + r); ++u) {
                if ((u - cu) * (u - cu) + (v - cv) * (v - cv) > r * r || paint[row[u]])
                    continue;
                (row[u] == field ? fld : other) += 1;
            }
        }
        if (fld + other > 0)
            m.set("field_around", double(fld) / double(fld + other));
        else
            m.miss("field_around", "only paint around the corner");
        measureBorder(m, "below_border_px", found, j.pixel.x(), j.pixel.y());
        measureHorizon(m, "below_horizon_px", found.horizon, j.pixel.x(), j.pixel.y());
        if (!view) {
            for (const char *q : {"ground_angle_deg", "arm_mm", "distance_mm"})
                m.miss(q, "no camera view");
        } else {
            const GroundPoint g = view->pixelToGround(j.pixel);
            std::vector<Eigen::Vector2d> arms;
            for (const Eigen::Vector2d &e : c.ends) {
                const GroundPoint ge = view->pixelToGround(e);
                if (ge.onGround())
                    arms.push_back(ge.robot_xy_mm - g.robot_xy_mm);
            }
            if (!g.onGround()) {
                for (const char *q : {"ground_angle_deg", "arm_mm", "distance_mm"})
                    m.miss(q, "corner above the horizon");
            } else {
                m.set("distance_mm", g.distance_mm);
                if (arms.size() == 2 && arms[0].norm() > 0 && arms[1].norm() > 0) {
                    const double cosine = arms[0].normalized().dot(arms[1].normalized());
                    m.set("ground_angle_deg", radToDeg(std::acos(std::clamp(cosine, -1.0, 1.0))));
                    m.set("arm_mm", std::min(arms[0].norm(), arms[1].norm()));
                } else {
                    m.miss("ground_angle_deg", "an arm ends above the horizon");
                    m.miss("arm_mm", "an arm ends above the horizon");
                }
            }
        }
        (void)o;
        judge(c, profile, m);
        found.candidates.push_back(std::move(c));
    }
}

} // namespace

// ---- Horizon ------------------------------------------------------------------------------------

Horizon Horizon::fromView(const CameraView &view)
{
    Horizon h;
    const Eigen::Isometry3d &T = view.robotFromCamera();
    const Eigen::Vector3d c = T.translation();
    const Eigen::Vector3d forward = T.linear().col(2);
    const double yaw = std::atan2(forward.y(), forward.x());
    // Points far out at the camera's own height: their rays are horizontal.
    constexpr double kFarMm = 1e9;
    for (double d = -89.5; d <= 89.5; d += 0.25) {
        const double a = yaw + degToRad(d);
        const Eigen::Vector3d p = c + kFarMm * Eigen::Vector3d(std::cos(a), std::sin(a), 0.0);
        // Also beyond the frame (up to a frame's size): a horizon just above the image still
        // places what is in it.
        const Intrinsics &in = view.model().intrinsics();
        if (auto px = view.robotToPixel(p); px && px->x() > -in.width && px->x() < 2.0 * in.width &&
                                            px->y() > -in.height && px->y() < 2.0 * in.height)
            h.m_points.push_back(*px);
    }
    std::sort(h.m_points.begin(), h.m_points.end(),
              [](const Eigen::Vector2d &a, const Eigen::Vector2d &b) { return a.x() < b.x(); });
    if (h.m_points.empty()) {
        // Far above the frame when the optical axis points below the horizontal.
        const Intrinsics &in = view.model().intrinsics();
        h.m_outside_v = forward.z() < 0 ? -10.0 * in.height : 11.0 * in.height;
    }
    return h;
}

double Horizon::vAt(double u) const
{
    if (m_points.empty())
        return m_outside_v;
    if (m_points.size() == 1)
        return m_points.front().y();
    auto it = std::lower_bound(m_points.begin(), m_points.end(), u,
                               [](const Eigen::Vector2d &p, double x) { return p.x() < x; });
    std::size_t i = std::size_t(it - m_points.begin());
    i = std::clamp<std::size_t>(i, 1, m_points.size() - 1);
    const Eigen::Vector2d &a = m_points[i - 1], &b = m_points[i];
    if (b.x() - a.x() < 1e-9)
        return a.y();
    return a.y() + (u - a.x()) * (b.y() - a.y()) / (b.x() - a.x());
}

// ---- results ------------------------------------------------------------------------------------

std::string LandmarkCheck::describe() const
{
    if (at_least && max)
        return quantity + " at least " + formatNumber(measured) + " is above the maximum " + formatNumber(*max);
    if (min && max && *min == *max)
        return quantity + " " + formatNumber(measured) + " is not " + formatNumber(*min);
    if (min && measured < *min)
        return quantity + " " + formatNumber(measured) + " is below the minimum " + formatNumber(*min);
    if (max && measured > *max)
        return quantity + " " + formatNumber(measured) + " is above the maximum " + formatNumber(*max);
    return quantity + " " + formatNumber(measured);
}

std::optional<double> LandmarkCandidate::value(const std::string &quantity) const
{
    for (const auto &[q, v] : measured)
        if (q == quantity)
            return v;
    return std::nullopt;
}

std::vector<const LandmarkCandidate *> Landmarks::accepted(LandmarkKind kind) const
{
    std::vector<const LandmarkCandidate *> out;
    for (const LandmarkCandidate &c : candidates)
        if (c.kind == kind && c.accepted)
            out.push_back(&c);
    return out;
}

std::optional<double> Landmarks::borderVAt(double u) const
{
    std::optional<double> v;
    for (const LandmarkCandidate &c : candidates) {
        if (c.kind != LandmarkKind::FieldBorder || !c.accepted || c.ends.size() != 2)
            continue;
        const Eigen::Vector2d d = c.ends[1] - c.ends[0];
        if (std::abs(d.x()) < 1e-6)
            continue;
        const double at = c.ends[0].y() + (u - c.ends[0].x()) * d.y() / d.x();
        v = v ? std::max(*v, at) : at;
    }
    return v;
}

Result<Landmarks> recogniseLandmarks(const LandmarkProfiles &profiles, const ColourLut &lut,
                                     const cv::Mat &classes, const cv::Mat &bgr,
                                     const std::optional<CameraView> &view,
                                     const LandmarkOptions &options)
{
    if (classes.empty() || classes.type() != CV_8UC1)
        return makeError("recogniseLandmarks needs a CV_8UC1 class image");
    if (!bgr.empty() && (bgr.type() != CV_8UC3 || bgr.size() != classes.size()))
        return makeError("recogniseLandmarks: the frame must be CV_8UC3 of the class image's size (" +
                         std::to_string(classes.cols) + "x" + std::to_string(classes.rows) + ")");
    if (view) {
        const Intrinsics &in = view->model().intrinsics();
        if (in.width != classes.cols || in.height != classes.rows)
            return makeError("recogniseLandmarks: the camera view is " + std::to_string(in.width) +
                             "x" + std::to_string(in.height) + " but the class image is " +
                             std::to_string(classes.cols) + "x" + std::to_string(classes.rows));
    }
    if (Status s = profiles.checkClasses(lut.classes()); !s)
        return makeError(s.message());
    const ClassId field = *lut.classes().find(profiles.fieldClass());
    std::vector<bool> ground(256, false);
    for (const std::string &name : profiles.groundClasses())
        ground[*lut.classes().find(name)] = true;

    Landmarks found;
    if (view)
        found.horizon = Horizon::fromView(*view);
    // Borders first: the other kinds measure their position against the border.
    for (const LandmarkProfile &p : profiles.profiles())
        if (p.kind == LandmarkKind::FieldBorder)
            findBorder(found, p, classes, field, options);
    std::optional<std::vector<DetectedJunction>> junctions;
    for (const LandmarkProfile &p : profiles.profiles()) {
        switch (p.kind) {
        case LandmarkKind::FieldBorder:
            break;
        case LandmarkKind::GoalPost:
            findGoalPosts(found, p, classes, lut, ground, view, options);
            break;
        case LandmarkKind::Ball:
            findBalls(found, p, classes, lut, field, view, options);
            break;
        case LandmarkKind::LCorner:
            if (bgr.empty())
                break;
            if (!junctions)
                junctions = junctionsAtScales(bgr, options);
            findLCorners(found, p, classes, bgr, lut, field, view, options, *junctions);
            break;
        }
    }
    return found;
}

// ---- drawing ------------------------------------------------------------------------------------

void drawLandmarks(cv::Mat &overlay, const Landmarks &landmarks)
{
    auto colourOf = [](LandmarkKind k) {
        switch (k) {
        case LandmarkKind::GoalPost:
            return cv::Scalar(255, 0, 255);
        case LandmarkKind::Ball:
            return cv::Scalar(0, 140, 255);
        case LandmarkKind::FieldBorder:
            return cv::Scalar(255, 160, 0);
        case LandmarkKind::LCorner:
            break;
        }
        return cv::Scalar(0, 0, 255);
    };
    const cv::Scalar grey(150, 150, 150);
    const auto pt = [](const Eigen::Vector2d &p) { return cv::Point(int(std::lround(p.x())), int(std::lround(p.y()))); };
    if (landmarks.horizon) {
        const auto &h = landmarks.horizon->points();
        for (std::size_t i = 1; i < h.size(); i += 2)
            cv::line(overlay, pt(h[i - 1]), pt(h[i]), cv::Scalar(255, 255, 0), 1);
    }
    const double big = 0.125 * overlay.cols * overlay.rows;
    // Rejected first, so accepted ones are drawn on top.
    for (int pass = 0; pass < 2; ++pass) {
        for (const LandmarkCandidate &c : landmarks.candidates) {
            if (c.accepted != (pass == 1))
                continue;
            const cv::Scalar colour = c.accepted ? colourOf(c.kind) : grey;
            const int thick = c.accepted ? 2 : 1;
            std::string text = c.accepted ? c.profile : (c.failed.empty() ? "" : c.failed.front().quantity);
            cv::Point at;
            switch (c.kind) {
            case LandmarkKind::FieldBorder:
                if (c.ends.size() == 2)
                    cv::line(overlay, pt(c.ends[0]), pt(c.ends[1]), colour, thick);
                at = pt(c.pixel) + cv::Point(0, -4);
                break;
            case LandmarkKind::LCorner:
                for (const Eigen::Vector2d &e : c.ends)
                    cv::line(overlay, pt(c.pixel), pt(e), colour, thick);
                cv::circle(overlay, pt(c.pixel), c.accepted ? 6 : 4, colour, thick);
                at = pt(c.pixel) + cv::Point(8, -8);
                break;
            case LandmarkKind::GoalPost:
            case LandmarkKind::Ball: {
                const double area = double(c.max_u - c.min_u + 1) * (c.max_v - c.min_v + 1);
                if (!c.accepted && area > big)
                    continue; // a whole line or the carpet: a box around it says nothing
                cv::rectangle(overlay, cv::Point(c.min_u, c.min_v), cv::Point(c.max_u, c.max_v),
                              colour, thick);
                at = cv::Point(c.min_u, std::max(10, c.min_v - 3));
                break;
            }
            }
            if (!text.empty())
                cv::putText(overlay, text, at, cv::FONT_HERSHEY_SIMPLEX, c.accepted ? 0.4 : 0.3,
                            colour, 1, cv::LINE_AA);
        }
    }
}

} // namespace hm
