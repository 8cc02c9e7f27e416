#include "skeleton_junctions.h"

#include "hm/core/robust_stats.h"

#include <Eigen/Dense>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <array>
#include <cmath>
#include <numeric>
#include <optional>

namespace hm::detail {

namespace {

constexpr double kPi = 3.14159265358979323846;
// Two arms continue each other (one line through the junction) within this angle.
constexpr double kThroughTolRad = 25.0 * kPi / 180.0;

struct Edge {
    std::vector<cv::Point> px; ///< ordered pixel chain
    std::array<int, 2> node{-1, -1}; ///< node at the chain's front and back, -1 a free end
    double width = 0.0;      ///< median paint width along it (px)
    bool spur = false;
};

struct Graph {
    std::vector<Edge> edges;
    std::vector<std::vector<cv::Point>> nodes;
    std::vector<std::vector<int>> incident; ///< edges per node
    std::vector<int> degree;                ///< non-spur incident edge ends per node
};

const std::array<cv::Point, 8> kRing = {cv::Point(0, -1), cv::Point(1, -1), cv::Point(1, 0),
                                        cv::Point(1, 1),  cv::Point(0, 1),  cv::Point(-1, 1),
                                        cv::Point(-1, 0), cv::Point(-1, -1)};

// Skeleton graph: branch pixels (three or more neighbours) grouped into nodes,
// the chains between them as edges, each with its paint width from the mask's distance transform.
Graph buildGraph(const cv::Mat &skeleton, const cv::Mat &dist)
{
    Graph g;
    cv::Mat sk = (skeleton > 0) / 255;
    sk.row(0).setTo(0);
    sk.row(sk.rows - 1).setTo(0);
    sk.col(0).setTo(0);
    sk.col(sk.cols - 1).setTo(0);
    auto at = [&](int x, int y) { return sk.at<std::uint8_t>(y, x) != 0; };
    auto neighbours = [&](int x, int y) {
        int n8 = 0;
        for (const cv::Point &d : kRing)
            n8 += at(x + d.x, y + d.y) ? 1 : 0;
        return n8;
    };
    // Staircase corners: a pixel whose only two neighbours are perpendicular 4-neighbours (N and
    // E, ...) is redundant for 8-connectivity; without it the step is one diagonal move.
    for (int y = 1; y < sk.rows - 1; ++y)
        for (int x = 1; x < sk.cols - 1; ++x) {
            if (!at(x, y))
                continue;
            if (neighbours(x, y) != 2)
                continue;
            const bool n = at(x, y - 1), e = at(x + 1, y), s = at(x, y + 1), w = at(x - 1, y);
            if ((n && e) || (e && s) || (s && w) || (w && n))
                sk.at<std::uint8_t>(y, x) = 0;
        }
    // Branch pixels: three or more skeleton neighbours (adjacent ones form one node below).
    cv::Mat branch(sk.size(), CV_8UC1, cv::Scalar(0));
    for (int y = 1; y < sk.rows - 1; ++y)
        for (int x = 1; x < sk.cols - 1; ++x) {
            if (!at(x, y))
                continue;
            if (neighbours(x, y) >= 3)
                branch.at<std::uint8_t>(y, x) = 1;
        }
    cv::Mat node_label;
    const int n_nodes = cv::connectedComponents(branch, node_label, 8, CV_32S) - 1;
    g.nodes.resize(std::size_t(std::max(0, n_nodes)));
    for (int y = 0; y < sk.rows; ++y)
        for (int x = 0; x < sk.cols; ++x)
            if (const int l = node_label.at<int>(y, x); l > 0)
                g.nodes[std::size_t(l - 1)].emplace_back(x, y);

    cv::Mat chain = sk & (1 - branch);
    cv::Mat chain_label;
    const int n_chains = cv::connectedComponents(chain, chain_label, 8, CV_32S) - 1;
    std::vector<std::vector<cv::Point>> comp(std::size_t(std::max(0, n_chains)));
    for (int y = 0; y < sk.rows; ++y)
        for (int x = 0; x < sk.cols; ++x)
            if (const int l = chain_label.at<int>(y, x); l > 0)
                comp[std::size_t(l - 1)].emplace_back(x, y);

    auto adjacentNodes = [&](const cv::Point &p) {
        std::vector<int> ids;
        for (const cv::Point &d : kRing) {
            const int l = node_label.at<int>(p + d) - 1;
            if (l >= 0 && std::find(ids.begin(), ids.end(), l) == ids.end())
                ids.push_back(l);
        }
        return ids;
    };
    for (std::size_t ci = 0; ci < comp.size(); ++ci) {
        const int label = int(ci) + 1;
        const std::vector<cv::Point> &pix = comp[ci];
        auto inComp = [&](const cv::Point &p) { return chain_label.at<int>(p) == label; };
        cv::Point start = pix.front();
        for (const cv::Point &p : pix) {
            int n = 0;
            for (const cv::Point &d : kRing)
                n += inComp(p + d) ? 1 : 0;
            if (n <= 1) {
                start = p;
                break;
            }
        }
        Edge e;
        e.px.push_back(start);
        chain_label.at<int>(start) = -label; // visited
        for (;;) {
            const cv::Point cur = e.px.back();
            cv::Point next(-1, -1);
            for (int pass = 0; pass < 2 && next.x < 0; ++pass)
                for (int k = pass; k < 8; k += 2) { // 4-neighbours first, then diagonals
                    const cv::Point q = cur + kRing[std::size_t(k)];
                    if (inComp(q)) {
                        next = q;
                        break;
                    }
                }
            if (next.x < 0)
                break;
            chain_label.at<int>(next) = -label;
            e.px.push_back(next);
        }
        const std::vector<int> front = adjacentNodes(e.px.front());
        const std::vector<int> back = adjacentNodes(e.px.back());
        if (!front.empty())
            e.node[0] = front.front();
        for (int id : back)
            if (id != e.node[0] || back.size() == 1) {
                e.node[1] = id;
                break;
            }
        if (e.px.size() == 1 && e.node[1] == e.node[0])
            e.node[1] = front.size() > 1 ? front[1] : -1;
        std::vector<double> w;
        for (const cv::Point &p : e.px)
            w.push_back(2.0 * double(dist.at<float>(p)) - 1.0);
        e.width = std::max(1.0, median(w));
        g.edges.push_back(std::move(e));
    }
    // Nodes touching each other through no chain pixel at all (adjacent branch blobs) are already
    // one component; nodes joined directly by a diagonal step are rare and stay apart.
    g.incident.assign(g.nodes.size(), {});
    for (std::size_t i = 0; i < g.edges.size(); ++i)
        for (int end = 0; end < 2; ++end)
            if (g.edges[i].node[std::size_t(end)] >= 0)
                g.incident[std::size_t(g.edges[i].node[std::size_t(end)])].push_back(int(i));
    // Spurs: short chains from a node to a free end (corners of the paint's outline).
    for (Edge &e : g.edges) {
        const bool one_free = (e.node[0] < 0) != (e.node[1] < 0);
        e.spur = one_free && double(e.px.size()) < 1.5 * e.width + 4.0;
    }
    g.degree.assign(g.nodes.size(), 0);
    for (const Edge &e : g.edges)
        if (!e.spur)
            for (int end = 0; end < 2; ++end)
                if (e.node[std::size_t(end)] >= 0)
                    ++g.degree[std::size_t(e.node[std::size_t(end)])];
    return g;
}

Eigen::Vector2d toEigen(const cv::Point &p) { return Eigen::Vector2d(p.x, p.y); }

Eigen::Vector2d nodeCentre(const std::vector<cv::Point> &px)
{
    Eigen::Vector2d c = Eigen::Vector2d::Zero();
    for (const cv::Point &p : px)
        c += toEigen(p);
    return c / double(px.size());
}

// A path leaving node `from` along edge `edge`, continued through pass-through nodes (two
// non-spur edges) until a junction node, a free end or max_len pixels.
struct Path {
    std::vector<cv::Point> px;
    std::vector<double> width; ///< paint width at each pixel
    int end_node = -1;
    std::vector<int> edges;
};

Path tracePath(const Graph &g, const cv::Mat &dist, int from, int edge, std::size_t max_len)
{
    Path path;
    int node = from;
    int e = edge;
    while (e >= 0 && path.px.size() < max_len) {
        path.edges.push_back(e);
        const Edge &ed = g.edges[std::size_t(e)];
        const bool forward = ed.node[0] == node;
        for (std::size_t k = 0; k < ed.px.size(); ++k) {
            const cv::Point &p = forward ? ed.px[k] : ed.px[ed.px.size() - 1 - k];
            path.px.push_back(p);
            path.width.push_back(2.0 * double(dist.at<float>(p)) - 1.0);
        }
        const int next_node = forward ? ed.node[1] : ed.node[0];
        path.end_node = next_node;
        if (next_node < 0 || g.degree[std::size_t(next_node)] != 2)
            break;
        // Pass through: the node's other non-spur edge.
        int next_edge = -1;
        for (int k : g.incident[std::size_t(next_node)])
            if (k != e && !g.edges[std::size_t(k)].spur)
                next_edge = k;
        if (next_edge < 0 ||
            std::find(path.edges.begin(), path.edges.end(), next_edge) != path.edges.end())
            break;
        for (const cv::Point &p : g.nodes[std::size_t(next_node)]) {
            path.px.push_back(p);
            path.width.push_back(2.0 * double(dist.at<float>(p)) - 1.0);
        }
        node = next_node;
        e = next_edge;
    }
    return path;
}

struct Arm {
    std::vector<Eigen::Vector2d> pts; ///< skeleton points beyond r0, in order outward
    std::vector<Eigen::Vector2d> all; ///< every skeleton point of the path
    std::vector<double> half;         ///< paint half-width at each of them
    Eigen::Vector2d dir = Eigen::Vector2d::UnitX();
    Eigen::Vector2d mean = Eigen::Vector2d::Zero();
    double width = 0.0;
    double reach = 0.0; ///< farthest distance from the centre
    bool cut = false;   ///< ends at the image border too short to fit (borderJunction)
};

// Fraction of the ring r0..r_out around c (inside the image) covered by paint farther than half
// a width (+2 px) from every arm's skeleton: balls, robots, goals around a junction.
double unexplainedPaint(const cv::Mat &mask, const std::vector<Arm> &arms, const Eigen::Vector2d &c,
                        double r0, double r_out)
{
    int ring = 0, unexplained = 0;
    for (int y = int(std::floor(c.y() - r_out)); y <= int(std::ceil(c.y() + r_out)); ++y)
        for (int x = int(std::floor(c.x() - r_out)); x <= int(std::ceil(c.x() + r_out)); ++x) {
            if (x < 0 || y < 0 || x >= mask.cols || y >= mask.rows)
                continue;
            const Eigen::Vector2d q(x, y);
            const double d = (q - c).norm();
            if (d < r0 || d > r_out)
                continue;
            ++ring;
            if (!mask.at<std::uint8_t>(y, x))
                continue;
            bool near_arm = false;
            for (const Arm &a : arms) {
                for (std::size_t k = 0; k < a.all.size(); ++k)
                    if ((a.all[k] - q).squaredNorm() <= std::pow(a.half[k] + 2.0, 2)) {
                        near_arm = true;
                        break;
                    }
                if (near_arm)
                    break;
            }
            unexplained += near_arm ? 0 : 1;
        }
    return ring > 0 ? double(unexplained) / double(ring) : 1.0;
}

// Principal direction of points, oriented away from c.
Eigen::Vector2d principalDir(const std::vector<Eigen::Vector2d> &pts, const Eigen::Vector2d &c,
                             double *rms = nullptr)
{
    Eigen::Vector2d mean = Eigen::Vector2d::Zero();
    for (const auto &p : pts)
        mean += p;
    mean /= double(pts.size());
    Eigen::Matrix2d cov = Eigen::Matrix2d::Zero();
    for (const auto &p : pts)
        cov += (p - mean) * (p - mean).transpose();
    Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> es(cov);
    Eigen::Vector2d d = es.eigenvectors().col(1);
    if (d.dot(mean - c) < 0.0)
        d = -d;
    if (rms)
        *rms = std::sqrt(std::max(0.0, es.eigenvalues()[0]) / double(pts.size()));
    return d;
}

// Least-squares polynomial y = sum c_k x^k (degree 1 or 2) with its residual RMS.
struct Poly {
    Eigen::Vector3d c = Eigen::Vector3d::Zero();
    double rms = 0.0;
    int n = 0;
    double at(double x) const { return c[0] + c[1] * x + c[2] * x * x; }
    double slope(double x) const { return c[1] + 2.0 * c[2] * x; }
};

Poly fitPoly(const std::vector<Eigen::Vector2d> &xy, int degree)
{
    Poly p;
    p.n = int(xy.size());
    const int terms = std::min<int>(degree + 1, int(xy.size()));
    if (terms < 1)
        return p;
    double scale = 1.0;
    for (const auto &q : xy)
        scale = std::max(scale, std::abs(q.x()));
    Eigen::MatrixXd A(long(xy.size()), terms);
    Eigen::VectorXd b(long(xy.size()));
    for (std::size_t i = 0; i < xy.size(); ++i) {
        const double x = xy[i].x() / scale;
        for (int k = 0; k < terms; ++k)
            A(long(i), k) = std::pow(x, k);
        b(long(i)) = xy[i].y();
    }
    const Eigen::VectorXd s = A.colPivHouseholderQr().solve(b);
    for (int k = 0; k < terms; ++k)
        p.c[k] = s[k] / std::pow(scale, k);
    p.rms = std::sqrt((A * s - b).squaredNorm() / double(std::max<long>(1, long(xy.size()) - terms)));
    return p;
}

// Standard error of the x^2 coefficient of a quadratic fitted to xy with residual RMS rms.
double curvatureError(const std::vector<Eigen::Vector2d> &xy, double rms)
{
    Eigen::Matrix3d ata = Eigen::Matrix3d::Zero();
    for (const auto &q : xy) {
        const Eigen::Vector3d row(1.0, q.x(), q.x() * q.x());
        ata += row * row.transpose();
    }
    return rms * std::sqrt(std::max(0.0, ata.inverse()(2, 2)));
}

// A line or curve through skeleton points, for extrapolating to a crossing outside them: in its
// own frame (origin o, direction d) the distance across as a polynomial of the distance along.
struct Element {
    Eigen::Vector2d o = Eigen::Vector2d::Zero(), d = Eigen::Vector2d::UnitX(),
                    nrm = Eigen::Vector2d::UnitY();
    Poly f;
    int degree = 1;
    double rms = 0.0;
    int n = 0;

