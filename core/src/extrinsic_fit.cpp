#include "hm/core/extrinsic_fit.h"

#include "hm/core/head_aiming.h"
#include "hm/core/line_scan.h"
#include "hm/core/pitch_profile.h"
#include "hm/core/units.h"

#include <Eigen/Dense>

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <map>
#include <numeric>
#include <set>
#include <sstream>

namespace hm {

namespace {

// Crossings closer than this or farther than this from the camera's foot are not used: too close
// the line is cut by the image border, too far it is a pixel wide and its distance is ill-posed.
constexpr double kMinCrossingMm = 250.0;
constexpr double kMaxCrossingMm = 6000.0;
// Lines met at a grazing angle have an ill-defined crossing distance along the ray.
constexpr double kMinIncidenceRad = degToRad(25.0);
// The largest servo pitch error the search expects (DESIGN: up to 5 degrees), with margin.
constexpr double kMaxBiasRad = degToRad(8.0);
// Width of painted lines in every SPL field file; measurePitchSweep gets no field.
constexpr double kSplLineWidthMm = 50.0;

using Vec = Eigen::VectorXd;
using Mat = Eigen::MatrixXd;

std::string fmt(double v, int digits = 3)
{
    std::ostringstream s;
    s.setf(std::ios::fixed);
    s.precision(digits);
    s << v;
    return s.str();
}

// ---------------------------------------------------------------------------------------------
// Observations and association

struct Crossing {
    double distance_mm;      ///< from the camera foot along the ray, to the paint's centre
    double half_along_mm;    ///< half the paint's extent along the ray
    const std::string *element;
};

struct Obs {
    int sweep;
    int frame; ///< index into the sweep's frames
    CameraId camera;
    double q;  ///< head pitch reading
    double a0; ///< reading + nominal tilt + pixel angle: the depression the nominal model predicts
    double h;  ///< camera height from the kinematics
    // How the camera centre moves when the true pitch differs from the reading: the centre sits
    // 80-90 mm from the neck axis, so a 5-degree servo error moves it by 7 mm, 1 % of a short
    // distance. Height and forward shift per radian of pitch, from the nominal chain.
    double dh_dpitch = 0.0;
    double dfoot_dpitch = 0.0;
};

struct Problem {
    const std::vector<SweepMeasurement> *sweeps;
    const FieldModel *field;
    const HeadGeometry *nominal;
    std::vector<Obs> obs;
    // Per camera (0 bottom, 1 top): normalisation of the polynomial argument.
    std::array<double, 2> centre{0, 0};
    std::array<double, 2> scale{1, 1};
    std::array<bool, 2> present{false, false};
    std::array<double, 2> q_min{0, 0}, q_max{0, 0};
};

int camIndex(CameraId c)
{
    return c == CameraId::Top ? 1 : 0;
}

// Crossings of every frame for a set of placements, with element names kept alive.
struct CrossingCache {
    std::vector<std::vector<std::vector<Crossing>>> per_sweep; ///< [sweep][frame] -> crossings
    std::vector<std::string> names;                            ///< stable storage
    std::map<std::string, const std::string *> interned;
};

const std::string *intern(CrossingCache &cache, const std::string &name)
{
    auto it = cache.interned.find(name);
    if (it != cache.interned.end())
        return it->second;
    // std::map nodes are stable; store the name in the key itself.
    auto res = cache.interned.emplace(name, nullptr);
    res.first->second = &res.first->first;
    return res.first->second;
}

void fillCrossings(const Problem &pb, const std::vector<Placement> &placements, CrossingCache &cache)
{
    cache.per_sweep.resize(pb.sweeps->size());
    for (std::size_t s = 0; s < pb.sweeps->size(); ++s) {
        const SweepMeasurement &sw = (*pb.sweeps)[s];
        auto &frames = cache.per_sweep[s];
        frames.resize(sw.frames.size());
        for (std::size_t f = 0; f < sw.frames.size(); ++f) {
            const SweepFrame &fr = sw.frames[f];
            const Eigen::Vector2d foot = placements[s].toField(fr.foot_robot_mm);
            const Placement from{foot.x(), foot.y(), placements[s].heading_rad + fr.reading.yaw_rad};
            auto &out = frames[f];
            out.clear();
            for (const LineCrossing &c :
                 pb.field->crossingsAlongBearing(from, 0.0, kMaxCrossingMm)) {
                if (c.distance_mm < kMinCrossingMm || c.incidence_rad < kMinIncidenceRad)
                    continue;
                out.push_back({c.distance_mm,
                               0.5 * pb.field->lineWidthMm() / std::sin(c.incidence_rad),
                               intern(cache, c.element)});
            }
        }
    }
}

// ---------------------------------------------------------------------------------------------
// The profile model: per camera a polynomial p_c(t), t = (q - centre_c) / scale_c.

struct Profile {
    int degree = 0;
    std::array<Vec, 2> coef; ///< per camera
    bool valid = false;
};

double evalProfile(const Problem &pb, const Profile &p, int cam, double q)
{
    const Vec &c = p.coef[std::size_t(cam)];
    if (c.size() == 0)
        return 0.0;
    const double t = (q - pb.centre[std::size_t(cam)]) / pb.scale[std::size_t(cam)];
    double v = 0.0;
    for (int j = int(c.size()) - 1; j >= 0; --j)
        v = v * t + c[j];
    return v;
}

struct Assoc {
    int k = -1;         ///< crossing index, -1 none
    double r = 0.0;     ///< residual in angle: true depression - predicted
    double beta = 0.0;  ///< true depression of the associated crossing
};

Assoc associate(const Problem &pb, const CrossingCache &cache, const Obs &o, double dh,
                double predicted)
{
    Assoc best;
    double best_abs = std::numeric_limits<double>::infinity();
    const auto &cr = cache.per_sweep[std::size_t(o.sweep)][std::size_t(o.frame)];
    for (std::size_t k = 0; k < cr.size(); ++k) {
        // The detector reports the midpoint of the paint's two edges in the image; perspective
        // puts that slightly nearer than the image of the centre line (0.03 degrees at 0.6 m),
        // so predict the same midpoint.
        const double corr = predicted - o.a0; // the profile's pitch correction at this frame
        const double h = o.h + dh + o.dh_dpitch * corr;
        const double g = cr[k].distance_mm - o.dfoot_dpitch * corr;
        const double beta = 0.5 * (std::atan2(h, g - cr[k].half_along_mm) +
                                   std::atan2(h, g + cr[k].half_along_mm));
        const double r = beta - predicted;
        if (std::abs(r) < best_abs) {
            best_abs = std::abs(r);
            best = {int(k), r, beta};
        }
    }
    (void)pb;
    return best;
}

double robustSigma(std::vector<double> r)
{
    if (r.empty())
        return 0.0;
    for (double &x : r)
        x = std::abs(x);
    std::nth_element(r.begin(), r.begin() + long(r.size() / 2), r.end());
    return 1.4826 * r[r.size() / 2];
}

struct InnerResult {
    Profile profile;
    std::vector<Assoc> assoc;
    std::vector<char> inlier;
    double cost = std::numeric_limits<double>::infinity();
    int inliers = 0;
    int iterations = 0;
    bool stable = false;
    Mat covariance; ///< of the stacked coefficients [bottom..., top...]
    double sigma = 0.0;
    double condition = 0.0;
};

// Cost used to compare placements: a Cauchy loss of the angle residuals, so that outliers and
// unassociated points count but do not dominate.
constexpr double kCostScaleRad = degToRad(0.15);

double cauchy(double r)
{
    const double z = r / kCostScaleRad;
    return std::log1p(z * z);
}

// Linear least squares for the per-camera polynomials given the associations (QR on a design
// matrix with column scaling; the caller's mask selects observations).
bool solveProfile(const Problem &pb, const std::vector<Assoc> &assoc, const std::vector<char> &use,
                  int degree, const std::vector<char> *holdout, Profile &out, Mat *cov,
                  double *sigma, double *condition)
{
    const int per = degree + 1;
    std::array<int, 2> offset{-1, -1};
    int cols = 0;
    for (int c = 0; c < 2; ++c)
        if (pb.present[std::size_t(c)]) {
            offset[std::size_t(c)] = cols;
            cols += per;
        }
    std::vector<int> rows;
    std::array<int, 2> count{0, 0};
    for (std::size_t i = 0; i < pb.obs.size(); ++i) {
        if (!use[i] || assoc[i].k < 0 || (holdout && (*holdout)[i]))
            continue;
        rows.push_back(int(i));
        count[std::size_t(camIndex(pb.obs[i].camera))]++;
    }
    for (int c = 0; c < 2; ++c)
        if (pb.present[std::size_t(c)] && count[std::size_t(c)] < per + 1)
            return false;
    if (cols == 0 || int(rows.size()) <= cols)
        return false;
    Mat A = Mat::Zero(Eigen::Index(rows.size()), cols);
    Vec y(Eigen::Index(rows.size()));
    for (std::size_t r = 0; r < rows.size(); ++r) {
        const Obs &o = pb.obs[std::size_t(rows[r])];
        const int c = camIndex(o.camera);
        const double t = (o.q - pb.centre[std::size_t(c)]) / pb.scale[std::size_t(c)];
        double tp = 1.0;
        for (int j = 0; j < per; ++j) {
            A(Eigen::Index(r), offset[std::size_t(c)] + j) = tp;
            tp *= t;
        }
        y(Eigen::Index(r)) = assoc[std::size_t(rows[r])].beta - o.a0;
    }
    // Column scaling keeps the QR and the condition number meaningful.
    Vec norms = A.colwise().norm().transpose();
    for (Eigen::Index j = 0; j < cols; ++j)
        if (norms(j) < 1e-12)
            return false;
    Mat As = A * norms.cwiseInverse().asDiagonal();
    Eigen::ColPivHouseholderQR<Mat> qr(As);
    if (qr.rank() < cols)
        return false;
    Vec xs = qr.solve(y);
    Vec x = norms.cwiseInverse().asDiagonal() * xs;
    out.degree = degree;
    for (int c = 0; c < 2; ++c) {
        if (offset[std::size_t(c)] >= 0)
            out.coef[std::size_t(c)] = x.segment(offset[std::size_t(c)], per);
        else
            out.coef[std::size_t(c)] = Vec();
    }
    out.valid = true;
    if (cov || sigma || condition) {
        const Vec res = y - A * x;
        const double dof = double(rows.size()) - cols;
        const double s2 = res.squaredNorm() / std::max(1.0, dof);
        if (sigma)
            *sigma = std::sqrt(s2);
        if (cov) {
            // (As^T As)^-1 via the QR's R: cov_s = P R^-1 R^-T P^T.
            Mat R = qr.matrixR().topLeftCorner(cols, cols).triangularView<Eigen::Upper>();
            Mat Rinv = R.triangularView<Eigen::Upper>().solve(Mat::Identity(cols, cols));
            Mat covs = qr.colsPermutation() * (Rinv * Rinv.transpose()) *
                       qr.colsPermutation().transpose();
            *cov = s2 * (norms.cwiseInverse().asDiagonal() * covs *
                         norms.cwiseInverse().asDiagonal());
        }
        if (condition) {
            Eigen::JacobiSVD<Mat> svd(As);
            const Vec sv = svd.singularValues();
            *condition = sv(sv.size() - 1) > 0 ? sv(0) / sv(sv.size() - 1)
                                               : std::numeric_limits<double>::infinity();
        }
    }
    return true;
}

// Weighted least squares for the per-camera polynomials (weights from the robust loss).
bool solveWeighted(const Problem &pb, const std::vector<Assoc> &assoc,
                   const std::vector<double> &weight, int degree, Profile &out)
{
    const int per = degree + 1;
    out = Profile{};
    out.degree = degree;
    for (int c = 0; c < 2; ++c) {
        if (!pb.present[std::size_t(c)])
            continue;
        std::vector<std::size_t> rows;
        for (std::size_t i = 0; i < pb.obs.size(); ++i)
            if (camIndex(pb.obs[i].camera) == c && weight[i] > 1e-6)
                rows.push_back(i);
        double wsum = 0.0;
        for (std::size_t i : rows)
            wsum += weight[i];
        if (int(rows.size()) < per + 1 || wsum < per + 0.5)
            return false;
        Mat A(Eigen::Index(rows.size()), per);
        Vec y(Eigen::Index(rows.size()));
        for (std::size_t r = 0; r < rows.size(); ++r) {
            const Obs &o = pb.obs[rows[r]];
            const double sw = std::sqrt(weight[rows[r]]);
            const double t = (o.q - pb.centre[std::size_t(c)]) / pb.scale[std::size_t(c)];
            double tp = 1.0;
            for (int j = 0; j < per; ++j) {
                A(Eigen::Index(r), j) = sw * tp;
                tp *= t;
            }
            y(Eigen::Index(r)) = sw * (assoc[rows[r]].beta - o.a0);
        }
        Eigen::ColPivHouseholderQR<Mat> qr(A);
        if (qr.rank() < per)
            return false;
        out.coef[std::size_t(c)] = qr.solve(y);
    }
    out.valid = true;
    return true;
}

// Constant bias per camera that best explains the observations (a robust 1-D scan), the start of
// the iterative association.
Profile biasScan(const Problem &pb, const CrossingCache &cache, double dh, double tau)
{
    Profile p;
    p.degree = 0;
    for (int c = 0; c < 2; ++c) {
        if (!pb.present[std::size_t(c)])
            continue;
        double best_b = 0.0, best_cost = std::numeric_limits<double>::infinity();
        for (double b = -kMaxBiasRad; b <= kMaxBiasRad + 1e-12; b += degToRad(0.2)) {
            double cost = 0.0;
            for (const Obs &o : pb.obs) {
                if (camIndex(o.camera) != c)
                    continue;
                const Assoc a = associate(pb, cache, o, dh, o.a0 + b);
                cost += a.k < 0 ? tau * tau : std::min(a.r * a.r, tau * tau);
            }
            if (cost < best_cost) {
                best_cost = cost;
                best_b = b;
            }
        }
        p.coef[std::size_t(c)] = Vec::Constant(1, best_b);
    }
    p.valid = true;
    return p;
}

// Iterative association and robust linear fit for fixed placements and height offset:
// iteratively reweighted least squares with Cauchy weights whose scale shrinks from a degree (a
// 5-degree nonlinear servo error is not captured by the starting constant bias) to the final
// scale. Smooth weights keep the cost continuous for the placement search around it.
InnerResult solveInner(const Problem &pb, const CrossingCache &cache, double dh, int degree,
                       Profile start, const std::vector<char> *holdout = nullptr,
                       bool want_stats = false)
{
    InnerResult res;
    const std::size_t n = pb.obs.size();
    res.assoc.assign(n, {});
    res.inlier.assign(n, 0);
    Profile current = start;
    const double scales[] = {degToRad(1.5), degToRad(0.8), degToRad(0.4), degToRad(0.2),
                             kCostScaleRad, kCostScaleRad, kCostScaleRad, kCostScaleRad};
    std::vector<int> last_k;
    for (int it = 0; it < int(std::size(scales)); ++it) {
        const double tau = scales[it];
        std::vector<Assoc> assoc(n);
        std::vector<double> weight(n, 0.0);
        std::vector<int> ks(n, -1);
        for (std::size_t i = 0; i < n; ++i) {
            const Obs &o = pb.obs[i];
            const double pred = o.a0 + evalProfile(pb, current, camIndex(o.camera), o.q);
            assoc[i] = associate(pb, cache, o, dh, pred);
            ks[i] = assoc[i].k;
            if (assoc[i].k >= 0 && !(holdout && (*holdout)[i])) {
                const double z = assoc[i].r / tau;
                weight[i] = 1.0 / (1.0 + z * z);
            }
        }
        const int d = std::min(degree, it == 0 ? 1 : degree);
        Profile next;
        if (!solveWeighted(pb, assoc, weight, d, next))
            break;
        res.assoc = assoc;
        current = next;
        res.iterations = it + 1;
        if (tau == kCostScaleRad && ks == last_k && d == degree) {
            res.stable = true;
            break;
        }
        last_k = ks;
    }
    res.profile = current;
    // Inliers for the statistics: within four robust sigmas (at least 0.12 degrees).
    std::vector<double> rs;
    for (std::size_t i = 0; i < n; ++i) {
        const Obs &o = pb.obs[i];
        const double pred = o.a0 + evalProfile(pb, current, camIndex(o.camera), o.q);
        res.assoc[i] = associate(pb, cache, o, dh, pred);
        if (res.assoc[i].k >= 0 && !(holdout && (*holdout)[i]))
            rs.push_back(res.assoc[i].r);
    }
    const double gate = std::max(4.0 * robustSigma(rs), degToRad(0.12));
    res.cost = 0.0;
    res.inliers = 0;
    for (std::size_t i = 0; i < n; ++i) {
        if (holdout && (*holdout)[i])
            continue;
        const Assoc &a = res.assoc[i];
        res.cost += a.k < 0 ? cauchy(degToRad(3.0)) : cauchy(a.r);
        res.inlier[i] = a.k >= 0 && std::abs(a.r) < gate;
        res.inliers += res.inlier[i] ? 1 : 0;
    }
    if (want_stats && current.valid) {
        Profile tmp;
        if (solveProfile(pb, res.assoc, res.inlier, current.degree, holdout, tmp, &res.covariance,
                         &res.sigma, &res.condition))
            res.profile = tmp;
    }
    return res;
}

// ---------------------------------------------------------------------------------------------
// Nelder-Mead over a small parameter vector.

template <typename F>
Vec nelderMead(F &&cost, Vec x0, const Vec &step, int max_evals, const Vec &tol, int &evals,
               bool &converged)
{
    const int n = int(x0.size());
    std::vector<Vec> pts(std::size_t(n + 1), x0);
    std::vector<double> val(std::size_t(n + 1));
    for (int i = 0; i < n; ++i)
        pts[std::size_t(i + 1)](i) += step(i);
    for (int i = 0; i <= n; ++i)
        val[std::size_t(i)] = cost(pts[std::size_t(i)]);
    evals = n + 1;
    converged = false;
    while (evals < max_evals) {
        std::vector<int> idx(std::size_t(n + 1));
        std::iota(idx.begin(), idx.end(), 0);
        std::sort(idx.begin(), idx.end(), [&](int a, int b) { return val[std::size_t(a)] < val[std::size_t(b)]; });
        std::vector<Vec> p2;
        std::vector<double> v2;
        for (int i : idx) {
            p2.push_back(pts[std::size_t(i)]);
            v2.push_back(val[std::size_t(i)]);
        }
        pts = p2;
        val = v2;
        bool small = true;
        for (int i = 1; i <= n && small; ++i)
            small = ((pts[std::size_t(i)] - pts[0]).cwiseAbs().array() <= tol.array()).all();
        if (small) {
            converged = true;
            break;
        }
        Vec centroid = Vec::Zero(n);
        for (int i = 0; i < n; ++i)
            centroid += pts[std::size_t(i)];
        centroid /= n;
        const Vec &worst = pts[std::size_t(n)];
        const Vec xr = centroid + (centroid - worst);
        const double fr = cost(xr);
        ++evals;
        if (fr < val[0]) {
            const Vec xe = centroid + 2.0 * (centroid - worst);
            const double fe = cost(xe);
            ++evals;
            if (fe < fr) {
                pts[std::size_t(n)] = xe;
                val[std::size_t(n)] = fe;
            } else {
                pts[std::size_t(n)] = xr;
                val[std::size_t(n)] = fr;
            }
        } else if (fr < val[std::size_t(n - 1)]) {
            pts[std::size_t(n)] = xr;
            val[std::size_t(n)] = fr;
        } else {
            const bool outside = fr < val[std::size_t(n)];
            const Vec xc = outside ? Vec(centroid + 0.5 * (xr - centroid))
                                   : Vec(centroid + 0.5 * (worst - centroid));
            const double fc = cost(xc);
            ++evals;
            if (fc < std::min(fr, val[std::size_t(n)])) {
                pts[std::size_t(n)] = xc;
                val[std::size_t(n)] = fc;
            } else {
                for (int i = 1; i <= n; ++i) {
                    pts[std::size_t(i)] = pts[0] + 0.5 * (pts[std::size_t(i)] - pts[0]);
                    val[std::size_t(i)] = cost(pts[std::size_t(i)]);
                    ++evals;
                }
            }
        }
    }
    std::size_t best = 0;
    for (std::size_t i = 1; i < pts.size(); ++i)
        if (val[i] < val[best])
            best = i;
    return pts[best];
}

// Parameters of the outer search: per sweep (x, y, heading), then the height offset.
std::vector<Placement> placementsOf(const Vec &x, std::size_t sweeps)
{
    std::vector<Placement> out(sweeps);
    for (std::size_t s = 0; s < sweeps; ++s)
        out[s] = {x(Eigen::Index(3 * s)), x(Eigen::Index(3 * s + 1)), x(Eigen::Index(3 * s + 2))};
    return out;
}

PitchProfile toConfigProfile(const Problem &pb, const Profile &p, int cam, const Mat &cov,
                             int col_offset, double dh, double rms_mm, int points, int outliers)
{
    PitchProfile out;
    out.form = PitchProfile::Form::AngleCorrection;
    out.degree = p.degree;
    out.centre_rad = pb.centre[std::size_t(cam)];
    out.scale_rad = pb.scale[std::size_t(cam)];
    const Vec &c = p.coef[std::size_t(cam)];
    out.coefficients.assign(c.data(), c.data() + c.size());
    out.std_errors.resize(out.coefficients.size(), 0.0);
    if (cov.rows() >= col_offset + c.size())
        for (Eigen::Index j = 0; j < c.size(); ++j)
            out.std_errors[std::size_t(j)] = std::sqrt(std::max(0.0, cov(col_offset + j, col_offset + j)));
    out.min_alpha_rad = pb.q_min[std::size_t(cam)];
    out.max_alpha_rad = pb.q_max[std::size_t(cam)];
    out.height_offset_mm = dh;
    out.rms_residual_mm = rms_mm;
    out.points = points;
    out.outliers = outliers;
    return out;
}

// The paper's form for one camera: D = P(alpha) from the camera foot, weighted so that the fit
// minimises relative distance error. Fitted on the associations of the angle-correction fit.
struct PolyFit {
    PitchProfile profile;
    bool ok = false;
};

PolyFit fitPolynomialForm(const std::vector<double> &alpha, const std::vector<double> &dist,
                          const std::vector<char> &use, int degree)
{
    PolyFit out;
    std::vector<std::size_t> rows;
    double amin = 1e9, amax = -1e9;
    for (std::size_t i = 0; i < alpha.size(); ++i)
        if (use[i]) {
            rows.push_back(i);
            amin = std::min(amin, alpha[i]);
            amax = std::max(amax, alpha[i]);
        }
    const int per = degree + 1;
    if (int(rows.size()) <= per + 1 || amax - amin < 1e-6)
        return out;
    const double centre = 0.5 * (amin + amax), scale = std::max(0.5 * (amax - amin), 1e-3);
    Mat A(Eigen::Index(rows.size()), per);
    Vec y(Eigen::Index(rows.size()));
    for (std::size_t r = 0; r < rows.size(); ++r) {
        const double t = (alpha[rows[r]] - centre) / scale;
        const double w = 1.0 / dist[rows[r]];
        double tp = 1.0;
        for (int j = 0; j < per; ++j) {
            A(Eigen::Index(r), j) = w * tp;
            tp *= t;
        }
        y(Eigen::Index(r)) = 1.0; // w * dist
    }
    Eigen::ColPivHouseholderQR<Mat> qr(A);
    if (qr.rank() < per)
        return out;
    const Vec x = qr.solve(y);
    const Vec res = y - A * x;
    const double s2 = res.squaredNorm() / std::max(1.0, double(rows.size()) - per);
    Mat R = qr.matrixR().topLeftCorner(per, per).triangularView<Eigen::Upper>();
    Mat Rinv = R.triangularView<Eigen::Upper>().solve(Mat::Identity(per, per));
    Mat cov = s2 * (qr.colsPermutation() * (Rinv * Rinv.transpose()) * qr.colsPermutation().transpose());
    out.profile.form = PitchProfile::Form::Polynomial;
    out.profile.degree = degree;
    out.profile.centre_rad = centre;
    out.profile.scale_rad = scale;
    out.profile.coefficients.assign(x.data(), x.data() + x.size());
    for (int j = 0; j < per; ++j)
        out.profile.std_errors.push_back(std::sqrt(std::max(0.0, cov(j, j))));
    out.profile.min_alpha_rad = amin;
    out.profile.max_alpha_rad = amax;
    out.ok = true;
    return out;
}

} // namespace

std::size_t SweepMeasurement::points() const
{
    std::size_t n = 0;
    for (const SweepFrame &f : frames)
        n += f.v_px.size();
    return n;
}

Result<SweepMeasurement> measurePitchSweep(const ImageSet &set, const SweepLenses &lenses,
                                           const HeadGeometry &nominal,
                                           const std::function<void(int, int)> &progress)
{
    SweepMeasurement m;
    m.set_dir = set.dir;
    std::vector<int> indices;
    for (std::size_t i = 0; i < set.frames.size(); ++i)
        if (set.frames[i].purpose == Purpose::PitchSweep)
            indices.push_back(int(i));
    if (indices.empty())
        return makeError(set.dir + ": no pitch-sweep frames");
    bool have_placement = false;
    for (int idx : indices) {
        const FrameInfo &f = set.frames[std::size_t(idx)];
        if (f.placement) {
            if (have_placement &&
                (std::abs(f.placement->placement.x_mm - m.nominal_placement.x_mm) > 1e-6 ||
                 std::abs(f.placement->placement.y_mm - m.nominal_placement.y_mm) > 1e-6 ||
                 std::abs(f.placement->placement.heading_rad - m.nominal_placement.heading_rad) > 1e-9))
                return makeError(set.dir + ": " + f.file +
                                 " records another placement than the sweep's first frame; one "
                                 "pitch sweep is taken at one placement");
            m.nominal_placement = f.placement->placement;
            have_placement = true;
        }
    }
    if (!have_placement)
        return makeError(set.dir + ": the pitch-sweep frames record no placement; the fit needs "
                                   "the spot the robot was put down at");

    int done = 0;
    for (int idx : indices) {
        const FrameInfo &info = set.frames[std::size_t(idx)];
        auto image = set.loadBgr(info);
        if (!image)
            return image.error();
        const CameraModel &lens = lenses.lens(info.camera);
        const Intrinsics &in = lens.intrinsics();
        if (in.width != info.width || in.height != info.height)
            return makeError(set.dir + ": " + info.file + " is " + std::to_string(info.width) + "x" +
                             std::to_string(info.height) + " but the camera model is " +
                             std::to_string(in.width) + "x" + std::to_string(in.height));
        const CameraView view(lens, robotFromCamera(nominal, info.camera, info.head));
        LineScanOptions opt;
        opt.width_tolerance = 3.5;
        // The SPL line width, only as a loose expectation (a factor 3.5 either way is accepted).
        opt.expected_width_px = lineWidthOnColumn(view, in.u0, kSplLineWidthMm);
        SweepFrame sf;
        sf.frame = idx;
        sf.camera = info.camera;
        sf.reading = info.head;
        sf.camera_height_mm = info.camera_height_mm;
        sf.foot_robot_mm = view.robotFromCamera().translation().head<2>();
        // The distorted image's centre column u0 is the ideal centre column: the radial models
        // move a pixel along its radius, so u = u0 stays u0.
        for (const LineCrossingPx &c : scanColumnForLines(*image, in.u0, opt)) {
            auto angle = pixelAngleBelowAxisRad(lens, {in.u0, c.v_px});
            if (!angle)
                continue;
            sf.v_px.push_back(c.v_px);
            sf.pixel_angle_rad.push_back(*angle);
        }
        if (sf.v_px.empty())
            ++m.frames_without_lines;
        else
            m.frames.push_back(std::move(sf));
        if (progress)
            progress(++done, int(indices.size()));
    }
    if (m.frames_without_lines > 0)
        m.warnings.push_back(std::to_string(m.frames_without_lines) + " of " +
                             std::to_string(indices.size()) +
                             " pitch-sweep frames show no field line on the centre column");
    return m;
}

Result<ExtrinsicFit> fitExtrinsic(const std::vector<SweepMeasurement> &sweeps,
                                  const FieldModel &field, const HeadGeometry &nominal,
                                  const ExtrinsicOptions &options)
{
    if (sweeps.empty())
        return makeError("extrinsic fit: no pitch sweep given");
    if (options.max_degree < 0 || options.max_degree > 8)
        return makeError("extrinsic fit: max degree " + std::to_string(options.max_degree) +
                         " is outside 0..8");
    if (options.degree && (*options.degree < 0 || *options.degree > 8))
        return makeError("extrinsic fit: degree " + std::to_string(*options.degree) +
                         " is outside 0..8");

    Problem pb;
    pb.sweeps = &sweeps;
    pb.field = &field;
    pb.nominal = &nominal;
    pb.q_min = {1e9, 1e9};
    pb.q_max = {-1e9, -1e9};
    for (std::size_t s = 0; s < sweeps.size(); ++s) {
        for (std::size_t f = 0; f < sweeps[s].frames.size(); ++f) {
            const SweepFrame &fr = sweeps[s].frames[f];
            const int c = camIndex(fr.camera);
            pb.present[std::size_t(c)] = true;
            pb.q_min[std::size_t(c)] = std::min(pb.q_min[std::size_t(c)], fr.reading.pitch_rad);
            pb.q_max[std::size_t(c)] = std::max(pb.q_max[std::size_t(c)], fr.reading.pitch_rad);
            constexpr double kStep = 1e-4;
            const HeadAngles up{fr.reading.yaw_rad, fr.reading.pitch_rad + kStep};
            const HeadAngles down{fr.reading.yaw_rad, fr.reading.pitch_rad - kStep};
            const Eigen::Vector3d cu = robotFromCamera(nominal, fr.camera, up).translation();
            const Eigen::Vector3d cd = robotFromCamera(nominal, fr.camera, down).translation();
            const Eigen::Vector2d view_dir(std::cos(fr.reading.yaw_rad), std::sin(fr.reading.yaw_rad));
            const double dz = (cu.z() - cd.z()) / (2 * kStep);
            const double dx = (cu - cd).head<2>().dot(view_dir) / (2 * kStep);
            for (std::size_t k = 0; k < fr.v_px.size(); ++k)
                pb.obs.push_back({int(s), int(f), fr.camera, fr.reading.pitch_rad,
                                  fr.reading.pitch_rad + nominal.mount(fr.camera).tilt_rad +
                                      fr.pixel_angle_rad[k],
                                  fr.camera_height_mm, dz, dx});
        }
    }
    const int max_degree = options.degree ? *options.degree : options.max_degree;
    const int cams = int(pb.present[0]) + int(pb.present[1]);
    const std::size_t min_points = std::size_t(cams * (max_degree + 1) + 3 * sweeps.size() + 1 + 6);
    if (pb.obs.size() < min_points)
        return makeError("extrinsic fit: " + std::to_string(pb.obs.size()) +
                         " line points found, at least " + std::to_string(min_points) +
                         " needed for degree " + std::to_string(max_degree) +
                         " (too few frames show field lines on the centre column)");
    ExtrinsicFit fit;
    for (int c = 0; c < 2; ++c) {
        if (!pb.present[std::size_t(c)])
            continue;
        const double span = pb.q_max[std::size_t(c)] - pb.q_min[std::size_t(c)];
        const std::string cam = c == 1 ? "top" : "bottom";
        if (span < degToRad(3.0))
            return makeError("extrinsic fit: the " + cam + " camera's head pitch spans only " +
                             fmt(radToDeg(span), 2) +
                             " degrees; a profile needs a sweep over a range of angles");
        pb.centre[std::size_t(c)] = 0.5 * (pb.q_min[std::size_t(c)] + pb.q_max[std::size_t(c)]);
        pb.scale[std::size_t(c)] = 0.5 * span;
    }
    for (const SweepMeasurement &s : sweeps)
        for (const std::string &w : s.warnings)
            fit.warnings.push_back(s.set_dir + ": " + w);

    const std::size_t S = sweeps.size();
    CrossingCache cache;
    const int search_degree = std::min(max_degree, 3);

    // 1. Coarse grid per sweep: placement candidates scored by the best constant bias.
    std::vector<Placement> best_grid(S);
    std::vector<std::pair<double, Placement>> ranked; // first sweep's grid, for multi-start
    for (std::size_t s = 0; s < S; ++s) {
        const Placement nom = sweeps[s].nominal_placement;
        double best = std::numeric_limits<double>::infinity();
        std::vector<Placement> trial(S);
        for (std::size_t o = 0; o < S; ++o)
            trial[o] = sweeps[o].nominal_placement;
        const int nxy = 4, nth = 4;
        for (int ix = -nxy; ix <= nxy; ++ix)
            for (int iy = -nxy; iy <= nxy; ++iy)
                for (int it = -nth; it <= nth; ++it) {
                    trial[s] = {nom.x_mm + options.search_xy_mm * ix / nxy,
                                nom.y_mm + options.search_xy_mm * iy / nxy,
                                nom.heading_rad + options.search_heading_rad * it / nth};
                    fillCrossings(pb, trial, cache);
                    // Only this sweep's observations matter for its grid.
                    const Profile b = biasScan(pb, cache, 0.0, degToRad(1.5));
                    double cost = 0.0;
                    for (const Obs &obs : pb.obs) {
                        if (obs.sweep != int(s))
                            continue;
                        const Assoc a = associate(pb, cache, obs, 0.0,
                                                  obs.a0 + evalProfile(pb, b, camIndex(obs.camera), obs.q));
                        const double tau = degToRad(1.5);
                        cost += a.k < 0 ? tau * tau : std::min(a.r * a.r, tau * tau);
                    }
                    if (cost < best) {
                        best = cost;
                        best_grid[s] = trial[s];
                    }
                    if (s == 0)
                        ranked.push_back({cost, trial[s]});
                }
    }
    // Heading and lateral offset can trade against each other; several starts guard against the
    // simplex settling in the wrong basin. Distinct starts: at least one grid step apart.
    std::sort(ranked.begin(), ranked.end(),
              [](const auto &a, const auto &b) { return a.first < b.first; });
    std::vector<Placement> starts;
    for (const auto &[c, pl] : ranked) {
        bool distinct = true;
        for (const Placement &o : starts)
            distinct = distinct && (std::hypot(pl.x_mm - o.x_mm, pl.y_mm - o.y_mm) > 0.3 * options.search_xy_mm ||
                                    std::abs(pl.heading_rad - o.heading_rad) > 0.3 * options.search_heading_rad);
        if (distinct)
            starts.push_back(pl);
        if (starts.size() >= (S == 1 ? 4u : 1u))
            break;
    }

    // 2. Simplex refinement of all placements and the height offset, profile solved inside.
    const Eigen::Index np = Eigen::Index(3 * S + 1);
    Vec x0(np), step(np), tol(np);
    for (std::size_t s = 0; s < S; ++s) {
        x0.segment(Eigen::Index(3 * s), 3) << best_grid[s].x_mm, best_grid[s].y_mm,
            best_grid[s].heading_rad;
        step.segment(Eigen::Index(3 * s), 3) << 0.25 * options.search_xy_mm / 4,
            0.25 * options.search_xy_mm / 4, 0.5 * options.search_heading_rad / 4;
        tol.segment(Eigen::Index(3 * s), 3) << 0.5, 0.5, degToRad(0.01);
    }
    x0(np - 1) = 0.0;
    step(np - 1) = 8.0;
    tol(np - 1) = 0.2;
    auto cost = [&](const Vec &x) {
        fillCrossings(pb, placementsOf(x, S), cache);
        const double dh = x(np - 1);
        if (std::abs(dh) > 60.0)
            return 1e12;
        const Profile start = biasScan(pb, cache, dh, degToRad(1.5));
        return solveInner(pb, cache, dh, search_degree, start).cost;
    };
    int evals = 0;
    bool converged = false;
    Vec x = x0;
    double best_cost = std::numeric_limits<double>::infinity();
    for (const Placement &start : starts) {
        Vec xs = x0;
        xs.segment(0, 3) << start.x_mm, start.y_mm, start.heading_rad;
        int e = 0;
        bool conv = false;
        Vec xr = nelderMead(cost, xs, step, 700, tol, e, conv);
        evals += e;
        const double c = cost(xr);
        if (c < best_cost) {
            best_cost = c;
            x = xr;
            converged = conv;
        }
    }
    // A restart from the optimum guards against a simplex that collapsed early.
    int evals2 = 0;
    bool converged2 = false;
    x = nelderMead(cost, x, 0.25 * step, 500, tol, evals2, converged2);
    evals += evals2;
    const std::vector<Placement> placements = placementsOf(x, S);
    const double dh = x(np - 1);
    fillCrossings(pb, placements, cache);
    for (std::size_t s = 0; s < S; ++s) {
        const Placement &n = sweeps[s].nominal_placement;
        const double moved = std::hypot(placements[s].x_mm - n.x_mm, placements[s].y_mm - n.y_mm);
        if (moved > 0.98 * std::sqrt(2.0) * options.search_xy_mm ||
            std::abs(placements[s].heading_rad - n.heading_rad) > 0.98 * options.search_heading_rad)
            fit.warnings.push_back(sweeps[s].set_dir +
                                   ": the refined placement is at the edge of the search region; "
                                   "was the robot put down where the set says?");
    }

    // 3. Cross-validation of degree and form on held-out frames, placement fixed.
    const Profile start = biasScan(pb, cache, dh, degToRad(1.5));
    const InnerResult base = solveInner(pb, cache, dh, search_degree, start);
    const int folds = std::max(2, options.folds);
    std::vector<int> fold_of(pb.obs.size());
    {
        // Folds by frame so that a held-out frame's lines are all held out together.
        std::map<std::pair<int, int>, int> frame_id;
        for (std::size_t i = 0; i < pb.obs.size(); ++i) {
            auto key = std::make_pair(pb.obs[i].sweep, pb.obs[i].frame);
            auto it = frame_id.find(key);
            if (it == frame_id.end())
                it = frame_id.emplace(key, int(frame_id.size())).first;
            fold_of[i] = it->second % folds;
        }
    }
    auto relErr = [](double pred, double truth) { return 100.0 * std::abs(pred - truth) / truth; };
    auto trueDist = [&](std::size_t i, const Assoc &a) {
        const Obs &o = pb.obs[i];
        return cache.per_sweep[std::size_t(o.sweep)][std::size_t(o.frame)][std::size_t(a.k)].distance_mm;
    };
    const int lo_deg = options.degree ? *options.degree : 0;
    const int hi_deg = options.degree ? *options.degree : options.max_degree;
    const bool try_angle = !options.form || *options.form == PitchProfile::Form::AngleCorrection;
    const bool try_poly = !options.form || *options.form == PitchProfile::Form::Polynomial;
    for (int form = 0; form < 2; ++form) {
        if ((form == 0 && !try_angle) || (form == 1 && !try_poly))
            continue;
        for (int d = lo_deg; d <= hi_deg; ++d) {
            std::vector<double> errs;
            bool feasible = true;
            for (int k = 0; k < folds && feasible; ++k) {
                std::vector<char> hold(pb.obs.size());
                for (std::size_t i = 0; i < pb.obs.size(); ++i)
                    hold[i] = fold_of[i] == k;
                if (form == 0) {
                    const InnerResult r = solveInner(pb, cache, dh, d, base.profile, &hold);
                    if (!r.profile.valid || r.profile.degree != d) {
                        feasible = false;
                        break;
                    }
                    for (std::size_t i = 0; i < pb.obs.size(); ++i) {
                        if (!hold[i] || !base.inlier[i])
                            continue;
                        const Obs &o = pb.obs[i];
                        const double dep = o.a0 + evalProfile(pb, r.profile, camIndex(o.camera), o.q);
                        if (dep <= 0.0)
                            continue;
                        errs.push_back(relErr((o.h + dh) / std::tan(dep), trueDist(i, base.assoc[i])));
                    }
                } else {
                    for (int c = 0; c < 2 && feasible; ++c) {
                        if (!pb.present[std::size_t(c)])
                            continue;
                        std::vector<double> alpha, dist;
                        std::vector<char> use, test;
                        for (std::size_t i = 0; i < pb.obs.size(); ++i) {
                            if (camIndex(pb.obs[i].camera) != c || !base.inlier[i])
                                continue;
                            alpha.push_back(pb.obs[i].a0);
                            dist.push_back(trueDist(i, base.assoc[i]));
                            use.push_back(!hold[i]);
                            test.push_back(hold[i]);
                        }
                        const PolyFit pf = fitPolynomialForm(alpha, dist, use, d);
                        if (!pf.ok) {
                            feasible = false;
                            break;
                        }
                        for (std::size_t i = 0; i < alpha.size(); ++i)
                            if (test[i])
                                errs.push_back(relErr(evaluateProfilePolynomial(pf.profile, alpha[i]), dist[i]));
                    }
                }
            }
            if (!feasible || errs.empty())
                continue;
            ProfileCandidate cand;
            cand.form = form == 0 ? PitchProfile::Form::AngleCorrection : PitchProfile::Form::Polynomial;
            cand.degree = d;
            cand.cv_mean_pct = std::accumulate(errs.begin(), errs.end(), 0.0) / double(errs.size());
            cand.cv_max_pct = *std::max_element(errs.begin(), errs.end());
            fit.candidates.push_back(cand);
        }
    }
    if (fit.candidates.empty())
        return makeError("extrinsic fit: no profile degree could be fitted; too few associated line "
                         "points (" + std::to_string(base.inliers) + ")");
    // Per form, the lowest degree whose held-out error is within 10 % of the form's best: higher
    // degrees that win by less mostly fit the noise and swing at the ends of the swept range.
    std::map<int, ProfileCandidate> best_of_form;
    for (int f = 0; f < 2; ++f) {
        double best = std::numeric_limits<double>::infinity();
        for (const ProfileCandidate &c : fit.candidates)
            if (int(c.form) == f)
                best = std::min(best, c.cv_mean_pct);
        for (const ProfileCandidate &c : fit.candidates)
            if (int(c.form) == f && c.cv_mean_pct <= 1.10 * best) {
                best_of_form[f] = c;
                break; // candidates are in increasing degree
            }
    }
    ProfileCandidate chosen = best_of_form.begin()->second;
    for (const auto &[f, c] : best_of_form)
        if (c.cv_mean_pct < chosen.cv_mean_pct)
            chosen = c;
    fit.form = chosen.form;
    fit.degree = chosen.degree;

    // 4. Final fits of both forms at their best degrees.
    const int angle_degree = best_of_form.count(int(PitchProfile::Form::AngleCorrection))
                                 ? best_of_form[int(PitchProfile::Form::AngleCorrection)].degree
                                 : search_degree;
    const InnerResult fin = solveInner(pb, cache, dh, angle_degree, base.profile, nullptr, true);
    if (!fin.profile.valid || fin.profile.degree != angle_degree)
        return makeError("extrinsic fit: the final profile fit failed (too few inliers: " +
                         std::to_string(fin.inliers) + ")");
    fit.condition_number = fin.condition;
    if (!(fin.condition < 1e8))
        return makeError("extrinsic fit: the system is ill-conditioned (condition number " +
                         fmt(fin.condition, 1) + "); sweep over a wider pitch range");
    fit.placements = placements;
    fit.height_offset_mm = dh;

    // Residuals and statistics of the angle-correction fit.
    double ss_mm = 0.0, ss_rad = 0.0;
    std::array<int, 2> pts{0, 0}, outl{0, 0};
    std::map<std::string, int> found;
    for (std::size_t i = 0; i < pb.obs.size(); ++i) {
        const Obs &o = pb.obs[i];
        const Assoc &a = fin.assoc[i];
        const int c = camIndex(o.camera);
        SweepResidual r;
        r.set = o.sweep;
        r.frame = sweeps[std::size_t(o.sweep)].frames[std::size_t(o.frame)].frame;
        r.camera = o.camera;
        r.reading_pitch_rad = o.q;
        r.alpha_rad = o.a0;
        r.outlier = !fin.inlier[i] || a.k < 0;
        if (a.k >= 0) {
            r.true_distance_mm = trueDist(i, a);
            r.element = *cache.per_sweep[std::size_t(o.sweep)][std::size_t(o.frame)][std::size_t(a.k)].element;
        }
        const double dep = o.a0 + evalProfile(pb, fin.profile, c, o.q);
        r.fitted_distance_mm = dep > 0 ? (o.h + dh) / std::tan(dep) : 0.0;
        r.raw_distance_mm = o.a0 > 0 ? o.h / std::tan(o.a0) : 0.0;
        if (!r.outlier) {
            ss_mm += (r.fitted_distance_mm - r.true_distance_mm) * (r.fitted_distance_mm - r.true_distance_mm);
            ss_rad += a.r * a.r;
            pts[std::size_t(c)]++;
            found[r.element]++;
        } else {
            outl[std::size_t(c)]++;
        }
        fit.residuals.push_back(r);
    }
    fit.points = pts[0] + pts[1];
    fit.outliers = outl[0] + outl[1];
    if (fit.points < int(min_points))
        return makeError("extrinsic fit: only " + std::to_string(fit.points) +
                         " line points could be associated with field lines (" +
                         std::to_string(fit.outliers) + " rejected); is the placement right?");
    fit.rms_residual_mm = std::sqrt(ss_mm / fit.points);
    fit.rms_residual_rad = std::sqrt(ss_rad / fit.points);

    // Lines the model predicts in view but the detector never found.
    {
        std::map<std::string, int> predicted;
        for (std::size_t s = 0; s < S; ++s)
            for (std::size_t f = 0; f < sweeps[s].frames.size(); ++f) {
                const SweepFrame &fr = sweeps[s].frames[f];
                const int c = camIndex(fr.camera);
                const double axis = fr.reading.pitch_rad + nominal.mount(fr.camera).tilt_rad +
                                    evalProfile(pb, fin.profile, c, fr.reading.pitch_rad);
                for (const Crossing &cr : cache.per_sweep[s][f]) {
                    const double beta = std::atan2(fr.camera_height_mm + dh, cr.distance_mm);
                    // Inside the middle 80 % of a 43.7-degree vertical field of view.
                    if (std::abs(beta - axis) < degToRad(17.0))
                        predicted[*cr.element]++;
                }
            }
        for (const auto &[name, n] : predicted)
            if (n >= 4 && found[name] * 5 < n)
                fit.warnings.push_back("line '" + name + "' should be on the centre column in " +
                                       std::to_string(n) + " frames but was found in " +
                                       std::to_string(found[name]));
    }

    // Angle-correction profiles per camera.
    int col = 0;
    for (int c = 0; c < 2; ++c) {
        if (!pb.present[std::size_t(c)])
            continue;
        double ss = 0.0;
        for (const SweepResidual &r : fit.residuals)
            if (!r.outlier && camIndex(r.camera) == c)
                ss += (r.fitted_distance_mm - r.true_distance_mm) * (r.fitted_distance_mm - r.true_distance_mm);
        const PitchProfile p = toConfigProfile(pb, fin.profile, c, fin.covariance, col, dh,
                                               std::sqrt(ss / std::max(1, pts[std::size_t(c)])),
                                               pts[std::size_t(c)], outl[std::size_t(c)]);
        (c == 1 ? fit.top_angle : fit.bottom_angle) = p;
        col += fin.profile.degree + 1;
    }
    // Polynomial (paper) profiles per camera.
    const int poly_degree = best_of_form.count(int(PitchProfile::Form::Polynomial))
                                ? best_of_form[int(PitchProfile::Form::Polynomial)].degree
                                : -1;
    if (poly_degree >= 0) {
        for (int c = 0; c < 2; ++c) {
            if (!pb.present[std::size_t(c)])
                continue;
            std::vector<double> alpha, dist;
            std::vector<char> use;
            for (std::size_t i = 0; i < pb.obs.size(); ++i) {
                if (camIndex(pb.obs[i].camera) != c || !fin.inlier[i] || fin.assoc[i].k < 0)
                    continue;
                alpha.push_back(pb.obs[i].a0);
                dist.push_back(trueDist(i, fin.assoc[i]));
                use.push_back(1);
            }
            PolyFit pf = fitPolynomialForm(alpha, dist, use, poly_degree);
            if (!pf.ok)
                continue;
            double ss = 0.0;
            for (std::size_t i = 0; i < alpha.size(); ++i) {
                const double e = evaluateProfilePolynomial(pf.profile, alpha[i]) - dist[i];
                ss += e * e;
            }
            pf.profile.rms_residual_mm = std::sqrt(ss / double(std::max<std::size_t>(1, alpha.size())));
            pf.profile.points = int(alpha.size());
            pf.profile.outliers = outl[std::size_t(c)];
            (c == 1 ? fit.top_polynomial : fit.bottom_polynomial) = pf.profile;
        }
    }
    const bool angle_chosen = fit.form == PitchProfile::Form::AngleCorrection;
    fit.top = angle_chosen ? fit.top_angle : fit.top_polynomial;
    fit.bottom = angle_chosen ? fit.bottom_angle : fit.bottom_polynomial;
    if (!fit.top && !fit.bottom) {
        fit.form = PitchProfile::Form::AngleCorrection;
        fit.top = fit.top_angle;
        fit.bottom = fit.bottom_angle;
    }

    // Top/bottom offset from the sweep: where both cameras' readings overlap, the difference of
    // their corrections is the deviation from the nominal offset.
    if (fit.top_angle && fit.bottom_angle) {
        const double lo = std::max(pb.q_min[0], pb.q_min[1]);
        const double hi = std::min(pb.q_max[0], pb.q_max[1]);
        if (hi - lo >= degToRad(2.0)) {
            double sum = 0.0;
            int n = 0;
            for (double q = lo; q <= hi + 1e-12; q += (hi - lo) / 10.0, ++n)
                sum += evaluateProfilePolynomial(*fit.top_angle, q) -
                       evaluateProfilePolynomial(*fit.bottom_angle, q);
            const double nominal_offset = nominal.bottom.tilt_rad - nominal.top.tilt_rad;
            fit.offset_pitch_rad = nominal_offset - sum / n;
            fit.offset_pitch_std_rad = std::hypot(fit.top_angle->std_errors[0], fit.bottom_angle->std_errors[0]);
        }
    }

    std::ostringstream why;
    why << (converged && converged2 ? "placement search converged" : "placement search hit its evaluation limit")
        << " after " << evals << " evaluations; association "
        << (fin.stable ? "stable" : "still changing") << " after " << fin.iterations
        << " iterations; " << fit.candidates.size() << " form/degree candidates cross-validated over "
        << folds << " folds";
    fit.stop_reason = why.str();
    return fit;
}

std::vector<SweepAdvice> adviseSweepPlacements(const FieldModel &field, const HeadGeometry &nominal,
                                               const Intrinsics &camera, std::size_t count)
{
    std::vector<Placement> candidates;
    for (const FieldMark &m : field.marks())
        for (double h = -kPi; h < kPi; h += degToRad(15.0))
            candidates.push_back({m.centre.x(), m.centre.y(), h});
    const double hx = 0.5 * field.lengthMm(), hy = 0.5 * field.widthMm();
    for (double x = -hx + 500; x <= hx - 500 + 1e-9; x += 500)
        for (double y = -hy + 500; y <= hy - 500 + 1e-9; y += 500)
            for (double h = -kPi; h < kPi; h += degToRad(30.0))
                candidates.push_back({x, y, h});

    const CameraModel pinhole(camera);
    const HeadLimits limits;
    std::vector<SweepAdvice> out;
    for (const Placement &p : candidates) {
        SweepAdvice a;
        a.placement = p;
        double dmin = 1e18, dmax = 0;
        for (double yaw : {0.0, degToRad(-20.0), degToRad(20.0)})
            for (const LineCrossing &c : field.crossingsAlongBearing(p, yaw, 3500.0)) {
                if (c.distance_mm < 500.0 || c.incidence_rad < kMinIncidenceRad)
                    continue;
                ++a.crossings;
                dmin = std::min(dmin, c.distance_mm);
                dmax = std::max(dmax, c.distance_mm);
            }
        if (a.crossings == 0)
            continue;
        a.spread_mm = dmax - dmin;
        // Distinct distances over the range matter most: they separate profile from placement.
        a.score = a.crossings * (1.0 + a.spread_mm / 1000.0);
        // Pitch range that brings the nearest and farthest line to the image centre.
        for (CameraId cam : {CameraId::Bottom, CameraId::Top}) {
            double lo = limits.max_pitch_rad, hi = limits.min_pitch_rad;
            for (double d : {dmin, dmax}) {
                auto ang = aimCamera(nominal, pinhole, cam, {d, 0.0, 0.0},
                                     {camera.u0, camera.v0});
                if (!ang)
                    continue;
                lo = std::min(lo, ang->pitch_rad);
                hi = std::max(hi, ang->pitch_rad);
            }
            if (cam == CameraId::Bottom) {
                a.bottom_min_pitch_rad = lo;
                a.bottom_max_pitch_rad = hi;
            } else {
                a.top_min_pitch_rad = lo;
                a.top_max_pitch_rad = hi;
            }
        }
        out.push_back(a);
    }
    std::sort(out.begin(), out.end(), [](const SweepAdvice &a, const SweepAdvice &b) { return a.score > b.score; });
    if (out.size() > count)
        out.resize(count);
    return out;
}

} // namespace hm
