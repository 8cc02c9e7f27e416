#include "hm/core/radial_fit.h"

#include "hm/core/head_aiming.h"
#include "hm/core/parallel.h"

#include <Eigen/Dense>

#include <algorithm>
#include <cmath>
#include <map>
#include <numeric>
#include <sstream>

namespace hm {

namespace {

constexpr int kPinholeParams = 4;
// Per sweep: head yaw offset, head pitch offset, pitch scale, pitch curvature, camera roll, x, y,
// neck height, camera mount yaw, pitch cubic and quartic terms. The mount yaw differs from the head
// yaw offset once the head pitches (the axes no longer coincide); leaving it out biases u0 by many
// pixels. The servo's pitch error is a smooth function of the reading (gear backlash, gravity
// load: a slow wave over the range, not only a quadratic); a quartic follows it over a sweep's
// range, so that views at the same pitch share one error and their corners keep their
// information about the lens instead of being absorbed by free per-view corrections. Last, the
// camera's mount tilt: the pitch offset turns the camera about the neck, a tilted mount about its
// own centre, which stands 1-1.5 mm per degree elsewhere; without it the principal point took up
// the difference (random robot 40's top camera, exact observations, tilted 1.6 degrees off its
// nominal: v0 1.4 px and fy 0.5 px off).
constexpr int kSweepParams = 12;
constexpr int kViewParams = 2;  // yaw, pitch correction

// Priors on the per-sweep corrections: what a standing Nao plausibly has. They only keep weakly
// observed directions (the pitch scale against fy, the neck height against the placement) from
// wandering; the data decide wherever they can.
constexpr double kPriorOffsetRad = 0.2;      // head yaw / pitch offset (mount, servo, heading)
constexpr double kPriorPitchScale = 0.1;     // rad/rad
constexpr double kPriorPitchCurvature = 0.3; // rad/rad^2
constexpr double kPriorPitchHigher = 1.0;    // rad/rad^3, rad/rad^4
constexpr double kPriorRollRad = 0.05;
constexpr double kPriorPlacementMm = 300.0;
constexpr double kPriorNeckMm = 30.0;
constexpr double kPriorTiltRad = 0.0175; // a Nao's mount tolerance: about a degree

// Floor of the arm point noise: the scatter estimate of a short, clean arm can be tiny.
constexpr double kMinArmSigmaPx = 0.05;
constexpr double kMinCornerSigmaPx = 0.1;
// A junction's own standard error (two long lines intersected) is a few hundredths of a pixel and
// says nothing of another junction taken for it: until the misplaced landmarks are out, none counts
// for more than this, so that a few of them cannot bend the lens until every residual looks alike.
constexpr double kProvisionalLandmarkSigmaPx = 1.0;
// Length along a field arm used to build the arm's image line.
constexpr double kArmProbeMm = 250.0;
// A prediction that falls behind the camera or off the lens gets this residual (px); the step
// that produced it is then rejected by the cost test.
constexpr double kInvalidResidual = 1e3;

int distortionParams(DistortionModel m)
{
    return m == DistortionModel::Brown ? 3 : 6;
}

struct Problem {
    const std::vector<RadialObservation> *views = nullptr;
    RadialFitOptions options;
    int nk = 6;
    int sweeps = 0;
    std::vector<int> sweep_of;          // per view: index into sweeps
    std::vector<double> sweep_ref_pitch; // per sweep: pitch reading the servo profile centres on
    std::vector<std::array<std::vector<Eigen::Vector2d>, 2>> arms; // subsampled arm points
    std::vector<double> corner_sigma;
    std::vector<std::array<double, 2>> arm_sigma;
    /// Per arm point 1, or 0 once rejected as an outlier (a trace that left its line).
    std::vector<std::array<std::vector<double>, 2>> arm_weight;
    /// Per view and landmark: the standard error its residual is whitened by, and 1, or 0 once
    /// rejected as an outlier (another junction taken for it, or one the border cut).
    std::vector<std::vector<double>> landmark_sigma;
    std::vector<std::vector<double>> landmark_weight;
    std::vector<int> row_of; // first residual row of each view: corner, landmarks, arms
    std::vector<int> arm_row; // first arm row of each view, relative to row_of
    int view_rows = 0;       // rows of all views
    int rows = 0;            // plus priors