    Eigen::Vector2d at(double t) const { return o + t * d + f.at(t) * nrm; }
    /// Signed distance of p from the element (first order).
    double distance(const Eigen::Vector2d &p) const
    {
        const double t = d.dot(p - o);
        return (nrm.dot(p - o) - f.at(t)) / std::sqrt(1.0 + f.slope(t) * f.slope(t));
    }
    Eigen::Vector2d tangentAt(const Eigen::Vector2d &p) const
    {
        return (d + f.slope(d.dot(p - o)) * nrm).normalized();
    }
};

Element fitPolyElement(const std::vector<Eigen::Vector2d> &pts, const Eigen::Vector2d &o,
                       const Eigen::Vector2d &dir)
{
    Element e;
    e.o = o;
    e.d = dir;
    e.nrm = Eigen::Vector2d(-dir.y(), dir.x());
    e.n = int(pts.size());
    std::vector<Eigen::Vector2d> ts;
    double t_min = 1e18, t_max = -1e18;
    for (const auto &p : pts) {
        ts.emplace_back(e.d.dot(p - o), e.nrm.dot(p - o));
        t_min = std::min(t_min, ts.back().x());
        t_max = std::max(t_max, ts.back().x());
    }
    e.f = fitPoly(ts, 1);
    if (t_max - t_min > 40.0 && ts.size() >= 10) {
        const Poly q2 = fitPoly(ts, 2);
        if (std::abs(q2.c[2]) > 4.0 * curvatureError(ts, q2.rms)) {
            e.f = q2;
            e.degree = 2;
        }
    }
    e.rms = e.f.rms;
    return e;
}

// The element through pts (quadratic only where the points show the curvature clearly, 4 standard
// errors), refitted once without the points beyond max(1.5, 2.5 RMS) px (where the skeleton path
// runs into a spur of the paint's outline on its way).
Element fitElement(const std::vector<Eigen::Vector2d> &pts, const Eigen::Vector2d &o,
                   const Eigen::Vector2d &dir)
{
    auto trimmed = [](const Element &e, const std::vector<Eigen::Vector2d> &in) {
        std::vector<Eigen::Vector2d> out;
        for (const auto &p : in)
            if (std::abs(e.distance(p)) <= std::max(1.5, 2.5 * e.rms))
                out.push_back(p);
        return out;
    };
    Element e = fitPolyElement(pts, o, dir);
    std::vector<Eigen::Vector2d> kept = trimmed(e, pts);
    if (kept.size() >= 6 && kept.size() < pts.size())
        e = fitPolyElement(kept, o, dir);
    return e;
}

// The widths of a junction's lines: none beyond max_line_width, and, since perspective makes a
// line running away from the camera several times wider than one across the view where they
// meet, only a loose ratio between them.
bool lineWidthsPlausible(double w_min, double w_max, double max_line_width)
{
    return w_max <= max_line_width && w_max <= 6.0 * std::max(1.5, w_min);
}

// A junction whose arms on one side are cut off by the image border, short of a fit (wide near
// lines in the bottom camera: the skeleton of the cut blob has no proper node). It comes from the
// two arms that are long enough, each fitted in its own frame (fitElement), extrapolated to
// their crossing; then each element goes on through the crossing to the
// border (paint all the way, X when both do, T when one does and the other stops at carpet) or not.
std::optional<DetectedJunction> borderJunction(const cv::Mat &mask, const std::vector<Arm> &arms,
                                               const Eigen::Vector2d &c, double r0, double w,
                                               double max_line_width,
                                               const CornerDetectorOptions &options)
{
    std::vector<int> full, cut;
    for (std::size_t k = 0; k < arms.size(); ++k)
        (arms[k].cut ? cut : full).push_back(int(k));
    if (full.size() != 2 || cut.empty())
        return std::nullopt;
    const Arm &a0 = arms[std::size_t(full[0])], &a1 = arms[std::size_t(full[1])];
    // Two arms running on in one line are a through line whose other side is cut: not this case.
    if (a0.dir.dot(a1.dir) < -std::cos(kThroughTolRad))
        return std::nullopt;
    const double max_rms = std::max(1.0, 0.15 * w);
    std::array<Element, 2> el;
    for (int k = 0; k < 2; ++k) {
        const Arm &a = k == 0 ? a0 : a1;
        // Extrapolated to the crossing, well outside the points: a straight line is fitted over a
        // long stretch, a curve (the centre circle, whose curvature changes along the arc) only
        // over the usual fit length next to the junction.
        std::vector<Eigen::Vector2d> pts, near;
        for (const auto &p : a.all) {
            const double d = (p - c).norm();
            if (d >= r0 && d <= r0 + 3.0 * options.fit_length_px)
                pts.push_back(p);
            if (d >= r0 && d <= r0 + options.fit_length_px)
                near.push_back(p);
        }
        if (near.size() < 6)
            return std::nullopt;
        Element &e = el[std::size_t(k)];
        e = fitElement(pts, c, a.dir);
        if (e.degree == 2)
            e = fitElement(near, c, a.dir);
        if (e.rms > max_rms)
            return std::nullopt;
    }
    // The crossing: element 0 as a curve, where element 1's signed distance changes sign, nearest
    // to the cluster.
    const Element &e0 = el[0], &e1 = el[1];
    const double lim = r0 + 2.0 * w;
    std::optional<double> root;
    double prev_t = -lim, prev_f = e1.distance(e0.at(-lim));
    for (double tt = -lim + 1.0; tt <= lim; tt += 1.0) {
        const double f = e1.distance(e0.at(tt));
        if (std::isfinite(f) && std::isfinite(prev_f) && (f == 0.0 || (f > 0.0) != (prev_f > 0.0))) {
            // Bisection.
            double lo = prev_t, hi = tt, flo = prev_f;
            for (int it = 0; it < 40; ++it) {
                const double mid = 0.5 * (lo + hi);
                const double fm = e1.distance(e0.at(mid));
                if ((fm > 0.0) == (flo > 0.0)) {
                    lo = mid;
                    flo = fm;
                } else {
                    hi = mid;
                }
            }
            const double r = 0.5 * (lo + hi);
            if (!root || (e0.at(r) - c).norm() < (e0.at(*root) - c).norm())
                root = r;
        }
        prev_t = tt;
        prev_f = f;
    }
    if (!root)
        return std::nullopt;
    const Eigen::Vector2d x = e0.at(*root);
    if (!std::isfinite(x.x()) || !std::isfinite(x.y()) || (x - c).norm() > r0 + w)
        return std::nullopt;
    const int xi = int(std::lround(x.x())), yi = int(std::lround(x.y()));
    if (xi < 0 || yi < 0 || xi >= mask.cols || yi >= mask.rows || !mask.at<std::uint8_t>(yi, xi))
        return std::nullopt;
    // Tangents at the crossing, pointing along each fitted arm.
    std::array<Eigen::Vector2d, 2> tan;
    for (int k = 0; k < 2; ++k) {
        tan[std::size_t(k)] = el[std::size_t(k)].tangentAt(x);
        if (tan[std::size_t(k)].dot((k == 0 ? a0 : a1).dir) < 0.0)
            tan[std::size_t(k)] = -tan[std::size_t(k)];
    }
    const double sin_angle = std::abs(tan[0].x() * tan[1].y() - tan[0].y() * tan[1].x());
    if (sin_angle < std::max(std::sin(options.min_angle_rad), 1e-3)) // parallel: no crossing
        return std::nullopt;
    // Each element beyond the crossing, from where the other's paint is clear: paint up to the
    // border (it goes on, cut by the border), carpet (it ends at the other), or neither.
    auto onPaint = [&](const Eigen::Vector2d &q) {
        const int u = int(std::lround(q.x())), v = int(std::lround(q.y()));
        return u >= 0 && v >= 0 && u < mask.cols && v < mask.rows && mask.at<std::uint8_t>(v, u) != 0;
    };
    std::array<int, 2> goes_on{0, 0}; // 1 on to the border, -1 stops, 0 unclear
    std::array<std::vector<Eigen::Vector2d>, 2> beyond;
    for (int k = 0; k < 2; ++k) {
        const Eigen::Vector2d back = -tan[std::size_t(k)];
        const Eigen::Vector2d nb(-back.y(), back.x());
        const double s0 = 0.5 * (k == 0 ? a1 : a0).width / sin_angle + 3.0;
        const double s_max = s0 + std::max(15.0, 3.0 * w);
        int on = 0, total = 0;
        bool border = false;
        for (double s = s0; s <= s_max; s += 1.5) {
            const Eigen::Vector2d q = x + s * back;
            if (q.x() < 1.0 || q.y() < 1.0 || q.x() > mask.cols - 2.0 || q.y() > mask.rows - 2.0) {
                border = true;
                break;
            }
            ++total;
            bool hit = false;
            for (double o = -2.0; o <= 2.0 && !hit; o += 1.0)
                hit = onPaint(q + o * nb);
            on += hit ? 1 : 0;
            if (hit)
                beyond[std::size_t(k)].push_back(q);
        }
        if (total >= 4 && border && on >= 0.8 * total)
            goes_on[std::size_t(k)] = 1;
        else if (total >= 6 && on <= 0.2 * total)
            goes_on[std::size_t(k)] = -1;
        else
            return std::nullopt;
    }
    const int n_on = (goes_on[0] > 0 ? 1 : 0) + (goes_on[1] > 0 ? 1 : 0);
    if (n_on == 0)
        return std::nullopt;
    // Each cut arm runs where a continuing element goes on.
    for (int k : cut) {
        const Eigen::Vector2d dc = (arms[std::size_t(k)].all.back() - x).normalized();
        bool matched = false;
        for (int e = 0; e < 2; ++e)
            matched = matched || (goes_on[std::size_t(e)] > 0 &&
                                  dc.dot(-tan[std::size_t(e)]) > std::cos(35.0 * kPi / 180.0));
        if (!matched)
            return std::nullopt;
    }
    // Widths of lines (perspective allows a loose ratio, as for the other junctions) and no paint
    // around that neither the arms nor the elements' ways on to the border explain.
    if (!lineWidthsPlausible(std::min(a0.width, a1.width), std::max(a0.width, a1.width), max_line_width))
        return std::nullopt;
    std::vector<Arm> explained = arms;
    for (int k = 0; k < 2; ++k) {
        if (goes_on[std::size_t(k)] <= 0)
            continue;
        Arm on;
        on.all = beyond[std::size_t(k)];
        on.half.assign(on.all.size(), 0.5 * (k == 0 ? a0 : a1).width);
        explained.push_back(std::move(on));
    }
    if (unexplainedPaint(mask, explained, c, r0, r0 + std::max(12.0, 2.0 * w)) > 0.05)
        return std::nullopt;
    DetectedJunction dj;
    dj.type = n_on == 2 ? JunctionType::X : JunctionType::T;
    dj.pixel = x;
    dj.sigma_px = std::sqrt(el[0].rms * el[0].rms / double(std::max(1, el[0].n)) +
                            el[1].rms * el[1].rms / double(std::max(1, el[1].n)));
    dj.angle_rad = std::acos(std::clamp(std::abs(tan[0].dot(tan[1])), 0.0, 1.0));
    auto fullArm = [&](int k) {
        const Arm &a = k == 0 ? a0 : a1;
        JunctionArm ja;
        ja.direction = tan[std::size_t(k)];
        ja.points_px = a.pts;
        ja.width_px = a.width;
        return ja;
    };
    auto cutArm = [&](int k) {
        JunctionArm ja;
        ja.direction = -tan[std::size_t(k)];
        ja.points_px = beyond[std::size_t(k)];
        ja.width_px = (k == 0 ? a0 : a1).width;
        return ja;
    };
    // Through line first for a T: the element that goes on.
    const int through = goes_on[0] > 0 ? 0 : 1;
    dj.arms.push_back(fullArm(through));
    dj.arms.push_back(cutArm(through));
    dj.arms.push_back(fullArm(1 - through));
    if (n_on == 2)
        dj.arms.push_back(cutArm(1 - through));
    return dj;
}

} // namespace

std::vector<DetectedJunction>
skeletonJunctions(const cv::Mat &mask, const cv::Mat &skeleton,
                  const std::function<bool(const Eigen::Vector2d &)> &on_carpet,
                  const CornerDetectorOptions &options)
{
    std::vector<DetectedJunction> out;
    cv::Mat dist;
    cv::distanceTransform(mask, dist, cv::DIST_L2, cv::DIST_MASK_PRECISE);
    const Graph g = buildGraph(skeleton, dist);

    // Junction nodes (three or more arms) joined by short chains are one junction: at a shallow
    // crossing the skeleton splits into two branch points up to ~w / sin(angle / 2) apart.
    std::vector<int> parent(g.nodes.size());
    std::iota(parent.begin(), parent.end(), 0);
    std::function<int(int)> find = [&](int i) {
        return parent[std::size_t(i)] == i ? i : parent[std::size_t(i)] = find(parent[std::size_t(i)]);
    };
    for (std::size_t n = 0; n < g.nodes.size(); ++n) {
        if (g.degree[n] < 3)
            continue;
        for (int e : g.incident[n]) {
            if (g.edges[std::size_t(e)].spur)
                continue;
            const Path p = tracePath(g, dist, int(n), e, 200);
            if (p.end_node < 0 || p.end_node == int(n) || g.degree[std::size_t(p.end_node)] < 3)
                continue;
            std::vector<double> w;
            for (int k : g.incident[n])
                if (k != e && !g.edges[std::size_t(k)].spur)
                    w.push_back(g.edges[std::size_t(k)].width);
            for (int k : g.incident[std::size_t(p.end_node)])
                if (k != e && !g.edges[std::size_t(k)].spur)
                    w.push_back(g.edges[std::size_t(k)].width);
            const double w_ref = median(w);
            if (double(p.px.size()) <= 5.0 * w_ref + 6.0)
                parent[std::size_t(find(int(n)))] = find(p.end_node);
        }
    }
    std::vector<std::vector<int>> clusters(g.nodes.size());
    for (std::size_t n = 0; n < g.nodes.size(); ++n)
        if (g.degree[n] >= 3)
            clusters[std::size_t(find(int(n)))].push_back(int(n));

    const double max_line_width = 0.75 * options.max_width_px;
    for (const std::vector<int> &cluster : clusters) {
        if (cluster.empty())
            continue;
        auto inCluster = [&](int n) {
            return n >= 0 && std::find(cluster.begin(), cluster.end(), n) != cluster.end();
        };
        Eigen::Vector2d c = Eigen::Vector2d::Zero();
        for (int n : cluster)
            c += nodeCentre(g.nodes[std::size_t(n)]);
        c /= double(cluster.size());
        double extent = 0.0;
        for (int n : cluster)
            for (const cv::Point &p : g.nodes[std::size_t(n)])
                extent = std::max(extent, (toEigen(p) - c).norm());
        // Arms: paths leaving the cluster.
        std::vector<Path> paths;
        for (int n : cluster)
            for (int e : g.incident[std::size_t(n)]) {
                if (g.edges[std::size_t(e)].spur)
                    continue;
                Path p = tracePath(g, dist, n, e, 400);
                const Edge &ed = g.edges[std::size_t(e)];
                const bool internal = inCluster(ed.node[0]) && inCluster(ed.node[1]);
                if (internal || (inCluster(p.end_node) && p.px.size() < 60))
                    continue;
                paths.push_back(std::move(p));
            }
        if (paths.size() < 3 || paths.size() > 4)
            continue;
        std::vector<double> pw;
        for (const Path &p : paths)
            pw.push_back(median(p.width));
        const double w = std::max(1.0, median(pw));
        const double r0 = extent + w + 2.0;
        const double r_dir = r0 + std::max(15.0, 2.0 * w);
        const double r_fit = r0 + options.fit_length_px;
        std::vector<Arm> arms;
        bool ok = on_carpet(c);
        for (const Path &p : paths) {
            Arm a;
            std::vector<double> wa;
            std::vector<Eigen::Vector2d> near;
            int carpet = 0;
            for (std::size_t k = 0; k < p.px.size(); ++k) {
                const Eigen::Vector2d q = toEigen(p.px[k]);
                const double d = (q - c).norm();
                a.all.push_back(q);
                a.half.push_back(double(dist.at<float>(p.px[k])));
                a.reach = std::max(a.reach, d);
                if (d < r0 || d > r_fit)
                    continue;
                a.pts.push_back(q);
                wa.push_back(p.width[k]);
                carpet += on_carpet(q) ? 1 : 0;
                if (d <= r_dir)
                    near.push_back(q);
            }
            // A branch ending free must be longer than the spur the skeleton grows into the tip
            // of an acute L (up to w / (2 sin(angle / 2)) px): that spur would pass for an arm.
            // One leaving the image is cut off, not a tip.
            const cv::Point &last = p.px.back();
            const double border_gap = std::min({double(last.x), double(last.y),
                                                double(mask.cols - 1 - last.x),
                                                double(mask.rows - 1 - last.y)});
            const bool at_border = border_gap <= 3.0;
            const double min_reach =
                r0 + (p.end_node < 0 && !at_border ? std::max(15.0, 3.0 * w)
                                                   : std::max(10.0, 1.5 * w));
            const bool long_enough = a.pts.size() >= 6 && near.size() >= 4 && a.reach >= min_reach;
            // A wide line's skeleton ends (or forks into spurs to the paint's corners) about half
            // a width inside the border that cuts it.
            const bool cut_by_border = border_gap <= std::max(3.0, 0.5 * w + 3.0);
            if ((!long_enough && !cut_by_border) || carpet < int(0.75 * double(a.pts.size()))) {
                ok = false;
                break;
            }
            if (!long_enough) {
                // Cut off by the image border before it can be fitted: it explains paint, and the
                // junction comes from the other arms (borderJunction).
                a.cut = true;
                a.width = median(p.width);
                arms.push_back(std::move(a));
                continue;
            }
            a.width = median(wa);
            a.dir = principalDir(near, c);
            for (const auto &q : near)
                a.mean += q;
            a.mean /= double(near.size());
            arms.push_back(std::move(a));
        }
        if (!ok)
            continue;
        if (std::any_of(arms.begin(), arms.end(), [](const Arm &a) { return a.cut; })) {
            if (auto dj = borderJunction(mask, arms, c, r0, w, max_line_width, options))
                out.push_back(std::move(*dj));
            continue;
        }
        // The through line: two arms continuing each other, the straightest such pair.
        int ti = -1, tj = -1;
        double best_rms = 1e9;
        Eigen::Vector2d t_dir = Eigen::Vector2d::UnitX();
        for (std::size_t i = 0; i < arms.size(); ++i)
            for (std::size_t j = i + 1; j < arms.size(); ++j) {
                if (arms[i].dir.dot(arms[j].dir) > -std::cos(kThroughTolRad))
                    continue;
                std::vector<Eigen::Vector2d> both = arms[i].pts;
                both.insert(both.end(), arms[j].pts.begin(), arms[j].pts.end());
                double rms = 0.0;
                const Eigen::Vector2d d = principalDir(both, c + 1e-9 * arms[i].dir, &rms);
                if (rms < best_rms) {
                    best_rms = rms;
                    ti = int(i);
                    tj = int(j);
                    t_dir = d.dot(arms[i].dir) >= 0.0 ? d : Eigen::Vector2d(-d);
                }
            }
        // Straight within a fraction of the lines' width at the junction (the paths' own median
        // width can come from a thin line far along one of them).
        std::vector<double> arm_widths;
        for (const Arm &a : arms)
            arm_widths.push_back(a.width);
        if (ti < 0 || best_rms > std::max(1.0, 0.15 * median(arm_widths)))
            continue;
        // The others: for an X one on each side of the through line, for a T one stem.
        const Eigen::Vector2d n(-t_dir.y(), t_dir.x());
        std::vector<int> others;
        for (std::size_t k = 0; k < arms.size(); ++k)
            if (int(k) != ti && int(k) != tj)
                others.push_back(int(k));
        bool sides_ok = true;
        for (int k : others)
            sides_ok = sides_ok &&
                       std::abs(arms[std::size_t(k)].dir.dot(n)) > std::sin(options.min_angle_rad);
        if (others.size() == 2)
            sides_ok = sides_ok && n.dot(arms[std::size_t(others[0])].mean - c) *
                                           n.dot(arms[std::size_t(others[1])].mean - c) <
                                       0.0;
        // Widths: lines, and the elements about as wide as each other where they meet.
        double w_min = 1e9, w_max = 0.0;
        for (const Arm &a : arms) {
            w_min = std::min(w_min, a.width);
            w_max = std::max(w_max, a.width);
        }
        const bool widths_ok = lineWidthsPlausible(w_min, w_max, max_line_width);
        // Unexplained paint around the junction: mask pixels in the ring r0..r0 + max(12, 2w)
        // farther than half a width (+2 px) from every arm.
        const double clutter = unexplainedPaint(mask, arms, c, r0, r0 + std::max(12.0, 2.0 * w));
        if (!sides_ok || !widths_ok || clutter > 0.05)
            continue;

        // Position: the through line as v(u) and the other element as u(v) in the frame of the
        // through line, so a curve crossing it (the centre circle) is a function too.
        auto toFrame = [&](const Eigen::Vector2d &p) {
            return Eigen::Vector2d(t_dir.dot(p - c), n.dot(p - c));
        };
        std::vector<Eigen::Vector2d> uv;
        for (int k : {ti, tj})
            for (const auto &p : arms[std::size_t(k)].pts)
                uv.push_back(toFrame(p));
        double span = 0.0;
        for (const auto &q : uv)
            span = std::max(span, std::abs(q.x()));
        const Poly f = fitPoly(uv, span > 40.0 && uv.size() >= 10 ? 2 : 1);
        std::vector<Eigen::Vector2d> vu;
        for (int k : others) {
            // Points until the element turns towards the through line's direction.
            const Arm &a = arms[std::size_t(k)];
            Eigen::Vector2d prev = toFrame(a.pts.front());
            for (const auto &p : a.pts) {
                const Eigen::Vector2d q = toFrame(p);
                if ((q - prev).norm() >= 4.0) {
                    if (std::abs(q.y() - prev.y()) < 0.5 * std::abs(q.x() - prev.x()))
                        break;
                    prev = q;
                }
                if ((p - c).norm() > r0 + (others.size() == 2 ? 30.0 : options.fit_length_px))
                    break;
                vu.emplace_back(q.y(), q.x());
            }
        }
        if (vu.size() < 4)
            continue;
        const Poly gpoly = fitPoly(vu, others.size() == 2 && vu.size() >= 8 ? 2 : 1);
        double u = 0.0, v = 0.0;
        for (int it = 0; it < 10; ++it) {
            u = gpoly.at(v);
            v = f.at(u);
        }
        const Eigen::Vector2d x = c + u * t_dir + v * n;
        if (!std::isfinite(x.x()) || (x - c).norm() > r0 + w)
            continue;
        DetectedJunction dj;
        dj.type = others.size() == 2 ? JunctionType::X : JunctionType::T;
        dj.pixel = x;
        dj.sigma_px = std::sqrt(f.rms * f.rms / std::max(1, f.n) +
                                gpoly.rms * gpoly.rms / std::max(1, gpoly.n));
        const Eigen::Vector2d tan_t = (t_dir + f.slope(u) * n).normalized();
        const Eigen::Vector2d tan_o = (gpoly.slope(v) * t_dir + n).normalized();
        dj.angle_rad = std::acos(std::clamp(std::abs(tan_t.dot(tan_o)), 0.0, 1.0));
        // Each arm along its element's tangent at the crossing, pointing the way the arm runs.
        auto addArm = [&](int k, const Eigen::Vector2d &tangent) {
            const Arm &a = arms[std::size_t(k)];
            JunctionArm ja;
            ja.direction = tangent.dot(a.dir) >= 0.0 ? tangent : Eigen::Vector2d(-tangent);
            ja.points_px = a.pts;
            ja.width_px = a.width;
            dj.arms.push_back(std::move(ja));
        };
        for (int k : {ti, tj})
            addArm(k, tan_t);
        for (int k : others)
            addArm(k, tan_o);
        out.push_back(std::move(dj));
    }
    return out;
}

} // namespace hm::detail
