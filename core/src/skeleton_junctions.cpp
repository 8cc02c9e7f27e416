#include "skeleton_junctions.h"

#include <Eigen/Dense>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <array>
#include <cmath>
#include <numeric>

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

double median(std::vector<double> v)
{
    if (v.empty())
        return 0.0;
    const std::size_t m = v.size() / 2;
    std::nth_element(v.begin(), v.begin() + long(m), v.end());
    return v[m];
}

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
};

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

    const double max_line_width = 0.5 * options.max_width_px;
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
            const bool at_border = last.x <= 3 || last.y <= 3 || last.x >= mask.cols - 4 ||
                                   last.y >= mask.rows - 4;
            const double min_reach =
                r0 + (p.end_node < 0 && !at_border ? std::max(15.0, 3.0 * w)
                                                   : std::max(10.0, 1.5 * w));
            if (a.pts.size() < 6 || near.size() < 4 || a.reach < min_reach ||
                carpet < int(0.75 * double(a.pts.size()))) {
                ok = false;
                break;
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
        if (ti < 0 || best_rms > std::max(1.0, 0.15 * w))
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
        // Perspective makes a line running away from the camera several times wider than one
        // across the view where they meet, so only a loose ratio holds.
        const bool widths_ok = w_max <= max_line_width && w_max <= 6.0 * std::max(1.5, w_min);
        // Unexplained paint around the junction: mask pixels in the ring r0..r0 + max(12, 2w)
        // farther than half a width (+2 px) from every arm.
        const double r_out = r0 + std::max(12.0, 2.0 * w);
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
        const double clutter = ring > 0 ? double(unexplained) / double(ring) : 1.0;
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