    int n() const { return kPinholeParams + nk + kSweepParams * sweeps + kViewParams * int(views->size()); }
    int sweepIndex(int s) const { return kPinholeParams + nk + kSweepParams * s; }
    int viewIndex(int v) const { return kPinholeParams + nk + kSweepParams * sweeps + kViewParams * v; }
    int priorCount() const { return kSweepParams * sweeps + kViewParams * int(views->size()); }
    /// Per distortion term its prior standard deviation (0: none), see lensPriorSigma.
    std::vector<double> lens_prior;
    int lensPriorRow() const { return view_rows + priorCount(); }
};

double priorSigma(const Problem &pb, int j)
{
    const int first_sweep = pb.sweepIndex(0);
    const int first_view = pb.viewIndex(0);
    if (j >= first_view)
        return pb.options.view_angle_prior_rad;
    switch ((j - first_sweep) % kSweepParams) {
    case 0:
    case 1:
        return kPriorOffsetRad;
    case 2:
        return kPriorPitchScale;
    case 3:
        return kPriorPitchCurvature;
    case 4:
        return kPriorRollRad;
    case 5:
    case 6:
        return kPriorPlacementMm;
    case 7:
        return kPriorNeckMm;
    case 9:
    case 10:
        return kPriorPitchHigher;
    case 11:
        return kPriorTiltRad;
    default:
        return kPriorRollRad;
    }
}

CameraModel modelFrom(const Problem &pb, const Eigen::VectorXd &p)
{
    Intrinsics in = pb.options.initial;
    in.fx = p[0];
    in.fy = p[1];
    in.u0 = p[2];
    in.v0 = p[3];
    Distortion d;
    if (pb.options.model == DistortionModel::Brown)
        d = Distortion::brown(p[4], p[5], p[6]);
    else
        d = Distortion::perAxis({p[4], p[5], p[6]}, {p[7], p[8], p[9]});
    return CameraModel(in, d);
}

// Ideal (pinhole) pixels of the corner and of a point along each arm for view v.
struct Prediction {
    bool ok = false;
    Eigen::Vector2d corner = Eigen::Vector2d::Zero();
    std::array<Eigen::Vector2d, 2> arm_point;
    std::vector<Eigen::Vector2d> landmarks; ///< NaN where behind the camera
};

Prediction predict(const Problem &pb, const Eigen::VectorXd &p, int v)
{
    const RadialObservation &o = (*pb.views)[std::size_t(v)];
    const int s = pb.sweep_of[std::size_t(v)];
    const double *sw = p.data() + pb.sweepIndex(s);
    const double *vw = p.data() + pb.viewIndex(v);
    const double dp = o.head.pitch_rad - pb.sweep_ref_pitch[std::size_t(s)];
    HeadAngles a;
    a.yaw_rad = o.head.yaw_rad + sw[0] + vw[0];
    a.pitch_rad = o.head.pitch_rad + sw[1] + sw[2] * dp + sw[3] * dp * dp +
                  sw[9] * dp * dp * dp + sw[10] * dp * dp * dp * dp + vw[1];
    HeadGeometry g = pb.options.geometry;
    g.neck_height_mm += sw[7];
    g.mount(o.camera).roll_rad += sw[4];
    g.mount(o.camera).yaw_rad += sw[8];
    g.mount(o.camera).tilt_rad += sw[11];
    Placement pl = o.nominal_placement;
    pl.x_mm += sw[5];
    pl.y_mm += sw[6];
    const Eigen::Isometry3d camera_from_robot = robotFromCamera(g, o.camera, a).inverse();
    auto ideal = [&](const Eigen::Vector2d &field_xy, Eigen::Vector2d &out) {
        const Eigen::Vector2d r = pl.toRobot(field_xy);
        const Eigen::Vector3d c = camera_from_robot * Eigen::Vector3d(r.x(), r.y(), 0.0);
        if (c.z() < 1.0)
            return false;
        out = Eigen::Vector2d(p[2] + p[0] * c.x() / c.z(), p[3] + p[1] * c.y() / c.z());
        return true;
    };
    Prediction pr;
    pr.ok = ideal(o.corner_field_mm, pr.corner);
    for (int k = 0; k < 2 && pr.ok; ++k)
        pr.ok = ideal(o.corner_field_mm + kArmProbeMm * o.arm_field_dir[std::size_t(k)],
                      pr.arm_point[std::size_t(k)]);
    for (const RadialLandmark &l : o.landmarks) {
        Eigen::Vector2d px;
        pr.landmarks.push_back(ideal(l.field_mm, px) ? px : Eigen::Vector2d(std::nan(""), std::nan("")));
    }
    return pr;
}

// Undistorted arm points of every view for a lens; NaN where undistortion fails.
using Undistorted = std::vector<std::array<std::vector<Eigen::Vector2d>, 2>>;

// CameraModel::undistort with Newton started at a nearby ideal pixel: the same pixel's solution
// under a slightly different lens (a finite-difference column, an LM trial step). It converges to
// the same root to the same tolerance in one or two steps instead of five or more, and keeps the
// same checks (valid radius, consistency); false where CameraModel::undistort would fail.
// single_step: one Newton step only, for a finite-difference column, where the lens differs from
// the start's by the difference step h: the start is within O(h) of the root, one step within
// O(h^2), far below what the difference quotient resolves.
bool undistortNear(const CameraModel &model, const Eigen::Vector2d &distorted_px,
                   const Eigen::Vector2d &start_ideal_px, Eigen::Vector2d &out,
                   bool single_step = false)
{
    constexpr int kNewtonIterations = 60;
    constexpr double kNewtonTolerance = 1e-13;
    constexpr double kMaxRadius = 4.0;
    const Intrinsics &in = model.intrinsics();
    const Distortion &d = model.distortion();
    const Eigen::Vector2d target((distorted_px.x() - in.u0) / in.fx,
                                 (distorted_px.y() - in.v0) / in.fy);
    const bool brown = d.model == DistortionModel::Brown;
    const std::array<double, 3> &kv = brown ? d.k_u : d.k_v;
    auto derivative = [&](const std::array<double, 3> &k, double r2) {
        return brown ? k[0] + 2.0 * k[1] * r2 + 3.0 * k[2] * r2 * r2
                     : k[0] + 2.0 * k[1] * r2 + 4.0 * k[2] * r2 * r2 * r2;
    };
    auto map = [&](const Eigen::Vector2d &q, Eigen::Matrix2d *jac) {
        const double r2 = q.squaredNorm();
        const double fu = d.factorU(r2);
        const double fv = d.factorV(r2);
        if (jac) {
            const double dfu = derivative(d.k_u, r2);
            const double dfv = derivative(kv, r2);
            *jac << 1.0 + fu + 2.0 * q.x() * q.x() * dfu, 2.0 * q.x() * q.y() * dfu,
                2.0 * q.x() * q.y() * dfv, 1.0 + fv + 2.0 * q.y() * q.y() * dfv;
        }
        return Eigen::Vector2d(q.x() * (1.0 + fu), q.y() * (1.0 + fv));
    };
    Eigen::Vector2d q((start_ideal_px.x() - in.u0) / in.fx, (start_ideal_px.y() - in.v0) / in.fy);
    bool converged = false;
    for (int it = 0; it < kNewtonIterations; ++it) {
        Eigen::Matrix2d jac;
        const Eigen::Vector2d value = map(q, &jac);
        const double det = jac.determinant();
        if (!(det > 0.0))
            break;
        const Eigen::Vector2d step = jac.inverse() * (value - target);
        q -= step;
        if (!std::isfinite(q.x()) || !std::isfinite(q.y()) || q.norm() > kMaxRadius)
            break;
        if (single_step) {
            if (q.norm() > model.validRadius())
                return false;
            out = Eigen::Vector2d(in.u0 + in.fx * q.x(), in.v0 + in.fy * q.y());
            return true;
        }
        if (step.norm() < kNewtonTolerance * (1.0 + q.norm())) {
            converged = true;
            break;
        }
    }
    if (!converged || q.norm() > model.validRadius())
        return false;
    if ((map(q, nullptr) - target).norm() * std::max(in.fx, in.fy) > 1e-7)
        return false;
    out = Eigen::Vector2d(in.u0 + in.fx * q.x(), in.v0 + in.fy * q.y());
    return true;
}

// With start (the same points undistorted under a nearby lens), Newton starts from there.
Undistorted undistortArms(const Problem &pb, const CameraModel &model,
                          const Undistorted *start = nullptr, bool single_step = false)
{
    const Eigen::Vector2d invalid(std::nan(""), std::nan(""));
    const bool none = model.distortion().model == DistortionModel::None;
    Undistorted u(pb.arms.size());
    for (std::size_t v = 0; v < pb.arms.size(); ++v) {
        for (int k = 0; k < 2; ++k) {
            const auto &pts = pb.arms[v][std::size_t(k)];
            auto &out = u[v][std::size_t(k)];
            out.reserve(pts.size());
            for (std::size_t j = 0; j < pts.size(); ++j) {
                const Eigen::Vector2d &m = pts[j];
                const Eigen::Vector2d *s0 = start && !none ? &(*start)[v][std::size_t(k)][j] : nullptr;
                if (s0 && std::isfinite(s0->x()) && std::isfinite(s0->y())) {
                    Eigen::Vector2d x;
                    if (undistortNear(model, m, *s0, x, single_step)) {
                        out.push_back(x);
                        continue;
                    }
                }
                auto x = model.undistort(m);
                out.push_back(x ? *x : invalid);
            }
        }
    }
    return u;
}

// Foot of an undistorted point on the ideal arm line through a and b, and the line's normal.
void footOnLine(const Eigen::Vector2d &x, const Eigen::Vector2d &a, const Eigen::Vector2d &b,
                Eigen::Vector2d &foot, Eigen::Vector2d &normal)
{
    const Eigen::Vector2d d = (b - a).normalized();
    normal = Eigen::Vector2d(-d.y(), d.x());
    foot = a + d * d.dot(x - a);
}

// Whitened residuals of view v into out (size: 2 + arm points).
void viewResiduals(const Problem &pb, const Eigen::VectorXd &p, const CameraModel &model,
                   const Undistorted &und, int v, double *out)
{
    const RadialObservation &o = (*pb.views)[std::size_t(v)];
    const Prediction pr = predict(pb, p, v);
    const int n_arm = int(pb.arms[std::size_t(v)][0].size() + pb.arms[std::size_t(v)][1].size());
    const int first_arm = pb.arm_row[std::size_t(v)];
    if (!pr.ok) {
        for (int i = 0; i < first_arm + n_arm; ++i)
            out[i] = kInvalidResidual;
        return;
    }
    const double sc = pb.corner_sigma[std::size_t(v)];
    const Eigen::Vector2d rc = o.corner_px - model.distort(pr.corner);
    out[0] = rc.x() / sc;
    out[1] = rc.y() / sc;
    int i = 2;
    for (std::size_t l = 0; l < o.landmarks.size(); ++l, i += 2) {
        const Eigen::Vector2d &ideal = pr.landmarks[l];
        if (!std::isfinite(ideal.x())) {
            out[i] = out[i + 1] = kInvalidResidual;
            continue;
        }
        const double w = pb.landmark_weight[std::size_t(v)][l] / pb.landmark_sigma[std::size_t(v)][l];
        const Eigen::Vector2d rl = o.landmarks[l].px - model.distort(ideal);
        out[i] = rl.x() * w;
        out[i + 1] = rl.y() * w;
    }
    for (int k = 0; k < 2; ++k) {
        const double sa = pb.arm_sigma[std::size_t(v)][std::size_t(k)];
        const auto &pts = pb.arms[std::size_t(v)][std::size_t(k)];
        // The ideal arm line (as footOnLine, once per arm).
        const Eigen::Vector2d &a = pr.corner;
        const Eigen::Vector2d d = (pr.arm_point[std::size_t(k)] - a).normalized();
        const Eigen::Vector2d normal(-d.y(), d.x());
        for (std::size_t j = 0; j < pts.size(); ++j, ++i) {
            const Eigen::Vector2d &x = und[std::size_t(v)][std::size_t(k)][j];
            if (!std::isfinite(x.x())) {
                out[i] = kInvalidResidual;
                continue;
            }
            const Eigen::Vector2d foot = a + d * d.dot(x - a);
            out[i] = pb.arm_weight[std::size_t(v)][std::size_t(k)][j] *
                     normal.dot(pts[j] - model.distort(foot)) / sa;
        }
    }
}

Eigen::VectorXd residuals(const Problem &pb, const Eigen::VectorXd &p, const CameraModel &model,
                          const Undistorted &und)
{
    Eigen::VectorXd r(pb.rows);
    for (int v = 0; v < int(pb.views->size()); ++v)
        viewResiduals(pb, p, model, und, v, r.data() + pb.row_of[std::size_t(v)]);
    const int first = pb.sweepIndex(0);
    for (int j = 0; j < pb.priorCount(); ++j)
        r[pb.view_rows + j] = p[first + j] / priorSigma(pb, first + j);
    for (int k = 0; k < pb.nk; ++k)
        r[pb.lensPriorRow() + k] =
            pb.lens_prior[std::size_t(k)] > 0.0 ? p[kPinholeParams + k] / pb.lens_prior[std::size_t(k)] : 0.0;
    return r;
}

struct Evaluation {
    CameraModel model;
    Undistorted und;
    Eigen::VectorXd r;
    double cost = 0.0;
};

Evaluation evaluate(const Problem &pb, const Eigen::VectorXd &p, const Undistorted *start = nullptr,
                    bool single_step = false)
{
    Evaluation e;
    e.model = modelFrom(pb, p);
    e.und = undistortArms(pb, e.model, start, single_step);
    e.r = residuals(pb, p, e.model, e.und);
    e.cost = e.r.squaredNorm();
    return e;
}

double stepFor(const Problem &pb, int j, double value)
{
    if (j < kPinholeParams)
        return 1e-4 * std::max(1.0, std::abs(value) * 1e-3);
    if (j < kPinholeParams + pb.nk)
        return 1e-7;
    const int first_view = pb.viewIndex(0);
    if (j >= first_view)
        return 1e-7;
    const int k = (j - pb.sweepIndex(0)) % kSweepParams;
    return (k >= 5 && k <= 7) ? 1e-3 : 1e-7;
}

// Jacobian of CameraModel::distort at an ideal pixel (px / px).
Eigen::Matrix2d distortJacobianPx(const CameraModel &model, const Eigen::Vector2d &ideal_px)
{
    const Intrinsics &in = model.intrinsics();
    const Distortion &dd = model.distortion();
    const double x = (ideal_px.x() - in.u0) / in.fx;
    const double y = (ideal_px.y() - in.v0) / in.fy;
    const double r2 = x * x + y * y;
    const bool brown = dd.model == DistortionModel::Brown;
    auto derivative = [&](const std::array<double, 3> &k) {
        if (dd.model == DistortionModel::None)
            return 0.0;
        return brown ? k[0] + 2.0 * k[1] * r2 + 3.0 * k[2] * r2 * r2
                     : k[0] + 2.0 * k[1] * r2 + 4.0 * k[2] * r2 * r2 * r2;
    };
    const double fu = dd.factorU(r2), fv = dd.factorV(r2);
    const double dfu = derivative(dd.k_u), dfv = derivative(brown ? dd.k_u : dd.k_v);
    Eigen::Matrix2d jac;
    jac << 1.0 + fu + 2.0 * x * x * dfu, 2.0 * x * y * dfu * in.fx / in.fy,
        2.0 * x * y * dfv * in.fy / in.fx, 1.0 + fv + 2.0 * y * y * dfv;
    return jac;
}

// Forward-difference Jacobian of the free columns, exploiting that sweep and view parameters only
// move their own views' rows. Stored by view: a view's rows depend only on the pinhole and lens
// columns, its sweep's columns and its own two corrections, so each view keeps a dense block of
// just those columns; the prior rows (one per sweep / view term, one per lens term) apart.
struct Jacobian {
    std::vector<std::vector<int>> cols;  // per view: its columns (indices into free), ascending
    std::vector<Eigen::MatrixXd> blocks; // per view: its rows x its columns
    Eigen::MatrixXd prior;               // the rows after the views' x free
};

int viewRowCount(const Problem &pb, int v)
{
    return (v + 1 < int(pb.views->size()) ? pb.row_of[std::size_t(v + 1)] : pb.view_rows) -
           pb.row_of[std::size_t(v)];
}

Jacobian jacobian(const Problem &pb, const Eigen::VectorXd &p, const Evaluation &at,
                  const std::vector<int> &free)
{
    const int views = int(pb.views->size());
    const int first_sweep = pb.sweepIndex(0);
    const int first_view = pb.viewIndex(0);
    Jacobian J;
    J.cols.resize(std::size_t(views));
    J.blocks.resize(std::size_t(views));
    J.prior = Eigen::MatrixXd::Zero(pb.rows - pb.view_rows, long(free.size()));
    // Column c's position in each view's block (-1: the column does not touch the view).
    std::vector<std::vector<int>> local(std::size_t(views), std::vector<int>(free.size(), -1));
    for (int v = 0; v < views; ++v) {
        for (std::size_t c = 0; c < free.size(); ++c) {
            const int j = free[c];
            const bool touches =
                j < first_sweep ||
                (j < first_view && (j - first_sweep) / kSweepParams == pb.sweep_of[std::size_t(v)]) ||
                (j >= first_view && (j - first_view) / kViewParams == v);
            if (touches) {
                local[std::size_t(v)][c] = int(J.cols[std::size_t(v)].size());
                J.cols[std::size_t(v)].push_back(int(c));
            }
        }
        J.blocks[std::size_t(v)].resize(viewRowCount(pb, v), long(J.cols[std::size_t(v)].size()));
    }
    std::vector<double> buf;
    for (std::size_t c = 0; c < free.size(); ++c) {
        const int j = free[c];
        const double h = stepFor(pb, j, p[j]);
        Eigen::VectorXd q = p;
        q[j] += h;
        if (j < first_sweep) {
            const Evaluation e = evaluate(pb, q, &at.und, true);
            for (int v = 0; v < views; ++v) {
                const int row = pb.row_of[std::size_t(v)];
                Eigen::MatrixXd &B = J.blocks[std::size_t(v)];
                B.col(local[std::size_t(v)][c]) = (e.r.segment(row, B.rows()) - at.r.segment(row, B.rows())) / h;
            }
            const long tail = pb.rows - pb.view_rows;
            J.prior.col(long(c)) = (e.r.tail(tail) - at.r.tail(tail)) / h;
            continue;
        }
        J.prior(j - first_sweep, long(c)) = 1.0 / priorSigma(pb, j);
    }
    // Sweep and view columns move a view's rows only through its prediction (the ideal corner,
    // arm probe points and landmarks; the lens and the undistorted arm points stay): per view the
    // residuals' derivatives with respect to the prediction, once, then per column the difference
    // quotient of the (cheap) prediction through them. Where a prediction fails or a landmark
    // leaves the camera, the residuals' own difference quotient as before.
    for (int v = 0; v < views; ++v) {
        const std::vector<int> &cols = J.cols[std::size_t(v)];
        if (std::none_of(cols.begin(), cols.end(), [&](int c) { return free[std::size_t(c)] >= first_sweep; }))
            continue;
        const RadialObservation &o = (*pb.views)[std::size_t(v)];
        const int row = pb.row_of[std::size_t(v)];
        const int len = viewRowCount(pb, v);
        const Prediction pr0 = predict(pb, p, v);
        const std::size_t nl = o.landmarks.size();
        // Per row: derivative by (corner, probe point of the row's arm) or (landmark), 1x4 / 2x2.
        Eigen::Matrix2d dcorner = Eigen::Matrix2d::Zero();
        std::vector<Eigen::Matrix2d> dland(nl, Eigen::Matrix2d::Zero());
        std::vector<Eigen::Matrix<double, 1, 4>> darm;
        if (pr0.ok) {
            dcorner = -distortJacobianPx(at.model, pr0.corner) / pb.corner_sigma[std::size_t(v)];
            for (std::size_t l = 0; l < nl; ++l)
                if (std::isfinite(pr0.landmarks[l].x()))
                    dland[l] = -distortJacobianPx(at.model, pr0.landmarks[l]) *
                               (pb.landmark_weight[std::size_t(v)][l] / pb.landmark_sigma[std::size_t(v)][l]);
            for (int k = 0; k < 2; ++k) {
                const double sa = pb.arm_sigma[std::size_t(v)][std::size_t(k)];
                const auto &pts = pb.arms[std::size_t(v)][std::size_t(k)];
                const Eigen::Vector2d &a = pr0.corner;
                const Eigen::Vector2d ba = pr0.arm_point[std::size_t(k)] - a;
                const double L = ba.norm();
                const Eigen::Vector2d d = ba / L;
                const Eigen::Vector2d n(-d.y(), d.x());
                const Eigen::Matrix2d P = Eigen::Matrix2d::Identity() - d * d.transpose();
                for (std::size_t jj = 0; jj < pts.size(); ++jj) {
                    Eigen::Matrix<double, 1, 4> g4 = Eigen::Matrix<double, 1, 4>::Zero();
                    const Eigen::Vector2d &x = at.und[std::size_t(v)][std::size_t(k)][jj];
                    const double w = pb.arm_weight[std::size_t(v)][std::size_t(k)][jj];
                    if (std::isfinite(x.x()) && w != 0.0) {
                        // r = w n.(m - D(f)) / sa, f = a + d t, t = d.(x - a), d = (b-a)/|b-a|.
                        const double t = d.dot(x - a);
                        const Eigen::Vector2d f = a + d * t;
                        const Eigen::Vector2d e = pts[jj] - at.model.distort(f);
                        const Eigen::Vector2d g = distortJacobianPx(at.model, f).transpose() * n;
                        const Eigen::Vector2d hv =
                            Eigen::Vector2d(e.y(), -e.x()) - t * g - g.dot(d) * (x - a);
                        const Eigen::RowVector2d db = hv.transpose() * P / L;
                        const Eigen::RowVector2d da = -g.transpose() * P - db;
                        g4 << da, db;
                        g4 *= w / sa;
                    }
                    darm.push_back(g4);
                }
            }
        }
        Eigen::MatrixXd &B = J.blocks[std::size_t(v)];
        for (std::size_t lc = 0; lc < cols.size(); ++lc) {
            const int c = cols[lc];
            const int j = free[std::size_t(c)];
            if (j < first_sweep)
                continue;
            const double h = stepFor(pb, j, p[j]);
            Eigen::VectorXd q = p;
            q[j] += h;
            const Prediction pr = predict(pb, q, v);
            bool smooth = pr0.ok && pr.ok;
            for (std::size_t l = 0; l < nl && smooth; ++l)
                smooth = std::isfinite(pr.landmarks[l].x()) == std::isfinite(pr0.landmarks[l].x());
            if (!smooth) {
                buf.assign(std::size_t(len), 0.0);
                viewResiduals(pb, q, at.model, at.und, v, buf.data());
                for (int i = 0; i < len; ++i)
                    B(i, long(lc)) = (buf[std::size_t(i)] - at.r[row + i]) / h;
                continue;
            }
            const Eigen::Vector2d dc = (pr.corner - pr0.corner) / h;
            B.block<2, 1>(0, long(lc)) = dcorner * dc;
            int i = 2;
            for (std::size_t l = 0; l < nl; ++l, i += 2)
                B.block<2, 1>(i, long(lc)) =
                    std::isfinite(pr0.landmarks[l].x())
                        ? Eigen::Vector2d(dland[l] * ((pr.landmarks[l] - pr0.landmarks[l]) / h))
                        : Eigen::Vector2d::Zero();
            std::size_t m = 0;
            for (int k = 0; k < 2; ++k) {
                Eigen::Matrix<double, 4, 1> d4;
                d4 << dc, (pr.arm_point[std::size_t(k)] - pr0.arm_point[std::size_t(k)]) / h;
                const std::size_t count = pb.arms[std::size_t(v)][std::size_t(k)].size();
                for (std::size_t jj = 0; jj < count; ++jj, ++i, ++m)
                    B(i, long(lc)) = (darm[m] * d4).value();
            }
        }
    }
    return J;
}

// J^T J (and J^T r) block by block: each view's block product lands on its columns; the prior
// rows have one or two non-zeros each.
Eigen::MatrixXd normalMatrix(const Problem &pb, const Jacobian &J, const Eigen::VectorXd *r = nullptr,
                             Eigen::VectorXd *g = nullptr)
{
    const long n = J.prior.cols();
    Eigen::MatrixXd A = Eigen::MatrixXd::Zero(n, n);
    if (r && g)
        *g = Eigen::VectorXd::Zero(n);
    Eigen::MatrixXd M;
    for (std::size_t v = 0; v < J.blocks.size(); ++v) {
        const Eigen::MatrixXd &B = J.blocks[v];
        const std::vector<int> &cols = J.cols[v];
        M.noalias() = B.transpose() * B;
        for (std::size_t a = 0; a < cols.size(); ++a)
            for (std::size_t b = 0; b < cols.size(); ++b)
                A(cols[a], cols[b]) += M(long(a), long(b));
        if (r && g) {
            const Eigen::VectorXd gv = B.transpose() * r->segment(pb.row_of[v], B.rows());
            for (std::size_t a = 0; a < cols.size(); ++a)
                (*g)[cols[a]] += gv[long(a)];
        }
    }
    std::vector<long> nz;
    for (long i = 0; i < J.prior.rows(); ++i) {
        nz.clear();
        for (long c = 0; c < n; ++c)
            if (J.prior(i, c) != 0.0)
                nz.push_back(c);
        for (long a : nz) {
            for (long b : nz)
                A(a, b) += J.prior(i, a) * J.prior(i, b);
            if (r && g)
                (*g)[a] += J.prior(i, a) * (*r)[pb.view_rows + i];
        }
    }
    return A;
}

// Covariance of the estimate from its spread over groups of views: the delete-one-group
// jackknife, linearised at the solution (the CR3 cluster-robust estimator). Leaving out group g
// moves the estimate by delta_g = (A - M_g)^-1 s_g, with M_g = B_g^T B_g and s_g = B_g^T r_g the
// group's information and score on its own columns U (the union of its views'); by Woodbury
// delta_g = A^-1 U (I - M_g S_g)^-1 s_g, S_g = U^T A^-1 U. Whatever the rows of one group share
// is in its delta_g; the textbook (J^T J)^-1 s^2 takes every row as an independent draw. The
// priors are not resampled: a view's head corrections keep their prior when its data are left
// out, so A - M_g stays positive definite. Empty when there are fewer than `min_groups` groups
// (too few for the spread to say anything) or a step is not finite.
Eigen::MatrixXd groupJackknifeCovariance(const Problem &pb, const Jacobian &J, const Eigen::VectorXd &r,
                                         const Eigen::MatrixXd &A_inv,
                                         const std::vector<std::vector<int>> &groups, int min_groups)
{
    const long n = A_inv.rows();
    const int count = int(groups.size());
    if (count < std::max(2, min_groups))
        return {};
    Eigen::MatrixXd cov = Eigen::MatrixXd::Zero(n, n);
    for (const std::vector<int> &group : groups) {
        std::vector<int> cols; // the union of the group's columns, ascending
        for (int v : group)
            cols.insert(cols.end(), J.cols[std::size_t(v)].begin(), J.cols[std::size_t(v)].end());
        std::sort(cols.begin(), cols.end());
        cols.erase(std::unique(cols.begin(), cols.end()), cols.end());
        const long m = long(cols.size());
        Eigen::MatrixXd M = Eigen::MatrixXd::Zero(m, m);
        Eigen::VectorXd sg = Eigen::VectorXd::Zero(m);
        std::vector<long> at;
        for (int v : group) {
            const Eigen::MatrixXd &B = J.blocks[std::size_t(v)];
            const std::vector<int> &vc = J.cols[std::size_t(v)];
            at.resize(vc.size());
            for (std::size_t k = 0; k < vc.size(); ++k)
                at[k] = long(std::lower_bound(cols.begin(), cols.end(), vc[k]) - cols.begin());
            const Eigen::MatrixXd Mv = B.transpose() * B;
            const Eigen::VectorXd gv = B.transpose() * r.segment(pb.row_of[std::size_t(v)], B.rows());
            for (std::size_t a = 0; a < vc.size(); ++a) {
                sg[at[a]] += gv[long(a)];
                for (std::size_t b = 0; b < vc.size(); ++b)
                    M(at[a], at[b]) += Mv(long(a), long(b));
            }
        }
        Eigen::MatrixXd S(m, m), AU(n, m);
        for (long a = 0; a < m; ++a) {
            AU.col(a) = A_inv.col(cols[std::size_t(a)]);
            for (long b = 0; b < m; ++b)
                S(a, b) = A_inv(cols[std::size_t(a)], cols[std::size_t(b)]);
        }
        const Eigen::MatrixXd I_MS = Eigen::MatrixXd::Identity(m, m) - M * S;
        const Eigen::VectorXd delta = AU * I_MS.partialPivLu().solve(sg);
        if (!delta.allFinite())
            return {};
        cov.noalias() += delta * delta.transpose();
    }
    return cov * (double(count - 1) / double(count));
}

// Per view: everything its rows share -- its head-angle error (the corner and every arm point
// move together with it), the detector's error along one traced line (neighbouring points on a
// rendered edge are far from independent), a misfit local to that part of the image. Needs twice
// as many views as lens and pinhole terms.
Eigen::MatrixXd viewJackknifeCovariance(const Problem &pb, const Jacobian &J, const Eigen::VectorXd &r,
                                        const Eigen::MatrixXd &A_inv)
{
    std::vector<std::vector<int>> groups(J.blocks.size());
    for (std::size_t v = 0; v < groups.size(); ++v)
        groups[v] = {int(v)};
    return groupJackknifeCovariance(pb, J, r, A_inv, groups, 2 * (kPinholeParams + pb.nk));
}

// Per region of the image: views whose corner lands near each other share what one view's
// jackknife cannot see -- the detector's error for a corner drawn at that place, angle and blur,
// and what is left of the servo's error at that head pitch (a sweep's rows are pitches). The
// image is cut into cols x rows cells of the corner's pixel; needs min_cells occupied cells.
Eigen::MatrixXd regionJackknifeCovariance(const Problem &pb, const Jacobian &J, const Eigen::VectorXd &r,
                                          const Eigen::MatrixXd &A_inv, const Intrinsics &in,
                                          int cols, int rows, int min_cells)
{
    std::map<int, std::vector<int>> cells;
    for (int v = 0; v < int(pb.views->size()); ++v) {
        const Eigen::Vector2d &c = (*pb.views)[std::size_t(v)].corner_px;
        const int col = std::clamp(int(std::floor(c.x() * cols / std::max(1, in.width))), 0, cols - 1);
        const int row = std::clamp(int(std::floor(c.y() * rows / std::max(1, in.height))), 0, rows - 1);
        cells[row * cols + col].push_back(v);
    }
    std::vector<std::vector<int>> groups;
    for (auto &[cell, views] : cells)
        groups.push_back(std::move(views));
    return groupJackknifeCovariance(pb, J, r, A_inv, groups, min_cells);
}

// Per sweep, when there are several: what all views of one sweep share -- the robot's put-down
// error and servo as its pose terms leave them, the corner it swept, the noise draw -- and two
// sweeps of one robot do not. With two sweeps the spread is half their disagreement, one degree of
// freedom; it is one of the estimates the reported error takes the largest of.
Eigen::MatrixXd sweepJackknifeCovariance(const Problem &pb, const Jacobian &J, const Eigen::VectorXd &r,
                                         const Eigen::MatrixXd &A_inv)
{
    std::vector<std::vector<int>> groups(std::size_t(pb.sweeps));
    for (int v = 0; v < int(pb.views->size()); ++v)
        groups[std::size_t(pb.sweep_of[std::size_t(v)])].push_back(v);
    return groupJackknifeCovariance(pb, J, r, A_inv, groups, 2);
}

struct LmResult {
    int iterations = 0;
    std::string stop;
};

// Levenberg-Marquardt over the free parameters, Marquardt's diagonal scaling.
// hint: arm points undistorted under a nearby lens, to start Newton from (empty: none); on return
// the points undistorted at the final p.
LmResult levenbergMarquardt(const Problem &pb, Eigen::VectorXd &p, const std::vector<int> &free,
                            int max_iterations, Undistorted *hint = nullptr)
{
    LmResult res;
    Evaluation cur = evaluate(pb, p, hint && !hint->empty() ? hint : nullptr);
    double lambda = 1e-3;
    res.stop = "iteration limit";
    for (int it = 0; it < max_iterations; ++it) {
        res.iterations = it + 1;
        const Jacobian J = jacobian(pb, p, cur, free);
        Eigen::VectorXd g;
        const Eigen::MatrixXd A = normalMatrix(pb, J, &cur.r, &g);
        Eigen::VectorXd diag = A.diagonal().cwiseMax(1e-12);
        bool accepted = false;
        double decrease = 0.0;
        while (lambda < 1e12) {
            Eigen::MatrixXd Al = A;
            Al.diagonal() += lambda * diag;
            const Eigen::VectorXd delta = -Al.ldlt().solve(g);
            Eigen::VectorXd q = p;
            for (std::size_t c = 0; c < free.size(); ++c)
                q[free[c]] += delta[long(c)];
            Evaluation e = evaluate(pb, q, &cur.und);
            if (std::isfinite(e.cost) && e.cost < cur.cost) {
                decrease = (cur.cost - e.cost) / std::max(cur.cost, 1e-300);
                p = q;
                cur = std::move(e);
                lambda = std::max(1e-9, lambda / 3.0);
                accepted = true;
                break;
            }
            lambda *= 4.0;
        }
        if (!accepted) {
            res.stop = "no step lowers the cost (converged)";
            break;
        }
        if (decrease < 1e-12) {
            res.stop = "relative cost decrease below 1e-12";
            break;
        }
    }
    if (hint)
        *hint = std::move(cur.und);
    return res;
}

// The linear step of the alternation (eq. 1): with poses and pinhole fixed the distortion terms
// enter linearly; solved by column-pivoting QR on column-scaled rows.
void solveDistortionLinear(const Problem &pb, Eigen::VectorXd &p, const Undistorted *hint = nullptr)
{
    const CameraModel model = modelFrom(pb, p);
    const Undistorted und = undistortArms(pb, model, hint && !hint->empty() ? hint : nullptr);
    const bool brown = pb.options.model == DistortionModel::Brown;
    const double u0 = p[2], v0 = p[3], fx = p[0], fy = p[1];
    auto powers = [&](const Eigen::Vector2d &ideal) {
        const double x = (ideal.x() - u0) / fx;
        const double y = (ideal.y() - v0) / fy;
        const double r2 = x * x + y * y;
        return brown ? Eigen::Vector3d(r2, r2 * r2, r2 * r2 * r2)
                     : Eigen::Vector3d(r2, r2 * r2, r2 * r2 * r2 * r2);
    };
    std::vector<Eigen::VectorXd> rows;
    std::vector<double> rhs;
    for (int v = 0; v < int(pb.views->size()); ++v) {
        const RadialObservation &o = (*pb.views)[std::size_t(v)];
        const Prediction pr = predict(pb, p, v);
        if (!pr.ok)
            continue;
        const double sc = pb.corner_sigma[std::size_t(v)];
        const Eigen::Vector3d pw = powers(pr.corner);
        for (int axis = 0; axis < 2; ++axis) {
            Eigen::VectorXd row = Eigen::VectorXd::Zero(pb.nk);
            const double c = axis == 0 ? pr.corner.x() - u0 : pr.corner.y() - v0;
            const int off = (brown || axis == 0) ? 0 : 3;
            row.segment<3>(off) += c * pw / sc;
            rows.push_back(row);
            rhs.push_back((o.corner_px[axis] - pr.corner[axis]) / sc);
        }
        for (std::size_t l = 0; l < o.landmarks.size(); ++l) {
            const Eigen::Vector2d &ideal = pr.landmarks[l];
            if (!std::isfinite(ideal.x()) || pb.landmark_weight[std::size_t(v)][l] == 0.0)
                continue;
            const double sl = pb.landmark_sigma[std::size_t(v)][l];
            const Eigen::Vector3d pl = powers(ideal);
            for (int axis = 0; axis < 2; ++axis) {
                Eigen::VectorXd row = Eigen::VectorXd::Zero(pb.nk);
                const double c = axis == 0 ? ideal.x() - u0 : ideal.y() - v0;
                row.segment<3>((brown || axis == 0) ? 0 : 3) += c * pl / sl;
                rows.push_back(row);
                rhs.push_back((o.landmarks[l].px[axis] - ideal[axis]) / sl);
            }
        }
        for (int k = 0; k < 2; ++k) {
            const double sa = pb.arm_sigma[std::size_t(v)][std::size_t(k)];
            const auto &pts = pb.arms[std::size_t(v)][std::size_t(k)];
            for (std::size_t j = 0; j < pts.size(); ++j) {
                const Eigen::Vector2d &x = und[std::size_t(v)][std::size_t(k)][j];
                if (!std::isfinite(x.x()) || pb.arm_weight[std::size_t(v)][std::size_t(k)][j] == 0.0)
                    continue;
                Eigen::Vector2d foot, n;
                footOnLine(x, pr.corner, pr.arm_point[std::size_t(k)], foot, n);
                const Eigen::Vector3d pwf = powers(foot);
                Eigen::VectorXd row = Eigen::VectorXd::Zero(pb.nk);
                row.segment<3>(0) += n.x() * (foot.x() - u0) * pwf / sa;
                row.segment<3>(brown ? 0 : 3) += n.y() * (foot.y() - v0) * pwf / sa;
                rows.push_back(row);
                rhs.push_back(n.dot(pts[j] - foot) / sa);
            }
        }
    }
    for (int k = 0; k < pb.nk; ++k) {
        if (!(pb.lens_prior[std::size_t(k)] > 0.0))
            continue;
        Eigen::VectorXd row = Eigen::VectorXd::Zero(pb.nk);
        row[k] = 1.0 / pb.lens_prior[std::size_t(k)];
        rows.push_back(row);
        rhs.push_back(0.0);
    }
    if (rows.size() < std::size_t(pb.nk))
        return;
    Eigen::MatrixXd A(long(rows.size()), pb.nk);
    Eigen::VectorXd b(long(rows.size()));
    for (std::size_t i = 0; i < rows.size(); ++i) {
        A.row(long(i)) = rows[i].transpose();
        b[long(i)] = rhs[i];
    }
    const Eigen::VectorXd scale = A.colwise().norm().transpose().cwiseMax(1e-300);
    const Eigen::VectorXd k =
        (A * scale.cwiseInverse().asDiagonal()).colPivHouseholderQr().solve(b).cwiseQuotient(scale);
    p.segment(kPinholeParams, pb.nk) = k;
}

// Residual scatter of an arm's points about a cubic in the arm's own frame: the detector's noise
// across the line, free of the lens's smooth bending.
double armScatter(const std::vector<Eigen::Vector2d> &pts)
{
    if (pts.size() < 8)
        return 0.3;
    const Eigen::Vector2d o = pts.front();
    const Eigen::Vector2d d = (pts.back() - pts.front()).normalized();
    const Eigen::Vector2d n(-d.y(), d.x());
    const double len = std::max(1.0, (pts.back() - pts.front()).norm());
    Eigen::MatrixXd A(long(pts.size()), 4);
    Eigen::VectorXd b(long(pts.size()));
    for (std::size_t i = 0; i < pts.size(); ++i) {
        const double t = d.dot(pts[i] - o) / len;
        A.row(long(i)) << 1.0, t, t * t, t * t * t;
        b[long(i)] = n.dot(pts[i] - o);
    }
    const Eigen::VectorXd x = A.colPivHouseholderQr().solve(b);
    return std::sqrt((A * x - b).squaredNorm() / double(std::max<long>(1, long(pts.size()) - 4)));
}

struct Solution {
    Eigen::VectorXd p;
    RadialFit fit;
};

std::string num(double v)
{
    std::ostringstream s;
    s.precision(4);
    s << v;
    return s.str();
}

// Prior on the higher distortion terms, stated in the image: what each alone may move the image
// corner by (1 sigma). The r^2 term is free. Where the views reach the outer radii the data
// outweigh the prior by far; where they do not (the head's limits, a lost corner), it keeps the
// r^8 term from bending the extrapolated field by many pixels at the image corners, which a
// real lens does not do.
std::vector<double> lensPriorSigma(const RadialFitOptions &options)
{
    const Intrinsics &in = options.initial;
    const double cu = std::max(in.u0 + 0.5, in.width - 0.5 - in.u0);
    const double cv = std::max(in.v0 + 0.5, in.height - 0.5 - in.v0);
    const double r2 = (cu / in.fx) * (cu / in.fx) + (cv / in.fy) * (cv / in.fy);
    const double corner_px = std::hypot(cu, cv);
    const bool brown = options.model == DistortionModel::Brown;
    const std::array<double, 3> power{r2, r2 * r2, brown ? r2 * r2 * r2 : r2 * r2 * r2 * r2};
    const std::array<double, 3> px{0.0, options.lens_prior_r4_px, options.lens_prior_top_px};
    std::vector<double> sigma;
    for (int axis = 0; axis < (brown ? 1 : 2); ++axis)
        for (int k = 0; k < 3; ++k)
            sigma.push_back(px[std::size_t(k)] > 0.0 ? px[std::size_t(k)] / (corner_px * power[std::size_t(k)]) : 0.0);
    return sigma;
}

// The landmarks' standard errors: provisional (at least kProvisionalLandmarkSigmaPx) while the
// misplaced ones are sought, else the detector's (floored).
void setLandmarkSigmas(Problem &pb, bool provisional)
{
    for (std::size_t v = 0; v < pb.landmark_sigma.size(); ++v)
        for (std::size_t l = 0; l < pb.landmark_sigma[v].size(); ++l) {
            const double own = std::max(kMinCornerSigmaPx, (*pb.views)[v].landmarks[l].sigma_px);
            pb.landmark_sigma[v][l] = provisional ? std::max(own, kProvisionalLandmarkSigmaPx) : own;
        }
}

Result<Problem> makeProblem(const std::vector<RadialObservation> &views,
                            const RadialFitOptions &options)
{
    Problem pb;
    pb.views = &views;
    pb.options = options;
    pb.nk = distortionParams(options.model);
    if (options.initial.fx <= 0.0 || options.initial.fy <= 0.0)
        return makeError("intrinsic fit: the starting pinhole has no focal length");
    std::map<int, int> sweep_index;
    std::vector<std::vector<double>> sweep_pitches;
    for (const RadialObservation &o : views) {
        if (o.camera != options.camera)
            return makeError("intrinsic fit: view " + o.frame + " is from the " +
                             toString(o.camera) + " camera, the fit is for the " +
                             toString(options.camera) + " camera");
        auto it = sweep_index.find(o.sweep);
        if (it == sweep_index.end()) {
            it = sweep_index.emplace(o.sweep, int(sweep_index.size())).first;
            sweep_pitches.emplace_back();
        }
        pb.sweep_of.push_back(it->second);
        sweep_pitches[std::size_t(it->second)].push_back(o.head.pitch_rad);
    }
    pb.sweeps = int(sweep_index.size());
    for (auto &ps : sweep_pitches) {
        std::sort(ps.begin(), ps.end());
        pb.sweep_ref_pitch.push_back(ps[ps.size() / 2]);
    }
    int row = 0;
    for (const RadialObservation &o : views) {
        std::array<std::vector<Eigen::Vector2d>, 2> arms;
        std::array<double, 2> sig{0.3, 0.3};
        if (options.use_arms) {
            for (int k = 0; k < 2; ++k) {
                const auto &src = o.arm_px[std::size_t(k)];
                sig[std::size_t(k)] = std::max(kMinArmSigmaPx, armScatter(src));
                const std::size_t keep = std::min(src.size(), std::size_t(options.max_arm_points));
                for (std::size_t i = 0; i < keep; ++i)
                    arms[std::size_t(k)].push_back(
                        src[keep > 1 ? i * (src.size() - 1) / (keep - 1) : 0]);
            }
        }
        pb.row_of.push_back(row);
        pb.arm_row.push_back(2 + 2 * int(o.landmarks.size()));
        row += pb.arm_row.back() + int(arms[0].size() + arms[1].size());
        pb.arm_weight.push_back({std::vector<double>(arms[0].size(), 1.0),
                                 std::vector<double>(arms[1].size(), 1.0)});
        pb.arms.push_back(std::move(arms));
        pb.arm_sigma.push_back(sig);
        pb.corner_sigma.push_back(std::max(kMinCornerSigmaPx, o.corner_sigma_px));
        pb.landmark_sigma.emplace_back(o.landmarks.size(), 0.0);
        pb.landmark_weight.emplace_back(o.landmarks.size(), 1.0);
    }
    setLandmarkSigmas(pb, false);
    pb.view_rows = row;
    pb.rows = row + pb.priorCount() + pb.nk;
    pb.lens_prior = lensPriorSigma(options);
    return pb;
}

// The outlier rule of the fit (arm points, landmarks, held-out residuals): beyond five robust
// standard deviations (1.4826 MADs) of the absolute residuals given, and at least 1 px.
double outlierLimitPx(std::vector<double> abs_px)
{
    std::nth_element(abs_px.begin(), abs_px.begin() + long(abs_px.size() / 2), abs_px.end());
    return std::max(1.0, 5.0 * 1.4826 * abs_px[abs_px.size() / 2]);
}

// Rejects arm points whose residual is far beyond the arms' robust spread (MAD): traces that ran
// onto another line or an occluder's edge. Returns how many were rejected.
int rejectArmOutliers(Problem &pb, const Evaluation &e)
{
    std::vector<double> abs_px;
    for (std::size_t v = 0; v < pb.arms.size(); ++v) {
        int i = pb.row_of[v] + pb.arm_row[v];
        for (int k = 0; k < 2; ++k)
            for (std::size_t j = 0; j < pb.arms[v][std::size_t(k)].size(); ++j, ++i)
                if (pb.arm_weight[v][std::size_t(k)][j] > 0.0)
                    abs_px.push_back(std::abs(e.r[i]) * pb.arm_sigma[v][std::size_t(k)]);
    }
    if (abs_px.size() < 10)
        return 0;
    const double limit = outlierLimitPx(std::move(abs_px));
    int rejected = 0;
    for (std::size_t v = 0; v < pb.arms.size(); ++v) {
        int i = pb.row_of[v] + pb.arm_row[v];
        for (int k = 0; k < 2; ++k)
            for (std::size_t j = 0; j < pb.arms[v][std::size_t(k)].size(); ++j, ++i) {
                double &w = pb.arm_weight[v][std::size_t(k)][j];
                if (w > 0.0 && std::abs(e.r[i]) * pb.arm_sigma[v][std::size_t(k)] > limit) {
                    w = 0.0;
                    ++rejected;
                }
            }
    }
    return rejected;
}

// Rejects landmarks whose residual is far beyond the landmarks' robust spread (MAD), as
// rejectArmOutliers does for arm points: another junction taken for the landmark, or one the border
// cut. Returns how many were rejected.
int rejectLandmarkOutliers(Problem &pb, const Evaluation &e)
{
    auto rowOf = [&](std::size_t v, std::size_t l) { return pb.row_of[v] + 2 + 2 * int(l); };
    auto residualPx = [&](std::size_t v, std::size_t l) {
        const int i = rowOf(v, l);
        return std::max(std::abs(e.r[i]), std::abs(e.r[i + 1])) * pb.landmark_sigma[v][l];
    };
    std::vector<double> abs_px;
    for (std::size_t v = 0; v < pb.landmark_sigma.size(); ++v)
        for (std::size_t l = 0; l < pb.landmark_sigma[v].size(); ++l)
            if (pb.landmark_weight[v][l] > 0.0 && e.r[rowOf(v, l)] != kInvalidResidual)
                abs_px.push_back(residualPx(v, l));
    if (abs_px.size() < 5)
        return 0;
    const double limit = outlierLimitPx(std::move(abs_px));
    int rejected = 0;
    for (std::size_t v = 0; v < pb.landmark_sigma.size(); ++v)
        for (std::size_t l = 0; l < pb.landmark_sigma[v].size(); ++l)
            if (pb.landmark_weight[v][l] > 0.0 && e.r[rowOf(v, l)] != kInvalidResidual &&
                residualPx(v, l) > limit) {
                pb.landmark_weight[v][l] = 0.0;
                ++rejected;
            }
    return rejected;
}

// Evaluates p with the undistortion started at `hint` (the previous evaluation's points, a
// nearby lens), and leaves this evaluation's points there for the next.
Evaluation evaluateFromHint(const Problem &pb, const Eigen::VectorXd &p, Undistorted &hint)
{
    Evaluation ev = evaluate(pb, p, hint.empty() ? nullptr : &hint);
    hint = ev.und;
    return ev;
}

Result<Solution> finishSolve(Problem &pb, Eigen::VectorXd &p, Undistorted &hint,
                             const std::vector<int> &all, RadialFit fit, const RadialFitOptions &options);

// start: parameters to begin from, in this problem's layout (a cross-validation fold starts at the
// full fit's solution: LM alone then reaches the fold's own minimum, without the alternation).
Result<Solution> solve(const std::vector<RadialObservation> &views, const RadialFitOptions &options,
                       const Eigen::VectorXd *start = nullptr)
{
    if (int(views.size()) < options.min_views) {
        // Say also what the few views lack: a set taken only near the centre fails here too.
        std::vector<Eigen::Vector2d> pixels;
        for (const RadialObservation &o : views)
            pixels.push_back(o.corner_px);
        std::string why;
        if (!pixels.empty())
            for (const std::string &w : radialCoverage(pixels, options.initial).warnings)
                why += "; " + w;
        return makeError("intrinsic fit: " + std::to_string(views.size()) +
                         " views of the L corner, at least " + std::to_string(options.min_views) +
                         " are needed" + why);
    }
    auto problem = makeProblem(views, options);
    if (!problem)
        return problem.error();
    Problem &pb = *problem;

    RadialFit fit;
    fit.model = options.model;
    fit.views = int(views.size());
    std::vector<Eigen::Vector2d> pixels;
    for (const RadialObservation &o : views)
        pixels.push_back(o.corner_px);
    fit.coverage = radialCoverage(pixels, options.initial);
    fit.warnings = fit.coverage.warnings;
    for (const auto &a : pb.arms)
        fit.arm_points += int(a[0].size() + a[1].size());

    Eigen::VectorXd p = Eigen::VectorXd::Zero(pb.n());
    p[0] = options.initial.fx;
    p[1] = options.initial.fy;
    p[2] = options.initial.u0;
    p[3] = options.initial.v0;

    // Free sets: everything but the distortion (pinhole + poses) and everything.
    std::vector<int> no_k, all(std::size_t(pb.n()));
    std::iota(all.begin(), all.end(), 0);
    for (int j = 0; j < pb.n(); ++j)
        if (j < kPinholeParams || j >= kPinholeParams + pb.nk)
            no_k.push_back(j);

    // Poses first: the placement's heading error alone can put the corner 50 px off.
    // Every evaluation starts its undistortion at the previous one's solution (same points, a
    // nearby lens): the same result to Newton's tolerance in fewer steps.
    Undistorted hint;
    auto evaluateHere = [&] { return evaluateFromHint(pb, p, hint); };
    if (start && start->size() == p.size()) {
        p = *start;
        rejectLandmarkOutliers(pb, evaluateHere());
        const int rejected = rejectArmOutliers(pb, evaluateHere());
        if (rejected > 0)
            fit.warnings.push_back(std::to_string(rejected) +
                                   " arm points rejected as outliers (traces off their line)");
        fit.cost_after_alternation = evaluateHere().cost;
        return finishSolve(pb, p, hint, all, std::move(fit), options);
    }
    setLandmarkSigmas(pb, true);
    (void)levenbergMarquardt(pb, p, no_k, 20, &hint);
    double cost = evaluateHere().cost;
    int alternations = 0;
    for (; alternations < options.max_alternations; ++alternations) {
        solveDistortionLinear(pb, p, &hint);
        (void)levenbergMarquardt(pb, p, no_k, 6, &hint);
        const double next = evaluateHere().cost;
        const bool falling = next < cost * (1.0 - options.alternation_tolerance);
        cost = std::min(cost, next);
        if (!falling) {
            ++alternations;
            break;
        }
    }
    // With the lens roughly known, traces that left their line and misplaced landmarks stand out;
    // drop them and let the alternation settle again.
    auto realternate = [&] {
        cost = evaluateHere().cost;
        for (int extra = 0; extra < options.max_alternations; ++extra, ++alternations) {
            solveDistortionLinear(pb, p, &hint);
            (void)levenbergMarquardt(pb, p, no_k, 6, &hint);
            const double next = evaluateHere().cost;
            const bool falling = next < cost * (1.0 - options.alternation_tolerance);
            cost = std::min(cost, next);
            if (!falling)
                break;
        }
    };
    const bool any_landmark = std::any_of(views.begin(), views.end(),
                                          [](const RadialObservation &o) { return !o.landmarks.empty(); });
    int landmarks_rejected = rejectLandmarkOutliers(pb, evaluateHere());
    const int rejected = rejectArmOutliers(pb, evaluateHere());
    // The landmarks left count with their own errors from here; the fit they sharpen shows any
    // misplaced one the provisional errors hid.
    setLandmarkSigmas(pb, false);
    if (rejected > 0 || any_landmark)
        realternate();
    if (any_landmark) {
        const int more = rejectLandmarkOutliers(pb, evaluateHere());
        landmarks_rejected += more;
        if (more > 0)
            realternate();
    }
    if (rejected > 0)
        fit.warnings.push_back(std::to_string(rejected) +
                               " arm points rejected as outliers (traces off their line)");
    if (landmarks_rejected > 0)
        fit.warnings.push_back(std::to_string(landmarks_rejected) +
                               " landmark junctions rejected as outliers (another junction, or cut "
                               "by the border)");
    fit.alternation_iterations = alternations;
    fit.cost_after_alternation = cost;
    return finishSolve(pb, p, hint, all, std::move(fit), options);
}

// The joint refinement from wherever the alternation (or a warm start) left p, and everything
// the fit reports about itself.
Result<Solution> finishSolve(Problem &pb, Eigen::VectorXd &p, Undistorted &hint,
                             const std::vector<int> &all, RadialFit fit, const RadialFitOptions &options)
{
    const std::vector<RadialObservation> &views = *pb.views;
    auto evaluateHere = [&] { return evaluateFromHint(pb, p, hint); };
    const LmResult lm = levenbergMarquardt(pb, p, all, options.max_lm_iterations, &hint);
    const Evaluation e = evaluateHere();
    fit.cost_after_lm = e.cost;
    fit.lm_iterations = lm.iterations;
    fit.stop_reason = lm.stop;
    fit.lm_gain = e.cost > 0.0 ? fit.cost_after_alternation / e.cost : 1.0;

    const CameraModel model = e.model;
    fit.intrinsics = model.intrinsics();
    fit.distortion = model.distortion();

    // Covariance. The textbook one, (J^T J)^-1 scaled by the residual variance, treats every
    // row as an independent draw; it is kept as *_std_iid. The reported one is clustered by view.
    const Jacobian J = jacobian(pb, p, e, all);
    const Eigen::MatrixXd A = normalMatrix(pb, J);
    const int dof = std::max(1, pb.rows - pb.n());
    const double s2 = e.cost / dof;
    const Eigen::MatrixXd A_inv = A.ldlt().solve(Eigen::MatrixXd::Identity(pb.n(), pb.n()));
    const Eigen::MatrixXd cov_iid = A_inv * s2;
    const Eigen::MatrixXd cov_view = viewJackknifeCovariance(pb, J, e.r, A_inv);
    // Regions at two scales: an error shared over a third of the image is spread over several
    // of the small cells, and the large ones are too few to estimate a small error well.
    const Eigen::MatrixXd cov_region = regionJackknifeCovariance(pb, J, e.r, A_inv, model.intrinsics(), 4, 3, 6);
    const Eigen::MatrixXd cov_halves = regionJackknifeCovariance(pb, J, e.r, A_inv, model.intrinsics(), 3, 2, 5);
    const Eigen::MatrixXd cov_sweep = sweepJackknifeCovariance(pb, J, e.r, A_inv);
    fit.std_error_basis = cov_view.size() == 0     ? "iid"
                          : cov_region.size() == 0 && cov_halves.size() == 0 ? "view-jackknife"
                                                   : "view-and-region-jackknife";
    if (cov_view.size() > 0 && cov_sweep.size() > 0)
        fit.std_error_basis += "-and-sweep";
    // Reported: per term the largest. Each jackknife is itself an estimate (from ~40 views, or
    // ~8 regions: its standard error scatters by ~10 % and ~25 %); where a view's rows really
    // are independent the textbook error is the better-determined one.
    auto sd = [](const Eigen::MatrixXd &c, int i) {
        return c.size() > 0 ? std::sqrt(std::max(0.0, c(i, i))) : 0.0;
    };
    auto reported = [&](int i) {
        return std::max({sd(cov_view, i), sd(cov_region, i), sd(cov_halves, i), sd(cov_sweep, i), sd(cov_iid, i)});
    };
    for (int i = 0; i < kPinholeParams; ++i) {
        fit.intrinsics_std[std::size_t(i)] = reported(i);
        fit.intrinsics_std_iid[std::size_t(i)] = sd(cov_iid, i);
    }
    for (int i = 0; i < 3; ++i) {
        const int iv = pb.nk == 6 ? 7 + i : 4 + i;
        fit.k_u_std[std::size_t(i)] = reported(4 + i);
        fit.k_v_std[std::size_t(i)] = reported(iv);
        fit.k_u_std_iid[std::size_t(i)] = sd(cov_iid, 4 + i);
        fit.k_v_std_iid[std::size_t(i)] = sd(cov_iid, iv);
    }
    // Condition number of the lens and pinhole block after eliminating the pose terms (their
    // Schur complement), on unit-scaled columns: how well the sweep determines the lens.
    {
        const int nl = kPinholeParams + pb.nk;
        const int np = pb.n() - nl;
        const Eigen::MatrixXd All = A.topLeftCorner(nl, nl);
        const Eigen::MatrixXd Alp = A.topRightCorner(nl, np);
        const Eigen::MatrixXd App = A.bottomRightCorner(np, np);
        Eigen::MatrixXd S = All - Alp * App.ldlt().solve(Alp.transpose());
        const Eigen::VectorXd d = S.diagonal().cwiseMax(1e-300).cwiseSqrt().cwiseInverse();
        S = d.asDiagonal() * S * d.asDiagonal();
        Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(S);
        const double lo = std::max(es.eigenvalues().minCoeff(), 1e-300);
        fit.condition_number = std::sqrt(es.eigenvalues().maxCoeff() / lo);
    }

    // Residuals in pixels, and what the detector's noise predicts for them.
    double sum_c = 0.0, sum_a = 0.0, exp_c = 0.0, exp_a = 0.0;
    int n_c = 0, n_a = 0;
    for (int v = 0; v < int(views.size()); ++v) {
        const int row = pb.row_of[std::size_t(v)];
        const double sc = pb.corner_sigma[std::size_t(v)];
        RadialResidual rr;
        rr.frame = views[std::size_t(v)].frame;
        rr.corner_px = views[std::size_t(v)].corner_px;
        rr.residual_px = Eigen::Vector2d(e.r[row], e.r[row + 1]) * sc;
        const Prediction pr = predict(pb, p, v);
        const Intrinsics &in = fit.intrinsics;
        rr.radius = std::hypot((pr.corner.x() - in.u0) / in.fx, (pr.corner.y() - in.v0) / in.fy);
        sum_c += rr.residual_px.squaredNorm();
        exp_c += 2.0 * sc * sc;
        n_c += 2;
        double arm_sq = 0.0;
        int arm_n = 0;
        int i = row + pb.arm_row[std::size_t(v)];
        for (int k = 0; k < 2; ++k) {
            const double sa = pb.arm_sigma[std::size_t(v)][std::size_t(k)];
            for (std::size_t j = 0; j < pb.arms[std::size_t(v)][std::size_t(k)].size(); ++j, ++i) {
                if (pb.arm_weight[std::size_t(v)][std::size_t(k)][j] == 0.0)
                    continue;
                const double r = e.r[i] * sa;
                arm_sq += r * r;
                exp_a += sa * sa;
                ++arm_n;
            }
        }
        sum_a += arm_sq;
        n_a += arm_n;
        rr.arm_rms_px = arm_n > 0 ? std::sqrt(arm_sq / arm_n) : 0.0;
        fit.residuals.push_back(rr);
    }
    // Each view's two head corrections absorb about two of its equations; the lens, pinhole and
    // sweep terms a few more. The expectation scales the noise by the remaining fraction.
    const double dof_fraction = double(dof) / double(pb.rows);
    fit.rms_px = std::sqrt(sum_c / std::max(1, n_c));
    fit.arm_rms_px = n_a > 0 ? std::sqrt(sum_a / n_a) : 0.0;
    fit.expected_rms_px = std::sqrt((exp_c + exp_a) / std::max(1, n_c + n_a) * dof_fraction);
    const double rms_all = std::sqrt((sum_c + sum_a) / std::max(1, n_c + n_a));
    if (rms_all > 2.0 * fit.expected_rms_px)
        fit.warnings.push_back("residual RMS " + num(rms_all) + " px is more than twice the " +
                               num(fit.expected_rms_px) +
                               " px the detection noise predicts: wrong model or bad detections");
    if (fit.condition_number > 1e8)
        fit.warnings.push_back("the lens terms are nearly degenerate (condition number " +
                               num(fit.condition_number) + "): add views at the outer radii");

    if (!model.monotonicOverImage())
        return makeError("intrinsic fit: the fitted " + toString(options.model) +
                         " distortion is not monotonic over the image (k_u " +
                         num(fit.distortion.k_u[0]) + ", " + num(fit.distortion.k_u[1]) + ", " +
                         num(fit.distortion.k_u[2]) +
                         "): failed calibration, as OpenCV's rule has it");
    Solution sol;
    sol.p = p;
    sol.fit = std::move(fit);
    return sol;
}

// Held-out residual RMS (px) of views predicted by a trained solution: only each held-out view's
// own head corrections are estimated.
double heldOutRms(const std::vector<RadialObservation> &train,
                  const std::vector<RadialObservation> &test, const Solution &trained,
                  const RadialFitOptions &options)
{
    auto tp = makeProblem(train, options);
    if (!tp)
        return -1.0;
    // The trained sweep parameters by sweep id.
    std::map<int, Eigen::Matrix<double, kSweepParams, 1>> sweep_params;
    {
        std::map<int, int> seen;
        for (std::size_t v = 0; v < train.size(); ++v) {
            const int s = tp->sweep_of[v];
            if (!seen.count(train[v].sweep)) {
                seen[train[v].sweep] = s;
                sweep_params[train[v].sweep] = trained.p.segment<kSweepParams>(tp->sweepIndex(s));
            }
        }
    }
    std::vector<double> res_px;
    for (const RadialObservation &o : test) {
        std::vector<RadialObservation> one{o};
        RadialFitOptions opt = options;
        auto pb = makeProblem(one, opt);
        if (!pb || !sweep_params.count(o.sweep))
            continue;
        Eigen::VectorXd p = Eigen::VectorXd::Zero(pb->n());
        p.head(kPinholeParams + pb->nk) = trained.p.head(kPinholeParams + pb->nk);
        p.segment<kSweepParams>(pb->sweepIndex(0)) = sweep_params[o.sweep];
        // The servo profile's reference pitch must be the training sweep's.
        for (std::size_t v = 0; v < train.size(); ++v)
            if (train[v].sweep == o.sweep)
                pb->sweep_ref_pitch[0] = tp->sweep_ref_pitch[std::size_t(tp->sweep_of[v])];
        const std::vector<int> free{pb->viewIndex(0), pb->viewIndex(0) + 1};
        (void)levenbergMarquardt(*pb, p, free, 20);
        const Evaluation e = evaluate(*pb, p);
        const double sc = pb->corner_sigma[0];
        res_px.push_back(e.r[0] * sc);
        res_px.push_back(e.r[1] * sc);
        int i = 2;
        for (const double sl : pb->landmark_sigma[0]) {
            res_px.push_back(e.r[i++] * sl);
            res_px.push_back(e.r[i++] * sl);
        }
        for (int k = 0; k < 2; ++k)
            for (std::size_t j = 0; j < pb->arms[0][std::size_t(k)].size(); ++j, ++i) {
                res_px.push_back(e.r[i] * pb->arm_sigma[0][std::size_t(k)]);
            }
    }
    // The same outlier rule as the fit: traces off their line would otherwise dominate.
    if (res_px.empty())
        return -1.0;
    std::vector<double> a;
    for (double r : res_px)
        a.push_back(std::abs(r));
    const double limit = outlierLimitPx(std::move(a));
    double sum = 0.0;
    int n = 0;
    for (double r : res_px)
        if (std::abs(r) <= limit) {
            sum += r * r;
            ++n;
        }
    return n > 0 ? std::sqrt(sum / n) : -1.0;
}

// The full fit's parameters laid out for a subset of its views (the subset's problem numbers its
// sweeps in order of first appearance, as the full one does); empty when they do not line up.
Eigen::VectorXd restrictSolution(const std::vector<RadialObservation> &all, const Eigen::VectorXd &p_all,
                                 const std::vector<int> &subset, const RadialFitOptions &options)
{
    auto full = makeProblem(all, options);
    std::vector<RadialObservation> views;
    for (int i : subset)
        views.push_back(all[std::size_t(i)]);
    auto part = makeProblem(views, options);
    if (!full || !part || p_all.size() != full->n())
        return {};
    Eigen::VectorXd p = Eigen::VectorXd::Zero(part->n());
    p.head(kPinholeParams + part->nk) = p_all.head(kPinholeParams + full->nk);
    for (std::size_t v = 0; v < subset.size(); ++v) {
        const int s_part = part->sweep_of[v];
        const int s_full = full->sweep_of[std::size_t(subset[v])];
        Eigen::Matrix<double, kSweepParams, 1> sw = p_all.segment<kSweepParams>(full->sweepIndex(s_full));
        // The servo profile is a quartic in the reading minus the sweep's reference pitch, and
        // the subset's reference differs: the same curve, re-expanded about the subset's.
        const double shift = part->sweep_ref_pitch[std::size_t(s_part)] - full->sweep_ref_pitch[std::size_t(s_full)];
        const std::array<int, 5> term{1, 2, 3, 9, 10}; // coefficients of dp^0 .. dp^4
        std::array<double, 5> c{}, b{};
        for (int k = 0; k < 5; ++k)
            c[std::size_t(k)] = sw[term[std::size_t(k)]];
        for (int k = 0; k < 5; ++k) {
            double binom = 1.0, power = 1.0; // C(j, k) and shift^(j - k), j from k up
            for (int j = k; j < 5; ++j) {
                b[std::size_t(k)] += binom * power * c[std::size_t(j)];
                binom = binom * (j + 1) / (j + 1 - k);
                power *= shift;
            }
        }
        for (int k = 0; k < 5; ++k)
            sw[term[std::size_t(k)]] = b[std::size_t(k)];
        p.segment<kSweepParams>(part->sweepIndex(s_part)) = sw;
        p.segment<kViewParams>(part->viewIndex(int(v))) = p_all.segment<kViewParams>(full->viewIndex(subset[v]));
    }
    return p;
}

} // namespace

RadialCoverage radialCoverage(const std::vector<Eigen::Vector2d> &pixels, const Intrinsics &in)
{
    RadialCoverage c;
    constexpr int kRings = 4;
    constexpr int kSectors = 8;
    const double corner = std::hypot(std::max(in.u0 + 0.5, in.width - 0.5 - in.u0),
                                     std::max(in.v0 + 0.5, in.height - 0.5 - in.v0));
    std::vector<bool> cell(kRings * kSectors, false);
    bool centre = false;
    for (const Eigen::Vector2d &p : pixels) {
        const Eigen::Vector2d d(p.x() - in.u0, p.y() - in.v0);
        const double f = d.norm() / corner;
        c.max_radius_fraction = std::max(c.max_radius_fraction, f);
        if (f > 0.7)
            ++c.outer_views;
        if (f < 0.1) {
            centre = true;
            continue;
        }
        const int ring = std::min(kRings - 1, int((f - 0.1) / 0.9 * kRings));
        const double a = std::atan2(d.y(), d.x()) + 3.14159265358979323846;
        const int sector = std::min(kSectors - 1, int(a / (2.0 * 3.14159265358979323846) * kSectors));
        cell[std::size_t(ring * kSectors + sector)] = true;
    }
    const int filled = int(std::count(cell.begin(), cell.end(), true)) + (centre ? 1 : 0);
    c.score = double(filled) / double(kRings * kSectors + 1);
    if (!centre)
        c.warnings.push_back("no view has the corner near the image centre");
    if (c.outer_views < 4)
        c.warnings.push_back("only " + std::to_string(c.outer_views) +
                             " views beyond 70 % of the corner radius: the r^4 and r^8 terms "
                             "are barely observable");
    if (c.max_radius_fraction < 0.5)
        c.warnings.push_back("views only near the centre (largest radius " +
                             std::to_string(int(std::lround(100 * c.max_radius_fraction))) +
                             " % of the corner radius): the distortion is not observable");
    return c;
}

Result<std::vector<HeadAngles>> planRadialSweep(const HeadGeometry &geometry,
                                                const CameraModel &model, CameraId camera,
                                                const Eigen::Vector3d &p_robot_mm)
{
    const Intrinsics &in = model.intrinsics();
    std::vector<Eigen::Vector2d> targets{{in.u0, in.v0}};
    // Rings out to 92 % of the half-size along each direction, so that the arms still show.
    for (double f : {0.3, 0.55, 0.75, 0.92}) {
        for (int k = 0; k < 8; ++k) {
            const double a = k * 3.14159265358979323846 / 4.0;
            const double cu = std::cos(a), cv = std::sin(a);
            // Scale each direction to the image rectangle, not a circle, to reach the corners.
            const double s = std::min(std::abs(cu) > 1e-9 ? 0.5 * in.width / std::abs(cu) : 1e18,
                                      std::abs(cv) > 1e-9 ? 0.5 * in.height / std::abs(cv) : 1e18);
            targets.emplace_back(in.u0 + f * s * cu, in.v0 + f * s * cv);
        }
    }
    std::vector<HeadAngles> shots;
    HeadAngles start{std::atan2(p_robot_mm.y(), p_robot_mm.x()), 0.0};
    for (const Eigen::Vector2d &t : targets) {
        auto a = aimCamera(geometry, model, camera, p_robot_mm, t, start);
        if (a) {
            shots.push_back(*a);
            if (shots.size() == 1)
                start = *a;
        }
    }
    if (shots.empty())
        return makeError("radial sweep: no head angles bring the corner into the " +
                         toString(camera) + " camera");
    return shots;
}

Result<RadialFit> fitRadialDistortion(const std::vector<RadialObservation> &views,
                                      const RadialFitOptions &options)
{
    auto s = solve(views, options);
    if (!s)
        return s.error();
    return s->fit;
}

Result<RadialModelChoice> fitRadialChoosingModel(const std::vector<RadialObservation> &views,
                                                 RadialFitOptions options, int folds)
{
    RadialModelChoice choice;
    std::array<DistortionModel, 2> models{DistortionModel::PerAxisRadial, DistortionModel::Brown};
    std::array<Result<Solution>, 2> full{Result<Solution>(makeError("")),
                                        Result<Solution>(makeError(""))};
    // The two full fits, then every fold's: each batch on all cores, each fit into its own slot,
    // combined in a fixed order (the choice does not depend on the thread count). Folds are by
    // view index, so every fold keeps views across the whole image.
    std::vector<double> held_out(std::size_t(2 * folds), -1.0); // per model, per fold
    parallelFor(2, [&](int m) {
        RadialFitOptions o = options;
        o.model = models[std::size_t(m)];
        full[std::size_t(m)] = solve(views, o);
    });
    // Each fold starts from its model's full solution (the same cost on fewer views: LM alone
    // reaches the fold's own minimum from there).
    parallelFor(2 * folds, [&](int task) {
        const int m = task / folds;
        const int f = task % folds;
        if (!full[std::size_t(m)])
            return; // the model failed: nothing to cross-validate
        RadialFitOptions o = options;
        o.model = models[std::size_t(m)];
        std::vector<RadialObservation> train, test;
        std::vector<int> train_index;
        for (std::size_t i = 0; i < views.size(); ++i) {
            if (int(i) % folds == f) {
                test.push_back(views[i]);
            } else {
                train.push_back(views[i]);
                train_index.push_back(int(i));
            }
        }
        o.min_views = std::min(o.min_views, int(train.size()));
        const Eigen::VectorXd start = restrictSolution(views, full[std::size_t(m)]->p, train_index, o);
        auto sol = solve(train, o, start.size() > 0 ? &start : nullptr);
        if (sol)
            held_out[std::size_t(task)] = heldOutRms(train, test, *sol, o);
    });
    for (int m = 0; m < 2; ++m) {
        if (!full[std::size_t(m)])
            continue;
        double sum = 0.0;
        int counted = 0;
        for (int f = 0; f < folds; ++f) {
            const double r = held_out[std::size_t(m * folds + f)];
            if (r >= 0.0) {
                sum += r * r;
                ++counted;
            }
        }
        full[std::size_t(m)]->fit.cv_rms_px = counted > 0 ? std::sqrt(sum / counted) : -1.0;
    }
    if (!full[0] && !full[1])
        return makeError(full[0].message() + "; Brown model: " + full[1].message());
    if (full[0])
        choice.per_axis = full[0]->fit;
    if (full[1])
        choice.brown = full[1]->fit;
    const bool take_brown =
        !full[0] || (full[1] && full[1]->fit.cv_rms_px >= 0.0 &&
                     full[1]->fit.cv_rms_px < full[0]->fit.cv_rms_px);
    choice.chosen = take_brown ? choice.brown : choice.per_axis;
    if (!full[0])
        choice.chosen.warnings.push_back("the per-axis model failed: " + full[0].message());
    if (!full[1])
        choice.chosen.warnings.push_back("the Brown model failed: " + full[1].message());
    return choice;
}

Result<Eigen::Vector2d> distortionField(const CameraModel &model, const Eigen::Vector2d &px)
{
    auto ideal = model.undistort(px);
    if (!ideal)
        return ideal.error();
    return Eigen::Vector2d(px - *ideal);
}

FieldError distortionFieldError(const CameraModel &estimate, const CameraModel &truth,
                                int grid_step_px)
{
    FieldError e;
    const Intrinsics &in = truth.intrinsics();
    double sum = 0.0;
    for (int v = 0; v <= in.height - 1; v += grid_step_px) {
        for (int u = 0; u <= in.width - 1; u += grid_step_px) {
            const Eigen::Vector2d px(u, v);
            auto a = distortionField(estimate, px);
            auto b = distortionField(truth, px);
            if (!a || !b) {
                e.max_px = std::numeric_limits<double>::infinity();
                continue;
            }
            const double d = (*a - *b).norm();
            sum += d * d;
            e.max_px = std::max(e.max_px, d);
            ++e.samples;
        }
    }
    e.rms_px = e.samples > 0 ? std::sqrt(sum / e.samples) : 0.0;
    return e;
}

} // namespace hm
