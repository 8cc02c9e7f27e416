#include "hm/core/extrinsic_fit.h"

#include "hm/core/parallel.h"

#include "hm/core/head_aiming.h"
#include "hm/core/line_scan.h"
#include "hm/core/pitch_profile.h"
#include "hm/core/robust_stats.h"
#include "sweep_limits.h"
#include "hm/core/units.h"

#include <Eigen/Dense>

#include <algorithm>
#include <functional>
#include <mutex>
#include <atomic>
#include <array>
#include <cmath>
#include <cstdio>
#include <limits>
#include <map>
#include <numeric>
#include <set>
#include <sstream>

namespace hm {

namespace {

// Outliers beyond this fraction of a camera's line points: warn that the fit is suspect. Random
// robots 1-4 on spl2012 with the nominal lens left out 0-10 % in the cameras whose profile came
// out within 0.3-0.8 deg, and 31-36 % in the top camera of robots 2 and 4; the fit from the
// spl2020 penalty mark (lines only 0.35 m and 2.4-4 m ahead; bottom profile 2.7 deg off, offset
// 1.9 deg) left out 32 % of the bottom camera's points.
constexpr double kMaxOutlierFraction = 0.25;
// A sweep's fy further than this many standard errors (its own and the lens's) from the lens
// calibration's is not combined with it: one of the two is wrong, and their errors say nothing
// of which. Random robot 32 on spl2012 from (-500, 0, 0 deg), the circle 1.1 m ahead: the sweep
// put both fy 41-43 px off (33-37 standard errors) through a lens 0.9 px from the truth, and the
// combination moved the fy in use by 3.9 and 5.6 px, the rays 0.62 and 0.31 deg off. Good fits
// stay under 3.5 (robots f1-f4, 31-34 at three stations each).
constexpr double kMaxFyDisagreementZ = 5.0;

// The largest servo pitch error the search expects (a Nao's pitch servo reads up to about 5 degrees off), with margin.
constexpr double kMaxBiasRad = degToRad(8.0);
// Width of painted lines in every SPL field file; measurePitchSweep gets no field.
constexpr double kSplLineWidthMm = 50.0;
// Step of the central differences for a row's angle change with the lens's fy, v0 and u0 (px).
constexpr double kLensStepPx = 0.05;

using Vec = Eigen::VectorXd;
using Mat = Eigen::MatrixXd;

// A robot-frame ray's ground bearing (positive to the left) and its depression below the horizon.
double rayBearing(const Eigen::Vector3d &r)
{
    return std::atan2(r.y(), r.x());
}

double rayDepression(const Eigen::Vector3d &r)
{
    return std::atan2(-r.z(), r.head<2>().norm());
}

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

// A painted element by index, so that the inner loops neither allocate nor compare names.
struct Element {
    bool circle = false;
    Eigen::Vector2d a = Eigen::Vector2d::Zero(); ///< line start, or circle centre
    Eigen::Vector2d e = Eigen::Vector2d::Zero(); ///< line: from a to its end
    double length_mm = 0.0;
    double radius_mm = 0.0;
};

struct Crossing {
    double distance_mm;   ///< from the camera foot along the ray, to the paint's centre
    double half_along_mm; ///< half the paint's extent along the ray
    int element;          ///< index into Problem::elements
    int root;             ///< circles: 0 the near crossing, 1 the far one
    double d_bearing;     ///< d distance_mm / d ray bearing (mm/rad): lines met obliquely move
    /// Another paint lies too close to this one along the ray to tell them apart
    /// (markCrowdedPaint); set only where fillFrame is asked to.
    bool crowded = false;
};

/// What a frame contributes to the ray geometry.
struct FrameGeo {
    int sweep;
    Eigen::Vector2d foot_robot_mm;
    double yaw_rad;
};

struct Obs {
    int sweep;
    int frame; ///< index into the sweep's frames
    int gf;    ///< index into Problem::frames (all sweeps)
    CameraId camera;
    double q;  ///< head pitch reading
    double a0; ///< reading + nominal tilt + pixel angle: the depression the nominal model predicts
    double h;  ///< camera height from the kinematics
    // How the camera centre moves when the true pitch differs from the reading: the centre sits
    // 80-90 mm from the neck axis, so a 5-degree servo error moves it by 7 mm, 1 % of a short
    // distance. Height and forward shift per radian of pitch, from the nominal chain.
    double dh_dpitch = 0.0;
    double dfoot_dpitch = 0.0;
    // How the pixel's ray turns when its camera's mount rolls or yaws beyond the nominal, per
    // radian: ground bearing and depression. A rolled camera's centre column leans, so a row far
    // from the centre looks sideways (up to 0.4 degrees per degree of roll at the image's top and
    // bottom); a lateral turn matters where a line is met obliquely (side views, the circle).
    double bearing_droll = 0.0, bearing_dyaw = 0.0;
    double depression_droll = 0.0, depression_dyaw = 0.0;
    // How the pixel's angle (so the observed depression) changes per pixel of the lens's fy and v0,
    // and the ray's bearing and depression per pixel of its u0.
    double depression_dfy = 0.0, depression_dv0 = 0.0;
    double bearing_du0 = 0.0, depression_du0 = 0.0;
    /// Seen where two paints lie too close along the ray to be told apart (markCrowdedPaint):
    /// left out of every fit, at the cost of an unassociated point.
    bool dropped = false;
};

/// What every frame shares beyond the placement: the height offset, the cameras' mount roll
/// and yaw beyond the nominal, per camera (0 bottom, 1 top), each lens's fy beyond the lens's
/// own (px), and each mount's tilt beyond the nominal. The bottom camera's yaw is carried by the
/// placement's heading and stays 0; the top's is relative to it. The tilt is part of the
/// camera's pitch correction (the profile carries all of it): it turns the camera about its own
/// centre, the rest (the servo's error) about the neck, which moves the centre.
struct Pose {
    double dh = 0.0;
    std::array<double, 2> roll{0.0, 0.0};
    std::array<double, 2> yaw{0.0, 0.0};
    std::array<double, 2> fy{0.0, 0.0};
    std::array<double, 2> tilt{0.0, 0.0};
};

struct Problem {
    const std::vector<SweepMeasurement> *sweeps;
    const FieldModel *field;
    const HeadGeometry *nominal;
    std::vector<Element> elements;
    std::vector<std::string> names; ///< per element
    double line_width_mm = 50.0;
    std::vector<FrameGeo> frames;
    std::vector<Obs> obs;
    // Per camera (0 bottom, 1 top): normalisation of the polynomial argument.
    std::array<double, 2> centre{0, 0};
    std::array<double, 2> scale{1, 1};
    std::array<bool, 2> present{false, false};
    std::array<double, 2> q_min{0, 0}, q_max{0, 0};
    std::array<std::array<double, 3>, 2> lens_std{}; ///< per camera: fy, v0, u0 standard errors, px
    /// Covariance of the two cameras' fy errors, px^2: 0 for lenses calibrated apart; once each
    /// fy is combined with the sweep's (sweepFy), which sees both through the same placement and
    /// height, their errors go together.
    double lens_fy_cov = 0.0;
    double tie_slope_std = 0.0; ///< ExtrinsicOptions::servo_tie_slope_std
    /// The mounts' tilts' difference is estimated (Pose::tilt, tiltDifference): what the model
    /// still leaves out of them is their common part.
    bool tilt_difference = false;
};

int camIndex(CameraId c)
{
    return c == CameraId::Top ? 1 : 0;
}

double cross2(const Eigen::Vector2d &a, const Eigen::Vector2d &b)
{
    return a.x() * b.y() - a.y() * b.x();
}

// Where the ground ray from o along the unit vector d meets an element's centre line: distance
// and angle of incidence (pi/2 = perpendicular), as FieldModel::crossingsAlongBearing computes
// them. `bounded` keeps a line's crossing between its end points (finding crossings); unbounded,
// an associated crossing keeps its derivative when a perturbed ray slides past an end.
bool crossElement(const Element &el, int root, const Eigen::Vector2d &o, const Eigen::Vector2d &d,
                  bool bounded, double &t, double &incidence)
{
    if (!el.circle) {
        const double denom = cross2(d, el.e);
        if (std::abs(denom) < 1e-9 * el.length_mm)
            return false;
        const Eigen::Vector2d w = el.a - o;
        t = cross2(w, el.e) / denom;
        const double s = cross2(w, d) / denom;
        if (bounded && (s < 0.0 || s > 1.0))
            return false;
        incidence = std::acos(std::min(1.0, std::abs(d.dot(el.e)) / el.length_mm));
        return true;
    }
    const Eigen::Vector2d f = o - el.a;
    const double b = f.dot(d);
    const double disc = b * b - (f.squaredNorm() - el.radius_mm * el.radius_mm);
    if (disc < 0.0 || (root == 1 && disc == 0.0))
        return false;
    const double sq = std::sqrt(disc);
    t = root == 0 ? -b - sq : -b + sq;
    const Eigen::Vector2d n = (o + t * d - el.a) / el.radius_mm;
    incidence = std::asin(std::min(1.0, std::abs(d.dot(n))));
    return true;
}

// The ray of a frame for a placement: origin (camera foot, field frame) and direction.
void frameRay(const Problem &pb, const Placement &placement, std::size_t gf, Eigen::Vector2d &o,
              Eigen::Vector2d &d)
{
    const FrameGeo &fg = pb.frames[gf];
    o = placement.toField(fg.foot_robot_mm);
    const double angle = placement.heading_rad + fg.yaw_rad;
    d = Eigen::Vector2d(std::cos(angle), std::sin(angle));
}

// Crossings of every frame's centre-column ray for the current placements, nearest first.
struct CrossingCache {
    std::vector<std::vector<Crossing>> per_frame; ///< [global frame] -> crossings
};

/// A paint a frame's centre-column ray meets (fillFrame, where asked to mark crowded ones).
struct PaintOnRay {
    double near, far; ///< the paint's edges along the ray, mm
    int kept;         ///< index of its crossing in the frame's list, -1 where the fit leaves it out
    bool crowded = false;
};

// Where two paints lie closer along a ray than a third of either's extent, the line scan cannot
// tell them apart: the carpet it needs beside each edge (half a line's width) is the other's paint,
// or it takes both for one wide line and reports their middle. Random robot 38 on spl2012 at
// (-633, -10, 3.3 deg), rendered without noise through its true lens: the side view at 43 deg
// met the centre line 13 mm of carpet before the centre circle, near where they cross; the
// two came out as one crossing between them, and the fit put the placement 5 mm off, the
// height 4.4 mm and both cameras' fy 14 px (the sweep's own fy, sweepFy). Both crossings of
// such a pair are marked; paints met at any incidence count, the grazing ones the fit leaves
// out too.
void markCrowdedPaint(std::vector<PaintOnRay> &paint)
{
    // Carpet narrower than this fraction of the wider paint's extent: robot 38 above, 13 mm
    // against 68 mm, came out as one; at 46 mm (heading 1 deg) both were found, each to 0.006 deg.
    // The line scan wants half a line's width of carpet beside each edge. At half the extent
    // robot 36 at (-626, 67, -2.4 deg) lost 120 points it had measured well, and its rays came
    // out 0.2 deg off instead of 0.065.
    constexpr double kCrowdedGapFraction = 0.35;
    std::sort(paint.begin(), paint.end(),
              [](const PaintOnRay &a, const PaintOnRay &b) { return a.near < b.near; });
    for (std::size_t i = 0; i + 1 < paint.size(); ++i) {
        PaintOnRay &a = paint[i];
        PaintOnRay &b = paint[i + 1];
        if (b.near - a.far < kCrowdedGapFraction * std::max(a.far - a.near, b.far - b.near))
            a.crowded = b.crowded = true;
    }
}

// mark_crowded: also mark the crossings crowded by another paint (markCrowdedPaint); only the
// step that drops the points seen there needs it.
void fillFrame(const Problem &pb, const Placement &placement, std::size_t gf,
               std::vector<Crossing> &out, bool mark_crowded = false)
{
    Eigen::Vector2d o, d;
    frameRay(pb, placement, gf, o, d);
    out.clear();
    std::vector<PaintOnRay> met; // every paint the ray meets ahead, where mark_crowded
    constexpr double kMinSinIncidence = 0.05; // ~3 deg: a paint met this flat runs on for a metre
    for (std::size_t k = 0; k < pb.elements.size(); ++k) {
        const Element &el = pb.elements[k];
        for (int root = 0; root < (el.circle ? 2 : 1); ++root) {
            double t = 0.0, inc = 0.0;
            if (!crossElement(el, root, o, d, true, t, inc))
                continue;
            const double half = 0.5 * pb.line_width_mm / std::max(kMinSinIncidence, std::sin(inc));
            const bool kept = t >= kMinCrossingMm && t <= kMaxCrossingMm && inc >= kMinIncidenceRad;
            if (mark_crowded && t + half > 0.0)
                met.push_back({t - half, t + half, kept ? int(out.size()) : -1});
            if (!kept)
                continue;
            // The distance's change with the bearing, by central differences of the unbounded
            // crossing (the incidence keeps the ray well off tangent).
            constexpr double kTurn = 1e-4;
            const Eigen::Vector2d left(d.x() - kTurn * d.y(), d.y() + kTurn * d.x());
            const Eigen::Vector2d right(d.x() + kTurn * d.y(), d.y() - kTurn * d.x());
            double tl = 0.0, tr = 0.0, unused = 0.0;
            const double d_bearing =
                crossElement(el, root, o, left.normalized(), false, tl, unused) &&
                        crossElement(el, root, o, right.normalized(), false, tr, unused)
                    ? (tl - tr) / (2.0 * kTurn)
                    : 0.0;
            out.push_back({t, half, int(k), root, d_bearing}); // kept: sin(inc) is over the cap
        }
    }
    if (mark_crowded) {
        markCrowdedPaint(met);
        for (const PaintOnRay &m : met)
            if (m.kept >= 0)
                out[std::size_t(m.kept)].crowded = m.crowded;
    }
    std::sort(out.begin(), out.end(),
              [](const Crossing &a, const Crossing &b) { return a.distance_mm < b.distance_mm; });
}

void fillCrossings(const Problem &pb, const std::vector<Placement> &placements,
                   const std::vector<int> &frames, CrossingCache &cache)
{
    cache.per_frame.resize(pb.frames.size());
    for (int gf : frames)
        if (std::size_t(pb.frames[std::size_t(gf)].sweep) < placements.size()) // never past the end
            fillFrame(pb, placements[std::size_t(pb.frames[std::size_t(gf)].sweep)],
                      std::size_t(gf), cache.per_frame[std::size_t(gf)]);
}

// ---------------------------------------------------------------------------------------------
// The profile model: per camera a polynomial p_c(t), t = (q - centre_c) / scale_c.

/// Polynomial degree per camera (bottom, top): the two cameras' profiles are independent given
/// the placement and the height, and cross-validation picks each camera's own.
using Degrees = std::array<int, 2>;

Degrees both(int degree) { return {degree, degree}; }

/// Each camera's degree, at most `cap`: the start of a continuation that grows the degree.
Degrees capped(const Degrees &degree, int cap) { return {std::min(degree[0], cap), std::min(degree[1], cap)}; }

struct Profile {
    Degrees degree{0, 0};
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

// The same profile at another degree: higher terms start at zero, or are dropped.
Profile withDegree(const Problem &pb, Profile p, const Degrees &degree)
{
    for (int c = 0; c < 2; ++c) {
        if (!pb.present[std::size_t(c)])
            continue;
        const int d = degree[std::size_t(c)];
        Vec &v = p.coef[std::size_t(c)];
        Vec n = Vec::Zero(d + 1);
        const Eigen::Index keep = std::min<Eigen::Index>(v.size(), d + 1);
        n.head(keep) = v.head(keep);
        v = n;
    }
    p.degree = degree;
    return p;
}

// Depression of the midpoint of a line's two paint edges seen from height h at ground distance
// g (half_along either side), and its derivatives.
struct Depression {
    double beta;
    double d_h;    ///< d beta / d h
    double d_g;    ///< d beta / d g
    double d_half; ///< d beta / d half_along
};

double midpointDepression(double h, double g, double half)
{
    return 0.5 * (std::atan2(h, g - half) + std::atan2(h, g + half));
}

Depression depression(double h, double g, double half)
{
    const double g1 = g - half, g2 = g + half;
    const double n1 = g1 * g1 + h * h, n2 = g2 * g2 + h * h;
    return {midpointDepression(h, g, half), 0.5 * (g1 / n1 + g2 / n2), -0.5 * (h / n1 + h / n2),
            0.5 * (h / n1 - h / n2)};
}

struct Assoc {
    int k = -1;         ///< crossing index, -1 none
    double r = 0.0;     ///< residual in angle: true depression - predicted
    double beta = 0.0;  ///< true depression of the associated crossing, less the mount's shift
};

// The observation's ray turned by its camera's mount roll and yaw: bearing and depression
// beyond the nominal chain's.
double bearingShift(const Obs &o, const Pose &pose)
{
    const int c = camIndex(o.camera);
    return o.bearing_droll * pose.roll[std::size_t(c)] + o.bearing_dyaw * pose.yaw[std::size_t(c)];
}

// The observation's depression beyond the nominal chain's: the mount's roll and yaw turn the
// pixel's ray, a lens's fy beyond the lens's own moves the pixel's angle.
double depressionShift(const Obs &o, const Pose &pose)
{
    const std::size_t c = std::size_t(camIndex(o.camera));
    return o.depression_droll * pose.roll[c] + o.depression_dyaw * pose.yaw[c] +
           o.depression_dfy * pose.fy[c];
}

// True depression of a crossing of the observation's frame under the profile's pitch correction
// `corr`, less the depression the mount's roll and yaw add to the pixel's ray: compared with
// a0 + corr. The camera moves with the pitch correction, which shifts its height and its foot;
// the mount turns the ray, which moves an oblique line's crossing along it. The detector reports
// the midpoint of the paint's two edges in the image; perspective puts that slightly nearer than
// the image of the centre line (0.03 degrees at 0.6 m), so predict the same midpoint.
double crossingDepression(const Obs &o, const Crossing &cr, const Pose &pose, double corr)
{
    const double moved = corr - pose.tilt[std::size_t(camIndex(o.camera))];
    const double h = o.h + pose.dh + o.dh_dpitch * moved;
    const double g = cr.distance_mm - o.dfoot_dpitch * moved + cr.d_bearing * bearingShift(o, pose);
    return midpointDepression(h, g, cr.half_along_mm) - depressionShift(o, pose);
}

Assoc associate(const CrossingCache &cache, const Obs &o, const Pose &pose, double corr)
{
    Assoc best;
    if (o.dropped)
        return best;
    double best_abs = std::numeric_limits<double>::infinity();
    const auto &cr = cache.per_frame[std::size_t(o.gf)];
    const double predicted = o.a0 + corr;
    for (std::size_t k = 0; k < cr.size(); ++k) {
        const double beta = crossingDepression(o, cr[k], pose, corr);
        const double r = beta - predicted;
        if (std::abs(r) < best_abs) {
            best_abs = std::abs(r);
            best = {int(k), r, beta};
        }
    }
    return best;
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
// What an observation with no line to associate costs, as if 3 degrees off.
constexpr double kUnassociatedRad = degToRad(3.0);

// A weak prior on the mount's roll and yaw beyond the nominal (zero, 3 degrees): they are seen
// only through lines met obliquely, and a sweep without any must still solve. As a row of the
// angle residuals' system, weighted as the residuals' scale over the prior's.
constexpr double kMountPriorRad = degToRad(3.0);
constexpr double kMountPriorWeight = kCostScaleRad / kMountPriorRad;
// Mount roll or yaw beyond this is not a mount error but a failed refinement.
constexpr double kMaxMountRad = degToRad(6.0);

double cauchy(double r, double scale = kCostScaleRad)
{
    const double z = r / scale;
    return std::log1p(z * z);
}

// (A^T A)^-1 from the column-pivoting QR of A with its columns divided by `norms`.
Mat inverseNormal(const Eigen::ColPivHouseholderQR<Mat> &qr, const Vec &norms)
{
    const Eigen::Index cols = norms.size();
    const Mat R = qr.matrixR().topLeftCorner(cols, cols).triangularView<Eigen::Upper>();
    const Mat Rinv = R.triangularView<Eigen::Upper>().solve(Mat::Identity(cols, cols));
    const Mat covs = qr.colsPermutation() * (Rinv * Rinv.transpose()) * qr.colsPermutation().transpose();
    return norms.cwiseInverse().asDiagonal() * covs * norms.cwiseInverse().asDiagonal();
}

// Covariance of a least-squares solution whose rows come in clusters sharing an error (the lines
// of one frame share its encoder reading, so they are not independent): the sandwich
// bread (sum_c g_c g_c^T) bread, g_c = A_c^T r_c, with the small-sample factor C / (C - 1) for C
// clusters; bread = (A^T A)^-1. Rows of A that are all zero carry no data and belong to no
// cluster, nor do rows of cluster -1 (a prior's). Empty with no more than two clusters per
// column.
Mat clusteredCovariance(const Mat &A, const Vec &r, const std::vector<int> &cluster_of_row, const Mat &bread)
{
    const Eigen::Index cols = A.cols();
    std::map<int, Vec> score;
    for (Eigen::Index i = 0; i < A.rows(); ++i) {
        if (A.row(i).isZero(0.0) || cluster_of_row[std::size_t(i)] < 0)
            continue;
        Vec &g = score.try_emplace(cluster_of_row[std::size_t(i)], Vec::Zero(cols)).first->second;
        g += A.row(i).transpose() * r(i);
    }
    const double clusters = double(score.size());
    if (clusters <= 2.0 * double(cols))
        return {};
    Mat meat = Mat::Zero(cols, cols);
    for (const auto &[c, g] : score)
        meat += g * g.transpose();
    return clusters / (clusters - 1.0) * (bread * meat * bread);
}

// The servo is one, so the two cameras' corrections differ only by their tilts, a constant:
// where both cameras' readings overlap, rows tie the profiles' slopes at kTiePoints readings
// spread over the overlap (pb.tie_slope_std, ExtrinsicOptions::servo_tie_slope_std). Each row
// stands at that standard deviation times sqrt(kTiePoints), so the tie as a whole is at it; its
// unit is the data rows' (kCostScaleRad of angle residual per unit weight).
constexpr int kTiePoints = 9;
// Overlaps narrower than this tie nothing.
constexpr double kMinTieOverlapRad = degToRad(2.0);

// Whether both cameras were swept over common readings, by at least kMinTieOverlapRad.
bool readingsOverlap(const Problem &pb)
{
    return pb.present[0] && pb.present[1] &&
           std::min(pb.q_max[0], pb.q_max[1]) - std::max(pb.q_min[0], pb.q_min[1]) >= kMinTieOverlapRad;
}

bool tieApplies(const Problem &pb)
{
    return pb.tie_slope_std > 0.0 && readingsOverlap(pb);
}

// Writes the tie's kTiePoints rows into A from row0 on: the bottom profile's slope minus the
// top's at each tie reading, per coefficient (each camera's coefficients from column
// first_col[c], per[c] of them). The right-hand side stays as the caller set it (zero).
void tieRows(const Problem &pb, const Degrees &per, const std::array<int, 2> &first_col, Mat &A,
             Eigen::Index row0)
{
    const double lo = std::max(pb.q_min[0], pb.q_min[1]), hi = std::min(pb.q_max[0], pb.q_max[1]);
    const double w = kCostScaleRad / (pb.tie_slope_std * std::sqrt(double(kTiePoints)));
    for (int k = 0; k < kTiePoints; ++k) {
        const double q = lo + (hi - lo) * double(k) / double(kTiePoints - 1);
        A.row(row0 + k).setZero();
        for (int c = 0; c < 2; ++c) {
            const double t = (q - pb.centre[std::size_t(c)]) / pb.scale[std::size_t(c)];
            const double sign = c == 0 ? 1.0 : -1.0;
            double tp = 1.0; // t^(j-1)
            for (int j = 1; j < per[std::size_t(c)]; ++j) {
                A(row0 + k, first_col[std::size_t(c)] + j) = w * sign * double(j) * tp / pb.scale[std::size_t(c)];
                tp *= t;
            }
        }
    }
}

// One observation's row of the profile design: sw * t^j, j < per, from column col0 on (t the
// reading normalised for its camera's polynomial).
void profileDesignRow(const Problem &pb, const Obs &o, int per, int col0, double sw, Mat &A, Eigen::Index row)
{
    const int c = camIndex(o.camera);
    const double t = (o.q - pb.centre[std::size_t(c)]) / pb.scale[std::size_t(c)];
    double tp = 1.0;
    for (int j = 0; j < per; ++j) {
        A(row, col0 + j) = sw * tp;
        tp *= t;
    }
}

// The mounts' tilts' difference (bottom less top) as the profiles see it: the servo is one, so
// where both cameras' readings overlap their corrections differ by it alone (tieApplies). The
// mean of the difference over the overlap.
double tiltDifference(const Problem &pb, const Profile &profile)
{
    const double lo = std::max(pb.q_min[0], pb.q_min[1]), hi = std::min(pb.q_max[0], pb.q_max[1]);
    constexpr int kPoints = 11;
    double sum = 0.0;
    for (int k = 0; k < kPoints; ++k) {
        const double q = lo + (hi - lo) * k / (kPoints - 1);
        sum += evalProfile(pb, profile, 0, q) - evalProfile(pb, profile, 1, q);
    }
    return sum / kPoints;
}

// Whether a camera's weighted observations carry a polynomial of per coefficients.
bool enoughWeight(std::size_t n, double wsum, int per)
{
    return !(int(n) < per + 1 || wsum < per + 0.5);
}

// Linear least squares for the per-camera polynomials given the associations (QR on a design
// matrix with column scaling; the caller's mask selects observations).
bool solveProfile(const Problem &pb, const std::vector<Assoc> &assoc, const std::vector<char> &use,
                  const Degrees &degree, const std::vector<char> *holdout, Profile &out, Mat *cov,
                  double *sigma, double *condition)
{
    const Degrees per{degree[0] + 1, degree[1] + 1};
    std::array<int, 2> offset{-1, -1};
    int cols = 0;
    for (int c = 0; c < 2; ++c)
        if (pb.present[std::size_t(c)]) {
            offset[std::size_t(c)] = cols;
            cols += per[std::size_t(c)];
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
        if (pb.present[std::size_t(c)] && count[std::size_t(c)] < per[std::size_t(c)] + 1)
            return false;
    if (cols == 0 || int(rows.size()) <= cols)
        return false;
    // The data rows, then the servo's tie (a prior: in the bread, not sampled in the meat).
    const int ties = tieApplies(pb) ? kTiePoints : 0;
    Mat A = Mat::Zero(Eigen::Index(rows.size()) + ties, cols);
    Vec y = Vec::Zero(A.rows());
    for (std::size_t r = 0; r < rows.size(); ++r) {
        const Obs &o = pb.obs[std::size_t(rows[r])];
        const std::size_t c = std::size_t(camIndex(o.camera));
        profileDesignRow(pb, o, per[c], offset[c], 1.0, A, Eigen::Index(r));
        y(Eigen::Index(r)) = assoc[std::size_t(rows[r])].beta - o.a0;
    }
    if (ties)
        tieRows(pb, per, offset, A, Eigen::Index(rows.size()));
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
            out.coef[std::size_t(c)] = x.segment(offset[std::size_t(c)], per[std::size_t(c)]);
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
            // Clustered by frame: s2 (A^T A)^-1 would treat five lines of a frame as five
            // readings and be several times optimistic; the plain estimate where too few frames.
            const Mat bread = inverseNormal(qr, norms);
            std::vector<int> frame_of_row;
            for (int i : rows)
                frame_of_row.push_back(pb.obs[std::size_t(i)].gf);
            frame_of_row.resize(std::size_t(A.rows()), -1);
            *cov = clusteredCovariance(A, res, frame_of_row, bread);
            if (cov->size() == 0)
                *cov = s2 * bread;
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

// Weighted least squares for both cameras' polynomials at once, tied by the servo.
bool solveWeightedTied(const Problem &pb, const std::vector<Assoc> &assoc,
                       const std::vector<double> &weight, const Degrees &degree, Profile &out)
{
    out = Profile{};
    out.degree = degree;
    const Degrees per{degree[0] + 1, degree[1] + 1};
    const std::array<int, 2> offset{0, per[0]};
    const int cols = per[0] + per[1];
    std::vector<std::size_t> rows;
    std::array<double, 2> wsum{0, 0};
    std::array<int, 2> n{0, 0};
    for (std::size_t i = 0; i < pb.obs.size(); ++i)
        if (weight[i] > 1e-6) {
            rows.push_back(i);
            const int c = camIndex(pb.obs[i].camera);
            wsum[std::size_t(c)] += weight[i];
            n[std::size_t(c)]++;
        }
    for (std::size_t c = 0; c < 2; ++c)
        if (!enoughWeight(std::size_t(n[c]), wsum[c], per[c]))
            return false;
    Mat A = Mat::Zero(Eigen::Index(rows.size()) + kTiePoints, cols);
    Vec y = Vec::Zero(A.rows());
    for (std::size_t r = 0; r < rows.size(); ++r) {
        const Obs &o = pb.obs[rows[r]];
        const std::size_t c = std::size_t(camIndex(o.camera));
        const double sw = std::sqrt(weight[rows[r]]);
        profileDesignRow(pb, o, per[c], offset[c], sw, A, Eigen::Index(r));
        y(Eigen::Index(r)) = sw * (assoc[rows[r]].beta - o.a0);
    }
    tieRows(pb, per, offset, A, Eigen::Index(rows.size()));
    Eigen::ColPivHouseholderQR<Mat> qr(A);
    if (qr.rank() < cols)
        return false;
    const Vec x = qr.solve(y);
    out.coef[0] = x.segment(0, per[0]);
    out.coef[1] = x.segment(per[0], per[1]);
    out.valid = true;
    return true;
}

// Weighted least squares for the per-camera polynomials (weights from the robust loss).
bool solveWeighted(const Problem &pb, const std::vector<Assoc> &assoc,
                   const std::vector<double> &weight, const Degrees &degree, Profile &out)
{
    if (tieApplies(pb))
        return solveWeightedTied(pb, assoc, weight, degree, out);
    out = Profile{};
    out.degree = degree;
    for (int c = 0; c < 2; ++c) {
        if (!pb.present[std::size_t(c)])
            continue;
        const int per = degree[std::size_t(c)] + 1;
        std::vector<std::size_t> rows;
        for (std::size_t i = 0; i < pb.obs.size(); ++i)
            if (camIndex(pb.obs[i].camera) == c && weight[i] > 1e-6)
                rows.push_back(i);
        double wsum = 0.0;
        for (std::size_t i : rows)
            wsum += weight[i];
        if (!enoughWeight(rows.size(), wsum, per))
            return false;
        Mat A(Eigen::Index(rows.size()), per);
        Vec y(Eigen::Index(rows.size()));
        for (std::size_t r = 0; r < rows.size(); ++r) {
            const Obs &o = pb.obs[rows[r]];
            const double sw = std::sqrt(weight[rows[r]]);
            profileDesignRow(pb, o, per, 0, sw, A, Eigen::Index(r));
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

// Constant bias per camera that best explains the given observations (a robust 1-D scan over
// +-8 degrees in 0.2-degree steps), the start of the iterative association. The crossing's
// depression moves with the bias through the camera centre's motion; that is linearised here
// (exact to a few thousandths of a degree per degree of bias), which keeps the scan free of
// trigonometry. `cost` (optional) receives the sum over cameras of the best truncated cost.
Profile biasScan(const Problem &pb, const CrossingCache &cache, const std::vector<int> &rows,
                 double dh, double tau, double *cost = nullptr)
{
    constexpr double kStep = degToRad(0.2);
    constexpr int kBins = int(2.0 * kMaxBiasRad / kStep + 0.5) + 1;
    std::array<std::array<double, kBins>, 2> total{};
    const double tau2 = tau * tau;
    std::vector<double> r0, slope; // per crossing of the current observation
    for (int i : rows) {
        const Obs &o = pb.obs[std::size_t(i)];
        const int c = camIndex(o.camera);
        const auto &cr = cache.per_frame[std::size_t(o.gf)];
        const std::size_t n = cr.size();
        if (n == 0)
            continue; // the same cost for every bias
        r0.resize(std::max(r0.size(), n));
        slope.resize(std::max(slope.size(), n));
        for (std::size_t k = 0; k < n; ++k) {
            const Depression dep = depression(o.h + dh, cr[k].distance_mm, cr[k].half_along_mm);
            r0[k] = dep.beta - o.a0;
            slope[k] = dep.d_h * o.dh_dpitch - dep.d_g * o.dfoot_dpitch - 1.0;
        }
        auto &tot = total[std::size_t(c)];
        for (int j = 0; j < kBins; ++j) {
            const double b = -kMaxBiasRad + j * kStep;
            double best = tau2;
            for (std::size_t k = 0; k < n; ++k) {
                const double r = r0[k] + slope[k] * b;
                best = std::min(best, r * r);
            }
            tot[std::size_t(j)] += best;
        }
    }
    Profile p;
    p.degree = both(0);
    if (cost)
        *cost = 0.0;
    for (int c = 0; c < 2; ++c) {
        if (!pb.present[std::size_t(c)])
            continue;
        const auto &tot = total[std::size_t(c)];
        int best = 0;
        for (int j = 1; j < kBins; ++j)
            if (tot[std::size_t(j)] < tot[std::size_t(best)])
                best = j;
        p.coef[std::size_t(c)] = Vec::Constant(1, -kMaxBiasRad + best * kStep);
        if (cost)
            *cost += tot[std::size_t(best)];
    }
    p.valid = true;
    return p;
}

// Iterative association and robust linear fit for fixed placements and height offset:
// iteratively reweighted least squares with Cauchy weights whose scale shrinks from a degree (a
// 5-degree nonlinear servo error is not captured by the starting constant bias) to the final
// scale. Smooth weights keep the cost continuous for the placement search around it.
InnerResult solveInner(const Problem &pb, const CrossingCache &cache, const Pose &pose, const Degrees &degree,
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
            assoc[i] = associate(cache, o, pose, evalProfile(pb, current, camIndex(o.camera), o.q));
            ks[i] = assoc[i].k;
            if (assoc[i].k >= 0 && !(holdout && (*holdout)[i])) {
                const double z = assoc[i].r / tau;
                weight[i] = 1.0 / (1.0 + z * z);
            }
        }
        const Degrees d = it == 0 ? capped(degree, 1) : degree;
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
        res.assoc[i] = associate(cache, o, pose, evalProfile(pb, current, camIndex(o.camera), o.q));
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
        res.cost += a.k < 0 ? cauchy(kUnassociatedRad) : cauchy(a.r);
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
// Joint refinement of placements, height offset and profile.

struct Estimate {
    std::vector<Placement> placements; ///< per sweep
    Pose pose;
    Profile profile;
};

struct Refined {
    Estimate est;
    double cost = std::numeric_limits<double>::infinity(); ///< at kCostScaleRad
    int iterations = 0;
    bool converged = false;
};

// Frames the given observations come from, each once, in order.
std::vector<int> framesOf(const Problem &pb, const std::vector<int> &rows)
{
    std::vector<int> out;
    for (int i : rows) {
        const int gf = pb.obs[std::size_t(i)].gf;
        if (out.empty() || out.back() != gf)
            out.push_back(gf);
    }
    out.erase(std::unique(out.begin(), out.end()), out.end());
    return out;
}

// Robust cost of an estimate (Cauchy of scale tau), re-associating every observation.
double robustCost(const Problem &pb, const CrossingCache &cache, const std::vector<int> &rows,
                  const Estimate &est, double tau, std::vector<Assoc> &assoc)
{
    double cost = 0.0;
    for (int i : rows) {
        const Obs &o = pb.obs[std::size_t(i)];
        const double corr = evalProfile(pb, est.profile, camIndex(o.camera), o.q);
        Assoc &a = assoc[std::size_t(i)];
        a = associate(cache, o, est.pose, corr);
        cost += cauchy(a.k < 0 ? kUnassociatedRad : a.r, tau);
    }
    // The mount's prior, as its rows weigh in the linearised system.
    for (int c = 0; c < 2; ++c)
        for (double v : {est.pose.roll[std::size_t(c)], est.pose.yaw[std::size_t(c)]})
            cost += (kMountPriorWeight * v / tau) * (kMountPriorWeight * v / tau);
    return cost;
}

// Columns of the joint system: per sweep (x, y, heading), the height offset, each swept
// camera's mount roll, the top camera's mount yaw when both cameras were swept (the heading
// carries the bottom's), then each swept camera's profile coefficients, and last, where the fy
// of calibrated lenses is free, each one's fy beyond its lens's.
struct JointLayout {
    Degrees per{0, 0};                  ///< coefficients per camera
    std::array<int, 2> roll_col{-1, -1}; ///< per camera, -1 absent
    std::array<int, 2> yaw_col{-1, -1};  ///< per camera, -1 not estimated
    int first_coef = 0;                  ///< the profile block's first column
    std::array<int, 2> coef_col{-1, -1}; ///< first coefficient column per camera, -1 absent
    std::array<int, 2> fy_col{-1, -1};   ///< per camera, -1 not estimated
    int cols = 0;
    int mount_cols = 0;                  ///< roll and yaw columns: prior rows below the data
};

// Whether a camera was swept through a lens whose fy has a standard error: its fy can be refined.
bool fyRefinable(const Problem &pb, int c)
{
    return pb.present[std::size_t(c)] && pb.lens_std[std::size_t(c)][0] > 0.0;
}

JointLayout jointLayout(const Problem &pb, const Profile &profile, bool free_fy = false)
{
    JointLayout l;
    l.per = {profile.degree[0] + 1, profile.degree[1] + 1};
    l.cols = int(3 * pb.sweeps->size()) + 1;
    for (int c = 0; c < 2; ++c)
        if (pb.present[std::size_t(c)])
            l.roll_col[std::size_t(c)] = l.cols++;
    if (pb.present[0] && pb.present[1])
        l.yaw_col[1] = l.cols++;
    l.first_coef = l.cols;
    l.mount_cols = l.first_coef - int(3 * pb.sweeps->size()) - 1;
    for (int c = 0; c < 2; ++c)
        if (pb.present[std::size_t(c)]) {
            l.coef_col[std::size_t(c)] = l.cols;
            l.cols += l.per[std::size_t(c)];
        }
    for (int c = 0; c < 2 && free_fy; ++c)
        if (fyRefinable(pb, c))
            l.fy_col[std::size_t(c)] = l.cols++;
    return l;
}

// Columns of the unknowns the fit takes as given but knows only to a standard error (linearise's
// `consider_cols`, the residuals' change per unit of each): each camera's lens fy, v0, u0 (px),
// then each camera's mount tilt and the bottom camera's mount yaw (rad).
constexpr int kTiltConsider = 6;
constexpr int kBottomYawConsider = 8;
constexpr int kConsiderCols = 9;
// What a Nao's camera mounts are known to, 1 sigma, beyond the nominal: their tilt and yaw.
constexpr double kMountToleranceRad = degToRad(1.0);

// The mounts' tilt errors the model leaves out, as columns of the residuals' change (from
// linearise's consider_cols) with their standard deviations: each camera's at the tolerance, or,
// where the tilts' difference is estimated, only their common part (both moved alike), at the
// tolerance of their mean.
std::vector<std::pair<Vec, double>> tiltErrors(const Problem &pb, const Mat &consider_cols)
{
    if (pb.tilt_difference)
        return {{consider_cols.col(kTiltConsider) + consider_cols.col(kTiltConsider + 1),
                 kMountToleranceRad / std::sqrt(2.0)}};
    return {{consider_cols.col(kTiltConsider), kMountToleranceRad},
            {consider_cols.col(kTiltConsider + 1), kMountToleranceRad}};
}

// The linearised system at est, one row per observation of `rows` (in order; zero for those not
// associated): derivatives of the angle residual by each sweep's (x, y, heading), the height
// offset and the observation's camera's profile coefficients (at coef_col, per[c] of them), and
// the residual in b. Rows are weighted by the Cauchy weight of scale tau, or by `weight` (per
// observation) when given. A has at least rows.size() rows and the columns of the estimate; rows
// beyond are left zero. Analytic in the height offset and the profile, central differences of
// the ray-line distances in the placement.
void linearise(const Problem &pb, const std::vector<int> &rows, const Estimate &est,
               const JointLayout &layout, const CrossingCache &cache,
               const std::vector<Assoc> &assoc, double tau, const std::vector<double> *weight,
               Mat &A, Vec &b, Mat *consider_cols = nullptr)
{
    const std::array<int, 2> &coef_col = layout.coef_col;
    const Degrees &per = layout.per;
    const std::size_t S = pb.sweeps->size();
    A.setZero();
    b.setZero();
    if (consider_cols)
        *consider_cols = Mat::Zero(A.rows(), kConsiderCols);
    for (std::size_t r = 0; r < rows.size(); ++r) {
        const std::size_t i = std::size_t(rows[r]);
        const Obs &o = pb.obs[i];
        const Assoc &a = assoc[i];
        if (a.k < 0)
            continue;
        const int c = camIndex(o.camera);
        const Crossing &cr = cache.per_frame[std::size_t(o.gf)][std::size_t(a.k)];
        const Element &el = pb.elements[std::size_t(cr.element)];
        const double t = (o.q - pb.centre[std::size_t(c)]) / pb.scale[std::size_t(c)];
        const double corr = evalProfile(pb, est.profile, c, o.q);
        const double moved = corr - est.pose.tilt[std::size_t(c)];
        const double h = o.h + est.pose.dh + o.dh_dpitch * moved;
        const double g = cr.distance_mm - o.dfoot_dpitch * moved + cr.d_bearing * bearingShift(o, est.pose);
        const Depression dep = depression(h, g, cr.half_along_mm);
        const double z = a.r / tau;
        const double sw = weight ? (*weight)[i] : 1.0 / std::sqrt(1.0 + z * z);
        const Eigen::Index row = Eigen::Index(r);
        // Placement: how the line's distance and apparent width along the ray move.
        const Placement &pl = est.placements[std::size_t(o.sweep)];
        for (int j = 0; j < 3; ++j) {
            const double step = j == 2 ? 1e-5 : 0.05;
            double val[2][2] = {{0, 0}, {0, 0}};
            bool ok = true;
            for (int side = 0; side < 2 && ok; ++side) {
                Placement p = pl;
                double *x = j == 0 ? &p.x_mm : j == 1 ? &p.y_mm : &p.heading_rad;
                *x += side == 0 ? step : -step;
                Eigen::Vector2d ro, rd;
                frameRay(pb, p, std::size_t(o.gf), ro, rd);
                double dist = 0.0, inc = 0.0;
                ok = crossElement(el, cr.root, ro, rd, false, dist, inc) &&
                     std::sin(inc) > 1e-3;
                val[side][0] = dist;
                val[side][1] = 0.5 * pb.line_width_mm / std::sin(inc);
            }
            if (!ok)
                continue;
            const double dg = (val[0][0] - val[1][0]) / (2 * step);
            const double dhalf = (val[0][1] - val[1][1]) / (2 * step);
            A(row, Eigen::Index(3 * std::size_t(o.sweep)) + j) = sw * (dep.d_g * dg + dep.d_half * dhalf);
        }
        A(row, Eigen::Index(3 * S)) = sw * dep.d_h;
        if (layout.roll_col[std::size_t(c)] >= 0)
            A(row, layout.roll_col[std::size_t(c)]) =
                sw * (dep.d_g * cr.d_bearing * o.bearing_droll - o.depression_droll);
        if (layout.yaw_col[std::size_t(c)] >= 0)
            A(row, layout.yaw_col[std::size_t(c)]) =
                sw * (dep.d_g * cr.d_bearing * o.bearing_dyaw - o.depression_dyaw);
        if (layout.fy_col[std::size_t(c)] >= 0)
            A(row, layout.fy_col[std::size_t(c)]) = -sw * o.depression_dfy;
        if (consider_cols) {
            // The residual's change per pixel of the camera's lens fy, v0 and u0, as columns.
            (*consider_cols)(row, 3 * c) = -sw * o.depression_dfy;
            (*consider_cols)(row, 3 * c + 1) = -sw * o.depression_dv0;
            (*consider_cols)(row, 3 * c + 2) = sw * (dep.d_g * cr.d_bearing * o.bearing_du0 - o.depression_du0);
        }
        const double dmove = dep.d_h * o.dh_dpitch - dep.d_g * o.dfoot_dpitch;
        if (consider_cols) {
            // The residual's change per radian of the camera's mount tilt: it turns the ray as the
            // profile's constant does but leaves the camera centre where it is (the model turns
            // the camera about the neck by the whole correction), so the centre's motion undone.
            (*consider_cols)(row, kTiltConsider + c) = -sw * dmove;
            // And per radian of the bottom camera's mount yaw, which the heading carries only on
            // average: about the head's vertical, it turns the ray by cos(tilt) / cos(tilt + pitch).
            if (c == 0)
                (*consider_cols)(row, kBottomYawConsider) = sw * (dep.d_g * cr.d_bearing * o.bearing_dyaw - o.depression_dyaw);
        }
        const double dcorr = dmove - 1.0;
        double tp = 1.0;
        for (int j = 0; j < per[std::size_t(c)]; ++j) {
            A(row, coef_col[std::size_t(c)] + j) = sw * dcorr * tp;
            tp *= t;
        }
        b(row) = -sw * a.r;
    }
    // The mount's prior, below the data rows when A has room for it.
    if (A.rows() >= Eigen::Index(rows.size()) + layout.mount_cols) {
        Eigen::Index row = Eigen::Index(rows.size());
        for (int c = 0; c < 2; ++c) {
            if (layout.roll_col[std::size_t(c)] >= 0) {
                A(row, layout.roll_col[std::size_t(c)]) = kMountPriorWeight;
                b(row++) = -kMountPriorWeight * est.pose.roll[std::size_t(c)];
            }
            if (layout.yaw_col[std::size_t(c)] >= 0) {
                A(row, layout.yaw_col[std::size_t(c)]) = kMountPriorWeight;
                b(row++) = -kMountPriorWeight * est.pose.yaw[std::size_t(c)];
            }
        }
    }
}

// Robust Levenberg-Marquardt over all unknowns at once: per sweep (x, y, heading), the height
// offset and the per-camera profile coefficients. Each iteration associates every point with the
// nearest predicted line and solves the Cauchy-weighted linearised system (IRLS) by QR; a step is
// kept only if the re-associated robust cost falls. The loss scale shrinks from 1.5 degrees (the
// start's constant bias misses a nonlinear 5-degree servo error by a degree) to the final scale,
// and the degree grows from 1, as a continuation that keeps the association in its basin. The
// Jacobian is analytic in the height offset and the profile and by central differences of the
// ray-line distances in the placement.
//
// `Continuation::Polish` takes an estimate already refined that way (on the coarse subsample, or
// before the mounts' tilts or the lenses' fy are set) and refines it at the final scale only.
// Widening the scale again smooths away the basin it is in: robot 32 inside the spl2012 centre
// circle, whose lateral offset and heading trade against each other through the circle, went
// from the coarse subsample's solution 1 mm from the truth (all-point cost 510 once polished) to
// one 21 mm off (534) that way, and the tilts' refinement did the same from the polished one.
// `Continuation::Narrow` starts at 0.4 degrees: fitExtrinsic runs it from each start beside the
// full one, for a basin the widest scales smooth away.
enum class Continuation { Anneal, Narrow, Polish };

Refined refine(const Problem &pb, const std::vector<int> &rows, Estimate est, const Degrees &degree,
               Continuation continuation = Continuation::Anneal)
{
    const std::size_t S = pb.sweeps->size();
    const double scales[] = {degToRad(1.5), degToRad(0.8), degToRad(0.4), degToRad(0.2),
                             kCostScaleRad};
    const std::size_t first_scale = continuation == Continuation::Polish   ? std::size(scales) - 1
                                    : continuation == Continuation::Narrow ? 2
                                                                           : 0;
    const std::vector<int> frames = framesOf(pb, rows);
    CrossingCache cache, trial_cache;
    std::vector<Assoc> assoc(pb.obs.size()), trial_assoc(pb.obs.size());
    Refined out;
    fillCrossings(pb, est.placements, frames, cache);
    for (std::size_t si = first_scale; si < std::size(scales); ++si) {
        const double tau = scales[si];
        const bool last = si + 1 == std::size(scales);
        est.profile = withDegree(pb, est.profile, si == 0 ? capped(degree, 1) : degree);
        const JointLayout layout = jointLayout(pb, est.profile);
        const Degrees &per = layout.per;
        const std::array<int, 2> &coef_col = layout.coef_col;
        const int cols = layout.cols;
        // Data rows, the mount's prior rows, the damping rows.
        const Eigen::Index m = Eigen::Index(rows.size()) + layout.mount_cols;
        Mat A(m + cols, cols);
        Vec b(A.rows());
        double cost = robustCost(pb, cache, rows, est, tau, assoc);
        double lambda = 1e-4;
        bool done = false;
        for (int it = 0; it < (last ? 40 : 12) && !done; ++it) {
            ++out.iterations;
            linearise(pb, rows, est, layout, cache, assoc, tau, nullptr, A, b);
            Vec norms(cols);
            for (Eigen::Index j = 0; j < cols; ++j)
                norms(j) = std::max(A.col(j).head(m).norm(), 1e-12);
            bool accepted = false;
            while (!accepted && lambda < 1e8) {
                // Damping rows sqrt(lambda) * diag(column norms) below the data rows.
                for (Eigen::Index j = 0; j < cols; ++j) {
                    A.row(m + j).setZero();
                    A(m + j, j) = std::sqrt(lambda) * norms(j);
                }
                const Vec step = A.householderQr().solve(b);
                Estimate trial = est;
                for (std::size_t s = 0; s < S; ++s) {
                    trial.placements[s].x_mm += step(Eigen::Index(3 * s));
                    trial.placements[s].y_mm += step(Eigen::Index(3 * s + 1));
                    trial.placements[s].heading_rad += step(Eigen::Index(3 * s + 2));
                }
                trial.pose.dh += step(Eigen::Index(3 * S));
                bool mount_ok = true;
                for (int c = 0; c < 2; ++c) {
                    if (layout.roll_col[std::size_t(c)] >= 0)
                        trial.pose.roll[std::size_t(c)] += step(layout.roll_col[std::size_t(c)]);
                    if (layout.yaw_col[std::size_t(c)] >= 0)
                        trial.pose.yaw[std::size_t(c)] += step(layout.yaw_col[std::size_t(c)]);
                    mount_ok = mount_ok && std::abs(trial.pose.roll[std::size_t(c)]) <= kMaxMountRad &&
                               std::abs(trial.pose.yaw[std::size_t(c)]) <= kMaxMountRad;
                }
                for (int c = 0; c < 2; ++c)
                    if (coef_col[std::size_t(c)] >= 0)
                        trial.profile.coef[std::size_t(c)] += step.segment(coef_col[std::size_t(c)], per[std::size_t(c)]);
                double trial_cost = std::numeric_limits<double>::infinity();
                if (std::abs(trial.pose.dh) <= 60.0 && mount_ok) {
                    fillCrossings(pb, trial.placements, frames, trial_cache);
                    trial_cost = robustCost(pb, trial_cache, rows, trial, tau, trial_assoc);
                }
                if (trial_cost < cost) {
                    accepted = true;
                    const double gain = cost - trial_cost;
                    est = trial;
                    std::swap(cache, trial_cache);
                    std::swap(assoc, trial_assoc);
                    cost = trial_cost;
                    lambda = std::max(lambda / 4.0, 1e-9);
                    // Small enough: well below what the data can resolve.
                    bool small = std::abs(step(Eigen::Index(3 * S))) < 0.01;
                    for (std::size_t s = 0; s < S && small; ++s)
                        small = std::abs(step(Eigen::Index(3 * s))) < 0.01 &&
                                std::abs(step(Eigen::Index(3 * s + 1))) < 0.01 &&
                                std::abs(step(Eigen::Index(3 * s + 2))) < 2e-6;
                    for (Eigen::Index j = Eigen::Index(3 * S) + 1; j < cols && small; ++j)
                        small = std::abs(step(j)) < 2e-6;
                    done = small || gain < 1e-9 * (1.0 + cost);
                } else {
                    lambda *= 8.0;
                }
            }
            if (!accepted)
                done = true; // no step lowers the cost: a minimum at this scale
        }
        if (last) {
            out.converged = done;
            out.cost = cost;
        }
    }
    out.est = est;
    return out;
}

// Covariance of placements, height offset and profile estimated together, from the final
// inliers: the joint least-squares problem linearised at the solution, clustered by frame like
// solveProfile's (a frame's lines share its encoder error). Columns as jointLayout lays them out:
// each sweep's x (mm), y (mm), heading (rad), the height offset (mm), then the profile
// coefficients (stacked as solveProfile stacks them). Profile and placement trade off (a few
// millimetres of placement are tenths of a degree at the steep end of a sweep), which the
// profile's own covariance, placement held fixed, leaves out. Empty when the joint system is
// singular or has too few frames.
Mat jointCovariance(const Problem &pb, const std::vector<int> &rows, const Estimate &est,
                    const CrossingCache &cache, const std::vector<Assoc> &assoc,
                    const std::vector<char> &inlier, Mat *lens_part = nullptr,
                    Mat *mount_part = nullptr)
{
    const JointLayout layout = jointLayout(pb, est.profile);
    const int cols = layout.cols;
    std::vector<double> weight(pb.obs.size(), 0.0);
    for (int i : rows)
        weight[std::size_t(i)] = inlier[std::size_t(i)] && assoc[std::size_t(i)].k >= 0 ? 1.0 : 0.0;
    // The data rows, the mount's prior rows and the servo's tie (the priors in the bread only:
    // they are not sampled).
    const int ties = tieApplies(pb) ? kTiePoints : 0;
    Mat A(Eigen::Index(rows.size()) + layout.mount_cols + ties, cols);
    Vec b(A.rows());
    Mat consider_cols;
    linearise(pb, rows, est, layout, cache, assoc, kCostScaleRad, &weight, A, b, &consider_cols);
    if (ties)
        tieRows(pb, layout.per, layout.coef_col, A, Eigen::Index(rows.size()) + layout.mount_cols);
    Vec norms = A.colwise().norm().transpose();
    for (Eigen::Index j = 0; j < cols; ++j)
        if (!(norms(j) > 1e-12))
            return {};
    const Mat As = A * norms.cwiseInverse().asDiagonal();
    Eigen::ColPivHouseholderQR<Mat> qr(As);
    if (qr.rank() < cols)
        return {};
    std::vector<int> frame_of_row;
    for (int i : rows)
        frame_of_row.push_back(pb.obs[std::size_t(i)].gf);
    frame_of_row.resize(std::size_t(A.rows()), -1);
    const Mat bread = inverseNormal(qr, norms);
    Mat cov = clusteredCovariance(A, b, frame_of_row, bread);
    if (cov.rows() != cols)
        return cov;
    Mat lens = Mat::Zero(cols, cols);
    // The lens is taken as given, but its fy, v0 and u0 are known only to their standard
    // errors: each, moved by its error, moves its camera's observations (the depressions; for
    // u0 the rays' bearing, where lines are met obliquely) and so the solution, by bread A^T
    // (the residuals' shift). Those moves, independent, add; except the two cameras' fy, which
    // the sweep ties (Problem::lens_fy_cov): their moves M per pixel add as M C M^T.
    for (int c = 0; c < 2; ++c)
        for (int j = 1; j < 3; ++j) {
            const double sd = pb.lens_std[std::size_t(c)][std::size_t(j)];
            if (!(sd > 0.0))
                continue;
            const Vec move = bread * (A.transpose() * (sd * consider_cols.col(3 * c + j)));
            lens += move * move.transpose();
        }
    Eigen::Matrix2d fy_cov;
    fy_cov << pb.lens_std[0][0] * pb.lens_std[0][0], pb.lens_fy_cov, pb.lens_fy_cov,
        pb.lens_std[1][0] * pb.lens_std[1][0];
    if (fy_cov.cwiseAbs().maxCoeff() > 0.0) {
        Mat fy_move(cols, 2);
        for (int c = 0; c < 2; ++c)
            fy_move.col(c) = bread * (A.transpose() * consider_cols.col(3 * c));
        lens += fy_move * fy_cov * fy_move.transpose();
    }
    if (lens_part)
        *lens_part = lens;
    // The same for the mounts' tilt and the bottom camera's yaw, at their tolerance: the model
    // leaves them out (each alone biases the profile by up to ~0.1 deg, docs/extrinsic.md). The
    // headings carry the bottom camera's yaw and the top camera's yaw is relative to it, by
    // definition: what that yaw moves there is not their error, except that the top's true
    // relative yaw moves the other way by all of it.
    Mat mount = Mat::Zero(cols, cols);
    for (const auto &[col, sd] : tiltErrors(pb, consider_cols)) {
        if (!(col.squaredNorm() > 0.0))
            continue;
        const Vec move = bread * (A.transpose() * (sd * col));
        mount += move * move.transpose();
    }
    if (consider_cols.col(kBottomYawConsider).squaredNorm() > 0.0) {
        Vec move = bread * (A.transpose() * (kMountToleranceRad * consider_cols.col(kBottomYawConsider)));
        for (std::size_t s = 0; s < pb.sweeps->size(); ++s)
            move(Eigen::Index(3 * s + 2)) = 0.0;
        if (layout.yaw_col[1] >= 0)
            move(layout.yaw_col[1]) += kMountToleranceRad;
        mount += move * move.transpose();
    }
    if (mount_part)
        *mount_part = mount;
    return cov + lens + mount;
}

// The calibrated lenses' fy as the sweep's frames see it, each frame alone: rows at different
// distances in one frame are spread by fy, which no error a frame's rows share can mimic. The
// inliers' linearised system at est, with each camera's fy free and each frame's mean taken out
// of its rows: a frame's own offset (its encoder's error, and with it the profile) drops out; the
// placement, height and mounts stay, as they shape the spread too. Not the whole system: there
// the encoder's error is both in the reading the profile is taken at and in the depression it is
// compared with, and that correlation drives the cameras' common fy with the height far off
// (robot 16 through its true lens: +30 px and -18 mm; noise-free 0.5 +- 0.3 px). Each mount's
// tilt, which the model leaves out (it turns the camera about its own centre, not the neck's
// axis, so the camera stands 1-2 mm per degree elsewhere), changes the spread too: it is in the
// variance at its tolerance (robot 13, tilts 1.3 and -1.5 deg: fy +6.8 and +5.2 px; only their
// common part where the tilts' difference is estimated, tiltErrors), and so are the lens's v0
// and u0 at their standard errors. Each camera's shift (px beyond est's) and variance, clustered
// by frame; variance 0 where the frames cannot tell.
struct SweepFyEstimate {
    std::array<double, 2> shift{0.0, 0.0};
    std::array<double, 2> var{0.0, 0.0};
    std::array<double, 2> var_frames{0.0, 0.0}; ///< the frames' scatter alone
    double cov = 0.0; ///< between the two cameras' shifts, where both are estimated
};

// Jackknife over the field's elements of the two cameras' fy shifts (at: their columns in Ak, -1
// where not estimated): each element's rows left out in turn, the system solved again, the
// covariance of the solutions times (n - 1) / n. Zero with fewer than three elements seen.
Eigen::Matrix2d lineJackknife(const Problem &pb, const std::vector<int> &rows, const CrossingCache &cache,
                              const std::vector<Assoc> &assoc, const std::vector<double> &weight, const Mat &Ak,
                              const Vec &norms, const Vec &b, const std::array<Eigen::Index, 2> &at)
{
    std::map<int, std::vector<Eigen::Index>> rows_of_element;
    for (std::size_t r = 0; r < rows.size(); ++r) {
        const std::size_t i = std::size_t(rows[r]);
        if (weight[i] > 0.0 && assoc[i].k >= 0)
            rows_of_element[cache.per_frame[std::size_t(pb.obs[i].gf)][std::size_t(assoc[i].k)].element].push_back(
                Eigen::Index(r));
    }
    std::vector<Eigen::Vector2d> left_out;
    for (const auto &[element, rs] : rows_of_element) {
        Mat A = Ak;
        Vec rhs = b;
        for (Eigen::Index r : rs) {
            A.row(r).setZero();
            rhs(r) = 0.0;
        }
        const Eigen::ColPivHouseholderQR<Mat> qr(A * norms.cwiseInverse().asDiagonal());
        if (qr.rank() < A.cols())
            continue;
        const Vec x = norms.cwiseInverse().asDiagonal() * qr.solve(rhs);
        left_out.emplace_back(at[0] >= 0 ? x(at[0]) : 0.0, at[1] >= 0 ? x(at[1]) : 0.0);
    }
    Eigen::Matrix2d cov = Eigen::Matrix2d::Zero();
    const double n = double(left_out.size());
    if (n < 3.0)
        return cov;
    Eigen::Vector2d mean = Eigen::Vector2d::Zero();
    for (const Eigen::Vector2d &x : left_out)
        mean += x / n;
    for (const Eigen::Vector2d &x : left_out)
        cov += (n - 1.0) / n * (x - mean) * (x - mean).transpose();
    return cov;
}

SweepFyEstimate sweepFy(const Problem &pb, const std::vector<int> &rows, const Estimate &est,
                        const CrossingCache &cache, const std::vector<Assoc> &assoc,
                        const std::vector<char> &inlier)
{
    SweepFyEstimate out;
    const JointLayout layout = jointLayout(pb, est.profile, true);
    std::vector<double> weight(pb.obs.size(), 0.0);
    for (int i : rows)
        weight[std::size_t(i)] = inlier[std::size_t(i)] && assoc[std::size_t(i)].k >= 0 ? 1.0 : 0.0;
    Mat A(Eigen::Index(rows.size()) + layout.mount_cols, layout.cols);
    Vec b(A.rows());
    Mat consider;
    linearise(pb, rows, est, layout, cache, assoc, kCostScaleRad, &weight, A, b, &consider);
    // What the fit takes as given but knows only to a standard error, as columns beside the
    // unknowns, to be treated alike: each lens's v0 and u0 (a principal point moves the rows'
    // angles unevenly: through the distortion, and by their squares), each mount's tilt.
    const Eigen::Index given0 = A.cols();
    std::vector<double> given_std;
    A.conservativeResize(Eigen::NoChange, given0 + 4);
    for (int c = 0; c < 2; ++c)
        for (int j = 1; j < 3; ++j) {
            A.col(given0 + Eigen::Index(given_std.size())) = consider.col(3 * c + j);
            given_std.push_back(pb.lens_std[std::size_t(c)][std::size_t(j)]);
        }
    for (const auto &[col, sd] : tiltErrors(pb, consider)) {
        A.conservativeResize(Eigen::NoChange, A.cols() + 1);
        A.col(A.cols() - 1) = col;
        given_std.push_back(sd);
    }
    // Each frame's mean out of its rows; a frame of one row carries nothing.
    std::map<int, std::vector<Eigen::Index>> rows_of_frame;
    for (std::size_t r = 0; r < rows.size(); ++r)
        if (weight[std::size_t(rows[r])] > 0.0)
            rows_of_frame[pb.obs[std::size_t(rows[r])].gf].push_back(Eigen::Index(r));
    std::vector<int> frame_of_row(std::size_t(A.rows()), -1);
    for (const auto &[gf, rs] : rows_of_frame) {
        Vec mean_a = Vec::Zero(A.cols());
        double mean_b = 0.0;
        for (Eigen::Index r : rs) {
            mean_a += A.row(r).transpose() / double(rs.size());
            mean_b += b(r) / double(rs.size());
        }
        for (Eigen::Index r : rs) {
            A.row(r) -= mean_a.transpose();
            b(r) -= mean_b;
            if (rs.size() > 1)
                frame_of_row[std::size_t(r)] = gf;
        }
    }
    // The unknowns left: all but the profile's coefficients, which are the same for all rows of a
    // frame (they share its reading), and any the sweep does not touch.
    const int coef_end = layout.first_coef + layout.per[0] * int(pb.present[0]) + layout.per[1] * int(pb.present[1]);
    std::vector<Eigen::Index> kept;
    for (Eigen::Index j = 0; j < given0; ++j)
        if ((j < layout.first_coef || j >= coef_end) && A.col(j).squaredNorm() > 0.0)
            kept.push_back(j);
    Mat Ak(A.rows(), Eigen::Index(kept.size()));
    for (std::size_t k = 0; k < kept.size(); ++k)
        Ak.col(Eigen::Index(k)) = A.col(kept[k]);
    const Vec norms = Ak.colwise().norm().transpose();
    Eigen::ColPivHouseholderQR<Mat> qr(Ak * norms.cwiseInverse().asDiagonal());
    if (qr.rank() < Ak.cols())
        return out;
    const Mat bread = inverseNormal(qr, norms);
    const Vec step = bread * (Ak.transpose() * b);
    Mat cov = clusteredCovariance(Ak, b - Ak * step, frame_of_row, bread);
    if (cov.rows() != Ak.cols())
        return out;
    for (std::size_t k = 0; k < given_std.size(); ++k) {
        const Vec move = bread * (Ak.transpose() * (given_std[k] * A.col(given0 + Eigen::Index(k))));
        cov += move * move.transpose();
    }
    std::array<Eigen::Index, 2> at{-1, -1};
    for (std::size_t c = 0; c < 2; ++c) {
        const auto it = std::find(kept.begin(), kept.end(), Eigen::Index(layout.fy_col[c]));
        if (layout.fy_col[c] < 0 || it == kept.end())
            continue;
        at[c] = Eigen::Index(it - kept.begin());
        out.shift[c] = step(at[c]);
        out.var[c] = std::max(0.0, cov(at[c], at[c]));
    }
    if (at[0] >= 0 && at[1] >= 0)
        out.cov = cov(at[0], at[1]);
    // What the frames share beyond their encoder's error is not in that variance: a line whose
    // paint the model places a little off, or a circle seen where its curvature matters, pulls
    // fy the same way in every frame that sees it. So the field's elements are also left out
    // one at a time (a jackknife over the lines), and each camera's variance is the larger of
    // the two. Rendered robots 31-38 (spl2012) and f1-f8 (spl2020) at five stations through
    // lenses from two radial sweeps: the sweep's fy error in its standard errors had an RMS of
    // 4.3 (12 of 80 beyond 3), 3.0 with the lines left out (8, each beyond the five standard
    // errors at which the sweep is not used); robot f5 inside the spl2020 centre circle, +5.1 px
    // at 1.0 px from the frames, 2.9 px with the lines (leaving one out moved it by up to 2.4 px).
    // The rows keep their frames' means taken with every line: a line left out still counts in
    // them, so this is if anything short of the spread.
    out.var_frames = out.var;
    const Eigen::Matrix2d by_frame = (Eigen::Matrix2d() << out.var[0], out.cov, out.cov, out.var[1]).finished();
    const Eigen::Matrix2d by_line = lineJackknife(pb, rows, cache, assoc, weight, Ak, norms, b, at);
    for (std::size_t c = 0; c < 2; ++c)
        if (at[c] >= 0)
            out.var[c] = std::max(out.var[c], by_line(Eigen::Index(c), Eigen::Index(c)));
    if (at[0] >= 0 && at[1] >= 0) {
        // The correlation of whichever says more, so that the pair stays a covariance.
        const Eigen::Matrix2d &m = by_line.trace() > by_frame.trace() ? by_line : by_frame;
        const double denom = std::sqrt(m(0, 0) * m(1, 1));
        out.cov = denom > 0.0 ? m(0, 1) / denom * std::sqrt(out.var[0] * out.var[1]) : 0.0;
    }
    return out;
}

// A covariance's upper triangle row by row, with the diagonal exactly the standard errors'
// squares and no correlation beyond 1, as the configuration's reader demands
// (PitchProfile::covariance): rounding must not make a fit's own output unreadable.
std::vector<double> upperTriangle(const Mat &cov)
{
    std::vector<double> out;
    const auto variance = [&](Eigen::Index i) {
        const double sd = std::sqrt(std::max(0.0, cov(i, i)));
        return sd * sd;
    };
    for (Eigen::Index i = 0; i < cov.rows(); ++i)
        for (Eigen::Index j = i; j < cov.cols(); ++j) {
            if (i == j) {
                out.push_back(variance(i));
            } else {
                const double bound = std::sqrt(variance(i) * variance(j));
                out.push_back(std::clamp(0.5 * (cov(i, j) + cov(j, i)), -bound, bound));
            }
        }
    return out;
}

PitchProfile toConfigProfile(const Problem &pb, const Profile &p, int cam, const Mat &cov,
                             int col_offset, double dh, double rms_mm, int points, int outliers)
{
    PitchProfile out;
    out.form = PitchProfile::Form::AngleCorrection;
    out.degree = p.degree[std::size_t(cam)];
    out.centre_rad = pb.centre[std::size_t(cam)];
    out.scale_rad = pb.scale[std::size_t(cam)];
    const Vec &c = p.coef[std::size_t(cam)];
    out.coefficients.assign(c.data(), c.data() + c.size());
    out.std_errors.resize(out.coefficients.size(), 0.0);
    if (cov.rows() >= col_offset + c.size()) {
        for (Eigen::Index j = 0; j < c.size(); ++j)
            out.std_errors[std::size_t(j)] = std::sqrt(std::max(0.0, cov(col_offset + j, col_offset + j)));
        out.covariance = upperTriangle(cov.block(col_offset, col_offset, c.size(), c.size()));
    }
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
    out.profile.covariance = upperTriangle(cov);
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

// More pitch-sweep frames than this without a line on the centre column fail the measurement
// (good stations leave out 5-30 %: the steepest views of the feet and the ones above the far
// lines).
constexpr double kMaxBlindFrameFraction = 0.6;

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

    // Frames are decoded and scanned in parallel, each into its own slot, and merged in frame
    // order: the measurement does not depend on the thread count.
    struct Slot {
        SweepFrame frame;
        std::string error;
    };
    std::vector<Slot> slots(indices.size());
    std::atomic<int> done{0};
    std::mutex progress_mutex;
    parallelFor(int(indices.size()), [&](int k) {
        const int idx = indices[std::size_t(k)];
        Slot &slot = slots[std::size_t(k)];
        const FrameInfo &info = set.frames[std::size_t(idx)];
        auto image = set.loadBgr(info);
        if (!image) {
            slot.error = image.message();
            return;
        }
        const CameraModel &lens = lenses.lens(info.camera);
        const Intrinsics &in = lens.intrinsics();
        if (in.width != info.width || in.height != info.height) {
            slot.error = set.dir + ": " + info.file + " is " + std::to_string(info.width) + "x" +
                         std::to_string(info.height) + " but the camera model is " +
                         std::to_string(in.width) + "x" + std::to_string(in.height);
            return;
        }
        const CameraView view(lens, robotFromCamera(nominal, info.camera, info.head));
        // The same lens with fy, then v0, a little larger and smaller: each row's angle change
        // per pixel of either.
        std::array<CameraModel, 6> moved; // fy +, fy -, v0 +, v0 -, u0 +, u0 -
        for (int j = 0; j < 6; ++j) {
            Intrinsics m = in;
            (j < 2 ? m.fy : j < 4 ? m.v0 : m.u0) += j % 2 == 0 ? kLensStepPx : -kLensStepPx;
            moved[std::size_t(j)] = CameraModel(m, lens.distortion());
        }
        LineScanOptions opt;
        opt.width_tolerance = 3.5;
        // The SPL line width, only as a loose expectation (a factor 3.5 either way is accepted).
        opt.expected_width_px = lineWidthOnColumn(view, in.u0, kSplLineWidthMm);
        SweepFrame &sf = slot.frame;
        sf.frame = idx;
        sf.camera = info.camera;
        sf.reading = info.head;
        sf.camera_height_mm = info.camera_height_mm;
        sf.foot_robot_mm = view.robotFromCamera().translation().head<2>();
        // The distorted image's centre column u0 is the ideal centre column: the radial models
        // move a pixel along its radius, so u = u0 stays u0.
        for (const LineCrossingPx &c : scanColumnForLines(*image, in.u0, opt)) {
            const Eigen::Vector2d px(in.u0, c.v_px);
            auto angle = pixelAngleBelowAxisRad(lens, px);
            std::array<double, 4> a{};
            bool ok = bool(angle);
            for (std::size_t j = 0; j < 4 && ok; ++j) {
                auto m = pixelAngleBelowAxisRad(moved[j], px);
                ok = bool(m);
                if (ok)
                    a[j] = *m;
            }
            // u0: the same pixel through the lens with its centre moved, in the robot frame.
            std::array<Eigen::Vector3d, 2> ray;
            for (std::size_t j = 0; j < 2 && ok; ++j) {
                auto rj = CameraView(moved[4 + j], view.robotFromCamera()).rayInRobot(px);
                ok = bool(rj);
                if (ok)
                    ray[j] = *rj;
            }
            if (!ok)
                continue;
            sf.v_px.push_back(c.v_px);
            sf.pixel_angle_rad.push_back(*angle);
            sf.pixel_angle_dfy.push_back((a[0] - a[1]) / (2 * kLensStepPx));
            sf.pixel_angle_dv0.push_back((a[2] - a[3]) / (2 * kLensStepPx));
            sf.ray_bearing_du0.push_back((rayBearing(ray[0]) - rayBearing(ray[1])) / (2 * kLensStepPx));
            sf.ray_depression_du0.push_back((rayDepression(ray[0]) - rayDepression(ray[1])) / (2 * kLensStepPx));
        }
        const int n = ++done;
        if (progress) {
            std::lock_guard<std::mutex> lock(progress_mutex);
            progress(n, int(indices.size()));
        }
    });
    for (Slot &slot : slots) {
        if (!slot.error.empty())
            return makeError(slot.error);
        if (slot.frame.v_px.empty())
            ++m.frames_without_lines;
        else
            m.frames.push_back(std::move(slot.frame));
    }
    // Most frames blind: the view ahead is blocked (random robot 42 had another robot 0.5 m in
    // front: 397 of 451 frames showed no line, and the profile came out known to +-5 deg), or the
    // placement looks at bare carpet. A fit from the rest would be written as if it were one.
    if (m.frames_without_lines > kMaxBlindFrameFraction * double(indices.size()))
        return makeError(set.dir + ": " + std::to_string(m.frames_without_lines) + " of " +
                         std::to_string(indices.size()) +
                         " pitch-sweep frames show no field line on the centre column: is the view "
                         "ahead blocked (another robot, a person) or the robot facing bare carpet? "
                         "Clear the view and sweep again (hmanager-cli advise ranks placements)");
    if (m.frames_without_lines > 0)
        m.warnings.push_back(std::to_string(m.frames_without_lines) + " of " +
                             std::to_string(indices.size()) +
                             " pitch-sweep frames show no field line on the centre column");
    return m;
}

std::string profileDegrees(const ExtrinsicFit &fit)
{
    std::string out;
    for (CameraId cam : {CameraId::Bottom, CameraId::Top})
        if (const auto &p = cam == CameraId::Top ? fit.top : fit.bottom)
            out += ", " + toString(cam) + " degree " + std::to_string(p->degree);
    return out;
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
    pb.line_width_mm = field.lineWidthMm();
    for (const auto &cam : options.lens_std_px)
        for (double sd : cam)
            if (!(sd >= 0.0) || !std::isfinite(sd))
                return makeError("extrinsic fit: a lens standard error of " + fmt(sd) +
                                 " px is not a non-negative number");
    pb.lens_std = options.lens_std_px;
    if (!(options.servo_tie_slope_std >= 0.0) || !std::isfinite(options.servo_tie_slope_std))
        return makeError("extrinsic fit: the servo tie's standard deviation " +
                         fmt(options.servo_tie_slope_std) + " is not a non-negative number");
    pb.tie_slope_std = options.servo_tie_slope_std;
    for (const FieldLine &l : field.lines()) {
        Element e;
        e.a = l.a;
        e.e = l.b - l.a;
        e.length_mm = e.e.norm();
        if (e.length_mm <= 0.0)
            continue;
        pb.elements.push_back(e);
        pb.names.push_back(l.name);
    }
    for (const FieldCircle &c : field.circles()) {
        Element e;
        e.circle = true;
        e.a = c.centre;
        e.radius_mm = c.radius_mm;
        pb.elements.push_back(e);
        pb.names.push_back(c.name);
    }
    for (std::size_t s = 0; s < sweeps.size(); ++s) {
        for (std::size_t f = 0; f < sweeps[s].frames.size(); ++f) {
            const SweepFrame &fr = sweeps[s].frames[f];
            const int gf = int(pb.frames.size());
            pb.frames.push_back({int(s), fr.foot_robot_mm, fr.reading.yaw_rad});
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
            // The centre column's rays turned by the mount's roll and yaw, by central differences
            // of the nominal chain.
            constexpr double kTurn = 1e-4;
            std::array<Eigen::Matrix3d, 4> turned; // roll +, roll -, yaw +, yaw -
            for (int j = 0; j < 4; ++j) {
                HeadGeometry g = nominal;
                CameraMount &m = fr.camera == CameraId::Top ? g.top : g.bottom;
                (j < 2 ? m.roll_rad : m.yaw_rad) += j % 2 == 0 ? kTurn : -kTurn;
                turned[std::size_t(j)] = robotFromCamera(g, fr.camera, fr.reading).linear();
            }
            for (std::size_t k = 0; k < fr.v_px.size(); ++k) {
                Obs o{int(s), int(f), gf, fr.camera, fr.reading.pitch_rad,
                      fr.reading.pitch_rad + nominal.mount(fr.camera).tilt_rad + fr.pixel_angle_rad[k],
                      fr.camera_height_mm, dz, dx};
                const Eigen::Vector3d ray(0.0, std::tan(fr.pixel_angle_rad[k]), 1.0); // optical frame
                std::array<Eigen::Vector3d, 4> r;
                for (std::size_t j = 0; j < 4; ++j)
                    r[j] = turned[j] * ray;
                o.bearing_droll = (rayBearing(r[0]) - rayBearing(r[1])) / (2 * kTurn);
                o.depression_droll = (rayDepression(r[0]) - rayDepression(r[1])) / (2 * kTurn);
                o.bearing_dyaw = (rayBearing(r[2]) - rayBearing(r[3])) / (2 * kTurn);
                o.depression_dyaw = (rayDepression(r[2]) - rayDepression(r[3])) / (2 * kTurn);
                if (k < fr.pixel_angle_dfy.size() && k < fr.pixel_angle_dv0.size() &&
                    k < fr.ray_bearing_du0.size() && k < fr.ray_depression_du0.size()) {
                    o.depression_dfy = fr.pixel_angle_dfy[k];
                    o.depression_dv0 = fr.pixel_angle_dv0[k];
                    o.bearing_du0 = fr.ray_bearing_du0[k];
                    o.depression_du0 = fr.ray_depression_du0[k];
                }
                pb.obs.push_back(o);
            }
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
    const int search_degree = std::min(max_degree, 3);
    std::vector<int> all_rows(pb.obs.size());
    std::iota(all_rows.begin(), all_rows.end(), 0);
    // The coarse stages see every k-th frame of each sweep, at most 60 frames a sweep: enough to
    // rank placements and pick basins, and the cost of a fit no longer grows with the sweep.
    std::vector<std::vector<int>> sub_rows(S), sub_frames(S);
    std::vector<int> coarse_rows;
    {
        std::vector<int> frames_of_sweep(S, 0);
        for (const FrameGeo &g : pb.frames)
            ++frames_of_sweep[std::size_t(g.sweep)];
        std::vector<int> seen(S, 0);
        int last_gf = -1;
        bool keep = false;
        for (std::size_t i = 0; i < pb.obs.size(); ++i) {
            const Obs &o = pb.obs[i];
            const std::size_t s = std::size_t(o.sweep);
            if (o.gf != last_gf) {
                const int stride = (frames_of_sweep[s] + 59) / 60;
                keep = seen[s]++ % stride == 0;
                last_gf = o.gf;
                if (keep)
                    sub_frames[s].push_back(o.gf);
            }
            if (keep) {
                sub_rows[s].push_back(int(i));
                coarse_rows.push_back(int(i));
            }
        }
    }

    // 1. Coarse grid per sweep: placement candidates scored by the best constant bias.
    CrossingCache cache;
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
                    // Only this sweep's observations matter for its grid.
                    fillCrossings(pb, trial, sub_frames[s], cache);
                    double cost = 0.0;
                    biasScan(pb, cache, sub_rows[s], 0.0, degToRad(1.5), &cost);
                    if (cost < best) {
                        best = cost;
                        best_grid[s] = trial[s];
                    }
                    if (s == 0)
                        ranked.push_back({cost, trial[s]});
                }
    }
    // Heading and lateral offset can trade against each other; several starts guard against the
    // refinement settling in the wrong basin. Distinct starts: at least a third of the search
    // region apart.
    std::stable_sort(ranked.begin(), ranked.end(),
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

    // 2. Joint robust refinement of placements, height offset and profile from each start on the
    // coarse subsample; then on every point from the starts that stay competitive (the best, and
    // any other that reached a different optimum at a similar cost).
    // Two continuations from each start: the full one from 1.5 degrees, which a servo error the
    // start's constant bias misses by a degree needs, and a narrow one from 0.4 degrees, which
    // keeps a basin the wide scale smooths away. Robot 31 on spl2012 at (1000, -500, 150 deg),
    // through lenses from the radial plan with the rows between: all four starts annealed into a
    // basin 70 mm and 3 degrees to the side (all-point cost 393); the narrow continuation from two
    // of them found the true one (374, placement 3 mm off). The lower all-point cost decides.
    std::vector<Refined> coarse;
    for (const Placement &start : starts) {
        Estimate e;
        e.placements = best_grid;
        e.placements[0] = start;
        fillCrossings(pb, e.placements, framesOf(pb, coarse_rows), cache);
        e.profile = biasScan(pb, cache, coarse_rows, 0.0, degToRad(1.5));
        coarse.push_back(refine(pb, coarse_rows, e, both(search_degree)));
        coarse.push_back(refine(pb, coarse_rows, e, both(search_degree), Continuation::Narrow));
    }
    std::vector<std::size_t> order(coarse.size());
    std::iota(order.begin(), order.end(), 0);
    std::stable_sort(order.begin(), order.end(),
                     [&](std::size_t a, std::size_t b) { return coarse[a].cost < coarse[b].cost; });
    const bool subsampled = coarse_rows.size() < all_rows.size();
    Refined best_fit;
    int iterations = 0;
    for (const Refined &c : coarse)
        iterations += c.iterations;
    std::vector<Estimate> refined_from;
    for (std::size_t oi = 0; oi < order.size(); ++oi) {
        const Refined &c = coarse[order[oi]];
        if (oi > 0 && c.cost > 1.25 * coarse[order[0]].cost + 2.0)
            break;
        bool same = false;
        for (const Estimate &e : refined_from)
            for (std::size_t s = 0; s < S; ++s)
                same = same || (std::hypot(e.placements[s].x_mm - c.est.placements[s].x_mm,
                                           e.placements[s].y_mm - c.est.placements[s].y_mm) < 3.0 &&
                                std::abs(e.placements[s].heading_rad - c.est.placements[s].heading_rad) <
                                    degToRad(0.1));
        if (same)
            continue;
        refined_from.push_back(c.est);
        Refined r = subsampled ? refine(pb, all_rows, c.est, both(search_degree), Continuation::Polish) : c;
        if (subsampled)
            iterations += r.iterations;
        if (r.cost < best_fit.cost)
            best_fit = r;
    }
    // Every start failed (no finite cost, hence no placements): the readings cannot describe a
    // robot looking at the field, and what follows would index the placements it has not got.
    if (!(best_fit.cost < std::numeric_limits<double>::infinity()) ||
        best_fit.est.placements.size() != S)
        return makeError("extrinsic fit: no placement around the nominal one explains the line "
                         "points (no start of the search reached a finite cost); are the head "
                         "angles and camera heights of the sweep physical?");
    // Then the points seen where two paints crowd each other along the ray (markCrowdedPaint): each
    // point associated with a crowded crossing at the placement found is dropped, and the fit
    // refined again without them. The set stays fixed from here on, at the cost of an
    // unassociated point wherever the placement moves, so that no placement gains by crowding
    // the lines or spreading them. Robot 38 of markCrowdedPaint, without noise: placement 5.2 ->
    // 0.45 mm off, height 4.4 -> 0.02 mm, the sweep's fy 14 -> 1.6 +- 3.2 px.
    if (best_fit.cost < std::numeric_limits<double>::infinity()) {
        for (int gf : framesOf(pb, all_rows))
            fillFrame(pb, best_fit.est.placements[std::size_t(pb.frames[std::size_t(gf)].sweep)],
                      std::size_t(gf), cache.per_frame[std::size_t(gf)], true);
        for (int i : all_rows) {
            Obs &o = pb.obs[std::size_t(i)];
            const Assoc a = associate(cache, o, best_fit.est.pose,
                                      evalProfile(pb, best_fit.est.profile, camIndex(o.camera), o.q));
            if (a.k >= 0 && cache.per_frame[std::size_t(o.gf)][std::size_t(a.k)].crowded) {
                o.dropped = true;
                ++fit.crowded_points;
            }
        }
        if (fit.crowded_points > 0) {
            Refined r = refine(pb, all_rows, best_fit.est, both(search_degree), Continuation::Polish);
            iterations += r.iterations;
            if (r.cost < std::numeric_limits<double>::infinity())
                best_fit = r;
        }
    }
    // 2a. The mounts' tilts. Each camera's correction holds its mount's tilt, which turns the
    // camera about its own centre, beside the servo's error, which turns it about the neck and
    // moves it (1-2 mm per degree). The tilts' difference is where the two profiles differ
    // (tiltDifference); their common part is not seen apart from the servo's, so it stays at its
    // prior, 0, split evenly: each camera's tilt is +-half the difference. Refined twice, as the
    // profiles move with it. Robots 12-18 through their true lenses, three draws each: both
    // profiles within 0.1 deg in 21 of 21, against 19 (robot 13, tilts +1.3 and -1.5 deg: bottom
    // 0.160 -> 0.055 deg).
    if (options.split_mount_tilts && tieApplies(pb) && best_fit.cost < std::numeric_limits<double>::infinity()) {
        pb.tilt_difference = true;
        for (int pass = 0; pass < 2; ++pass) {
            const double d = tiltDifference(pb, best_fit.est.profile);
            Estimate e = best_fit.est;
            e.pose.tilt = {0.5 * d, -0.5 * d};
            best_fit = refine(pb, all_rows, e, both(search_degree), Continuation::Polish);
            iterations += best_fit.iterations;
        }
    }
    // 2b. Each calibrated lens's fy, which the sweep sees too (sweepFy), combined with the lens's
    // own by their covariances (the two come from different frames: independent); the placement is
    // refined again with fy there, and the combination's standard error is what the lens's fy
    // then adds to the covariance. Through lenses fitted from L-corner sweeps, robots 12-18 with
    // three noise draws each: both cameras' centre rays within 0.1 deg of the truth in 14 of 21
    // fits, against 6 of 21 with the lens's fy as given, 17 of 21 with the tilts split as well,
    // and 15 of 21 with the two cameras combined jointly (below; fy itself a fifth better,
    // docs/extrinsic.md).
    if (options.refine_lens_fy && best_fit.cost < std::numeric_limits<double>::infinity()) {
        if (fyRefinable(pb, 0) || fyRefinable(pb, 1)) {
            fillCrossings(pb, best_fit.est.placements, framesOf(pb, all_rows), cache);
            const InnerResult inner = solveInner(pb, cache, best_fit.est.pose, both(search_degree), best_fit.est.profile);
            const SweepFyEstimate sf =
                sweepFy(pb, all_rows, Estimate{best_fit.est.placements, best_fit.est.pose, inner.profile}, cache,
                        inner.assoc, inner.inlier);
            // The cameras the sweep can tell (variance above 0; else the lens's fy stays). The
            // sweep's two shifts share the placement and the height it takes them with, so they
            // go together (correlation about 0.99 on robots 12-18), while the two lenses' were
            // calibrated apart: combined as one linear system, x = L (L + S)^-1 s with
            // covariance L - L (L + S)^-1 L, which takes the lenses' common error from both
            // sources and the cameras' difference mostly from the sweep (fy error RMS 1.07 ->
            // 0.86 px through the fitted lenses, docs/extrinsic.md).
            std::vector<std::size_t> told;
            for (std::size_t c = 0; c < 2; ++c)
                if (sf.var[c] > 0.0)
                    told.push_back(c);
            const Eigen::Index n = Eigen::Index(told.size());
            Mat L = Mat::Zero(n, n), S(n, n);
            Vec shift(n);
            for (Eigen::Index i = 0; i < n; ++i) {
                const std::size_t c = told[std::size_t(i)];
                L(i, i) = pb.lens_std[c][0] * pb.lens_std[c][0];
                shift(i) = sf.shift[c];
                for (Eigen::Index j = 0; j < n; ++j)
                    S(i, j) = i == j ? sf.var[c] : sf.cov;
            }
            // How far apart the two are, in their combined standard errors, the sweep's from its
            // frames' scatter alone: the noise floor. Far apart, they are not combined at all, for
            // either camera (the sweep's two shifts go together): the lens calibration's fy
            // stays. Not the lines' spread: a lens far off (another camera's, 60 px) leaves the
            // sweep's linearised fy hundreds of px out, and its lines disagree as widely.
            Vec z(n);
            for (Eigen::Index i = 0; i < n; ++i)
                z(i) = shift(i) / std::sqrt(L(i, i) + sf.var_frames[told[std::size_t(i)]]);
            const bool disagree = n > 0 && z.cwiseAbs().maxCoeff() > kMaxFyDisagreementZ;
            const Mat gain = disagree ? Mat(Mat::Zero(n, n)) : Mat(L * (L + S).inverse());
            const Vec combined = gain * shift;
            const Mat combined_cov = L - gain * L;
            Estimate held = best_fit.est;
            for (Eigen::Index i = 0; i < n; ++i) {
                const std::size_t c = told[std::size_t(i)];
                fit.lens_fy_sweep_px[c] = sf.shift[c];
                fit.lens_fy_sweep_std_px[c] = std::sqrt(sf.var[c]);
                fit.lens_fy_sweep_frames_std_px[c] = std::sqrt(sf.var_frames[c]);
                fit.lens_fy_px[c] = combined(i);
                fit.lens_fy_std_px[c] = std::sqrt(std::max(0.0, combined_cov(i, i)));
                held.pose.fy[c] = fit.lens_fy_px[c];
                pb.lens_std[c][0] = fit.lens_fy_std_px[c];
                if (std::abs(z(i)) > 3.0)
                    fit.warnings.push_back(std::string(c == 1 ? "top" : "bottom") +
                                           " camera: the pitch sweep puts the lens's fy " + fmt(sf.shift[c], 2) +
                                           " px from the lens calibration's (" + fmt(z(i), 1) +
                                           " standard errors of the two, the sweep's from its frames); is "
                                           "the lens calibration this camera's? " +
                                           (disagree ? std::string("The lens calibration's fy is kept: this far apart, "
                                                                   "one of the two is wrong, and the sweep's rests on "
                                                                   "the lines it associated")
                                                     : "The fy in use moves by " + fmt(fit.lens_fy_px[c], 2) +
                                                           " px, the two combined by their errors") +
                                           " (the sweep's " + fmt(std::sqrt(sf.var[c]), 2) + " px)");
            }
            if (n == 2) {
                fit.lens_fy_sweep_cov_px2 = sf.cov;
                pb.lens_fy_cov = combined_cov(0, 1);
            }
            best_fit = refine(pb, all_rows, held, both(search_degree), Continuation::Polish);
            iterations += best_fit.iterations;
        }
    }
    const bool converged = best_fit.converged;
    const std::vector<Placement> placements = best_fit.est.placements;
    const Pose pose = best_fit.est.pose;
    const double dh = pose.dh;
    fillCrossings(pb, placements, framesOf(pb, all_rows), cache);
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
    const Profile start = biasScan(pb, cache, all_rows, dh, degToRad(1.5));
    const InnerResult base = solveInner(pb, cache, pose, both(search_degree), start);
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
        return cache.per_frame[std::size_t(o.gf)][std::size_t(a.k)].distance_mm;
    };
    const int lo_deg = options.degree ? *options.degree : 0;
    const int hi_deg = options.degree ? *options.degree : options.max_degree;
    const bool try_angle = !options.form || *options.form == PitchProfile::Form::AngleCorrection;
    const bool try_poly = !options.form || *options.form == PitchProfile::Form::Polynomial;
    // Held-out errors of one candidate, per camera: percent of distance (comparable between the
    // forms) and, for the angle form, the angle residual, summed per frame (a frame's lines share
    // its encoder error, so frames, not lines, are the independent samples).
    struct HeldOut {
        std::array<std::vector<double>, 2> pct;
        std::array<std::map<int, std::pair<double, int>>, 2> sq_by_frame; // frame -> (sum r^2, n)
    };
    // Mean squared held-out angle residual of a camera.
    auto angleMse = [](const std::map<int, std::pair<double, int>> &by_frame) {
        double sum = 0.0;
        int n = 0;
        for (const auto &[f, v] : by_frame) {
            sum += v.first;
            n += v.second;
        }
        return n > 0 ? sum / n : std::numeric_limits<double>::infinity();
    };
    std::map<int, HeldOut> angle_held; // by degree
    std::map<int, HeldOut> poly_held;
    for (int form = 0; form < 2; ++form) {
        if ((form == 0 && !try_angle) || (form == 1 && !try_poly))
            continue;
        for (int d = lo_deg; d <= hi_deg; ++d) {
            HeldOut h;
            bool feasible = true;
            for (int k = 0; k < folds && feasible; ++k) {
                std::vector<char> hold(pb.obs.size());
                for (std::size_t i = 0; i < pb.obs.size(); ++i)
                    hold[i] = fold_of[i] == k;
                if (form == 0) {
                    // One solve at degree d (both cameras, tied by the servo; placement and
                    // height fixed) serves both cameras' candidates.
                    const InnerResult r = solveInner(pb, cache, pose, both(d), base.profile, &hold);
                    if (!r.profile.valid || r.profile.degree != both(d)) {
                        feasible = false;
                        break;
                    }
                    for (std::size_t i = 0; i < pb.obs.size(); ++i) {
                        if (!hold[i] || !base.inlier[i])
                            continue;
                        const Obs &o = pb.obs[i];
                        const int c = camIndex(o.camera);
                        const double pred = o.a0 + evalProfile(pb, r.profile, c, o.q);
                        if (pred <= 0.0)
                            continue;
                        h.pct[std::size_t(c)].push_back(relErr((o.h + dh) / std::tan(pred), trueDist(i, base.assoc[i])));
                        const double res = crossingDepression(o, cache.per_frame[std::size_t(o.gf)][std::size_t(base.assoc[i].k)], pose, pred - o.a0) - pred;
                        auto &slot = h.sq_by_frame[std::size_t(c)][o.gf];
                        slot.first += res * res;
                        slot.second += 1;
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
                                h.pct[std::size_t(c)].push_back(relErr(evaluateProfilePolynomial(pf.profile, alpha[i]), dist[i]));
                    }
                }
            }
            if (!feasible || (h.pct[0].empty() && h.pct[1].empty()))
                continue;
            ProfileCandidate cand;
            cand.form = form == 0 ? PitchProfile::Form::AngleCorrection : PitchProfile::Form::Polynomial;
            cand.degree = d;
            std::vector<double> errs = h.pct[0];
            errs.insert(errs.end(), h.pct[1].begin(), h.pct[1].end());
            cand.cv_mean_pct = std::accumulate(errs.begin(), errs.end(), 0.0) / double(errs.size());
            cand.cv_max_pct = *std::max_element(errs.begin(), errs.end());
            if (form == 0)
                for (int c = 0; c < 2; ++c) {
                    const double mse = angleMse(h.sq_by_frame[std::size_t(c)]);
                    if (std::isfinite(mse))
                        cand.cv_rms_deg[std::size_t(c)] = radToDeg(std::sqrt(mse));
                }
            fit.candidates.push_back(cand);
            (form == 0 ? angle_held : poly_held)[d] = std::move(h);
        }
    }
    if (fit.candidates.empty())
        return makeError("extrinsic fit: no profile degree could be fitted; too few associated line "
                         "points (" + std::to_string(base.inliers) + ")");
    // The angle form, per camera: the degree with the lowest held-out mean squared angle
    // residual. (A "lowest degree within one standard error of the best" rule, tried on eight
    // random robots, picked degree 1-2 everywhere and missed the servo's wave at the ends of the
    // swept range by up to 0.24 degrees: the bias sits where few lines are, the noise everywhere.)
    Degrees angle_degrees = both(search_degree);
    bool have_angle = !angle_held.empty();
    if (have_angle) {
        for (int c = 0; c < 2; ++c) {
            if (!pb.present[std::size_t(c)])
                continue;
            int best_d = -1;
            double best_mse = std::numeric_limits<double>::infinity();
            for (const auto &[d, h] : angle_held) { // increasing degree: a tie keeps the lower
                const double mse = angleMse(h.sq_by_frame[std::size_t(c)]);
                if (mse < best_mse) {
                    best_mse = mse;
                    best_d = d;
                }
            }
            if (best_d < 0) {
                have_angle = false;
                break;
            }
            angle_degrees[std::size_t(c)] = best_d;
        }
    }
    // Degrees the held-out frames cannot tell from the chosen one: paired over the frames (each
    // frame's summed squared residual at both degrees), the mean difference is within two of its
    // standard errors. Where such profiles differ from the chosen one (the ends of the range)
    // that spread belongs in the correction's uncertainty (angleProfileStdRad).
    std::array<std::vector<int>, 2> rival_degrees;
    if (have_angle)
        for (int c = 0; c < 2; ++c) {
            if (!pb.present[std::size_t(c)])
                continue;
            const auto &chosen = angle_held[angle_degrees[std::size_t(c)]].sq_by_frame[std::size_t(c)];
            for (const auto &[d, h] : angle_held) {
                if (d == angle_degrees[std::size_t(c)])
                    continue;
                std::vector<double> delta;
                for (const auto &[f, v] : h.sq_by_frame[std::size_t(c)])
                    if (const auto it = chosen.find(f); it != chosen.end())
                        delta.push_back(v.first - it->second.first);
                if (delta.size() < 3)
                    continue;
                const double mean = std::accumulate(delta.begin(), delta.end(), 0.0) / double(delta.size());
                double ss = 0.0;
                for (double x : delta)
                    ss += (x - mean) * (x - mean);
                const double se = std::sqrt(ss / double(delta.size() - 1) / double(delta.size()));
                if (mean <= 2.0 * se)
                    rival_degrees[std::size_t(c)].push_back(d);
            }
        }
    // The polynomial form: the lowest degree whose held-out percent error is within 10 % of the
    // form's best.
    int poly_degree = -1;
    double poly_pct = std::numeric_limits<double>::infinity();
    {
        double best = std::numeric_limits<double>::infinity();
        for (const ProfileCandidate &c : fit.candidates)
            if (c.form == PitchProfile::Form::Polynomial)
                best = std::min(best, c.cv_mean_pct);
        for (const ProfileCandidate &c : fit.candidates)
            if (c.form == PitchProfile::Form::Polynomial && c.cv_mean_pct <= 1.10 * best) {
                poly_degree = c.degree;
                poly_pct = c.cv_mean_pct;
                break; // candidates are in increasing degree
            }
    }
    // The forms compete on percent of distance, the angle form at its per-camera degrees.
    double angle_pct = std::numeric_limits<double>::infinity();
    if (have_angle) {
        std::vector<double> errs;
        for (int c = 0; c < 2; ++c) {
            const auto &v = angle_held[angle_degrees[std::size_t(c)]].pct[std::size_t(c)];
            errs.insert(errs.end(), v.begin(), v.end());
        }
        if (!errs.empty())
            angle_pct = std::accumulate(errs.begin(), errs.end(), 0.0) / double(errs.size());
    }
    fit.form = angle_pct <= poly_pct || poly_degree < 0 ? PitchProfile::Form::AngleCorrection
                                                        : PitchProfile::Form::Polynomial;

    // 4. Final fits of both forms at their chosen degrees.
    const InnerResult fin = solveInner(pb, cache, pose, angle_degrees, base.profile, nullptr, true);
    if (!fin.profile.valid || fin.profile.degree != angle_degrees)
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
            r.residual_rad = a.r;
            r.true_distance_mm = trueDist(i, a);
            r.element = pb.names[std::size_t(cache.per_frame[std::size_t(o.gf)][std::size_t(a.k)].element)];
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

    // Many points left out: the fit explains the rest with a placement and profile that may be
    // wrong, and its standard errors cannot show it.
    for (int c = 0; c < 2; ++c) {
        const int all = pts[std::size_t(c)] + outl[std::size_t(c)];
        if (all > 0 && outl[std::size_t(c)] > kMaxOutlierFraction * all)
            fit.warnings.push_back(
                std::string(c == 1 ? "top" : "bottom") + " camera: " +
                std::to_string(outl[std::size_t(c)]) + " of " + std::to_string(all) +
                " line points (" + std::to_string(int(std::lround(100.0 * outl[std::size_t(c)] / all))) +
                " %) fit no field line and were left out; the profile may be off. Causes: a wrong "
                "lens (fit intrinsic first), misassociated lines (a placement far off its nominal, "
                "or few or ambiguous lines in view: hmanager-cli advise), lines hidden by robots");
    }

    // Lines the model predicts in view but the detector never found.
    {
        std::map<std::string, int> predicted;
        for (std::size_t s = 0, gf = 0; s < S; ++s)
            for (std::size_t f = 0; f < sweeps[s].frames.size(); ++f, ++gf) {
                const SweepFrame &fr = sweeps[s].frames[f];
                const int c = camIndex(fr.camera);
                const double axis = fr.reading.pitch_rad + nominal.mount(fr.camera).tilt_rad +
                                    evalProfile(pb, fin.profile, c, fr.reading.pitch_rad);
                for (const Crossing &cr : cache.per_frame[gf]) {
                    const double beta = std::atan2(fr.camera_height_mm + dh, cr.distance_mm);
                    // Inside the middle 80 % of a 43.7-degree vertical field of view.
                    if (std::abs(beta - axis) < degToRad(17.0))
                        predicted[pb.names[std::size_t(cr.element)]]++;
                }
            }
        for (const auto &[name, n] : predicted)
            if (n >= 4 && found[name] * 5 < n)
                fit.warnings.push_back("line '" + name + "' should be on the centre column in " +
                                       std::to_string(n) + " frames but was found in " +
                                       std::to_string(found[name]));
    }

    // Angle-correction profiles per camera, their errors with the placement's uncertainty.
    Mat joint_lens, joint_mount;
    const Mat joint = jointCovariance(pb, all_rows, Estimate{placements, pose, fin.profile}, cache,
                                      fin.assoc, fin.inlier, &joint_lens, &joint_mount);
    const JointLayout layout = jointLayout(pb, fin.profile);
    const int joint_first = layout.first_coef; // the profile block's first column
    Mat profile_cov, profile_lens_cov, profile_mount_cov;
    if (joint.rows() == joint_first + fin.covariance.rows()) {
        profile_cov = joint.bottomRightCorner(fin.covariance.rows(), fin.covariance.rows());
        profile_lens_cov = joint_lens.bottomRightCorner(fin.covariance.rows(), fin.covariance.rows());
        profile_mount_cov = joint_mount.bottomRightCorner(fin.covariance.rows(), fin.covariance.rows());
        // A column's standard error; 0 for an unknown not estimated (column -1).
        const auto sd = [&](int j) { return j >= 0 ? std::sqrt(std::max(0.0, joint(j, j))) : 0.0; };
        for (std::size_t k = 0; k < S; ++k)
            fit.placement_std.push_back({sd(int(3 * k)), sd(int(3 * k + 1)), sd(int(3 * k + 2))});
        fit.height_offset_std_mm = sd(int(3 * S));
        for (std::size_t c = 0; c < 2; ++c) {
            fit.mount_roll_std_rad[c] = sd(layout.roll_col[c]);
            fit.mount_yaw_std_rad[c] = sd(layout.yaw_col[c]);
        }
    }
    fit.mount_roll_rad = pose.roll;
    fit.mount_yaw_rad = pose.yaw;
    if (pb.tilt_difference) {
        fit.mount_tilt_rad = pose.tilt;
        fit.mount_tilt_std_rad = {kMountToleranceRad / std::sqrt(2.0), kMountToleranceRad / std::sqrt(2.0)};
    }
    if (profile_cov.rows() != fin.covariance.rows()) {
        profile_cov = fin.covariance;
        fit.warnings.push_back("the profile's standard errors hold the placement fixed (the joint "
                               "system of placement, height and profile is singular)");
    }
    int col = 0;
    for (int c = 0; c < 2; ++c) {
        if (!pb.present[std::size_t(c)])
            continue;
        const Eigen::Index n = fin.profile.degree[std::size_t(c)] + 1;
        if (profile_cov.rows() >= col + n)
            fit.angle_profile_covariance[std::size_t(c)] = profile_cov.block(col, col, n, n);
        if (profile_lens_cov.rows() >= col + n)
            fit.angle_profile_lens_covariance[std::size_t(c)] = profile_lens_cov.block(col, col, n, n);
        if (profile_mount_cov.rows() >= col + n)
            fit.angle_profile_mount_covariance[std::size_t(c)] = profile_mount_cov.block(col, col, n, n);
        double ss = 0.0;
        for (const SweepResidual &r : fit.residuals)
            if (!r.outlier && camIndex(r.camera) == c)
                ss += (r.fitted_distance_mm - r.true_distance_mm) * (r.fitted_distance_mm - r.true_distance_mm);
        const PitchProfile p = toConfigProfile(pb, fin.profile, c, profile_cov, col, dh,
                                               std::sqrt(ss / std::max(1, pts[std::size_t(c)])),
                                               pts[std::size_t(c)], outl[std::size_t(c)]);
        (c == 1 ? fit.top_angle : fit.bottom_angle) = p;
        col += fin.profile.degree[std::size_t(c)] + 1;
    }
    // The rival degrees' profiles, for the uncertainty.
    {
        std::set<int> degrees;
        for (const auto &v : rival_degrees)
            degrees.insert(v.begin(), v.end());
        for (int d : degrees) {
            const InnerResult r = solveInner(pb, cache, pose, both(d), base.profile);
            if (!r.profile.valid || r.profile.degree != both(d))
                continue;
            for (int c = 0; c < 2; ++c)
                if (std::find(rival_degrees[std::size_t(c)].begin(), rival_degrees[std::size_t(c)].end(), d) !=
                    rival_degrees[std::size_t(c)].end())
                    fit.angle_profile_rivals[std::size_t(c)].push_back(
                        toConfigProfile(pb, r.profile, c, Mat(), 0, dh, 0.0, 0, 0));
        }
    }
    // Polynomial (paper) profiles per camera.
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
    fit.degree = fit.bottom ? fit.bottom->degree : fit.top ? fit.top->degree : 0;

    // Top/bottom offset from the sweep: where both cameras' readings overlap, the difference of
    // their corrections (the mounts' tilts' difference) is the deviation from the nominal offset.
    if (fit.top_angle && fit.bottom_angle && readingsOverlap(pb)) {
        const double nominal_offset = nominal.bottom.tilt_rad - nominal.top.tilt_rad;
        fit.offset_pitch_rad = nominal_offset + tiltDifference(pb, fin.profile);
        fit.offset_pitch_std_rad = std::hypot(fit.top_angle->std_errors[0], fit.bottom_angle->std_errors[0]);
    }

    // Where the correction's standard error exceeds the accuracy a calibration aims at (0.1
    // degrees), say where and why: the sweep's own part usually at an end of the range, where
    // few lines were seen; the lens's part wherever its fy, v0 and u0 errors reach.
    for (CameraId cam : {CameraId::Bottom, CameraId::Top}) {
        const int c = camIndex(cam);
        if (const auto lens = angleProfileLensWorstStd(fit, cam); lens && lens->max_std_rad > degToRad(0.1))
            fit.warnings.push_back(toString(cam) + " camera: the lens's errors (fy +-" +
                                   fmt(pb.lens_std[std::size_t(c)][0], 2) + ", v0 +-" +
                                   fmt(pb.lens_std[std::size_t(c)][1], 2) + ", u0 +-" +
                                   fmt(pb.lens_std[std::size_t(c)][2], 2) + " px) alone put +-" +
                                   fmt(radToDeg(lens->max_std_rad), 2) +
                                   " deg into the pitch correction (at " +
                                   fmt(radToDeg(lens->at_reading_rad), 1) +
                                   " deg of head pitch); more views or landmarks in the lens "
                                   "calibration would pin it");
        const auto worst = angleProfileSweepWorstStd(fit, cam);
        if (!worst || worst->max_std_rad <= degToRad(0.1))
            continue;
        int near = 0;
        for (const SweepResidual &r : fit.residuals)
            near += !r.outlier && r.camera == cam && std::abs(r.reading_pitch_rad - worst->at_reading_rad) <= degToRad(1.0);
        fit.warnings.push_back(toString(cam) + " camera: the pitch correction is known to +-" +
                               fmt(radToDeg(worst->max_std_rad), 2) + " deg (one standard error) at " +
                               fmt(radToDeg(worst->at_reading_rad), 1) + " deg of head pitch, where " +
                               std::to_string(near) +
                               " line points lie within a degree; more frames there would pin it");
    }

    std::ostringstream why;
    why << (converged ? "placement search converged" : "placement search hit its iteration limit")
        << " after " << iterations << " iterations from " << starts.size() << " starts ("
        << refined_from.size() << " refined on all points); association "
        << (fin.stable ? "stable" : "still changing") << " after " << fin.iterations
        << " iterations; " << fit.candidates.size() << " form/degree candidates cross-validated over "
        << folds << " folds";
    fit.stop_reason = why.str();
    return fit;
}

namespace {

// The variance g^T C g of a linear function of a camera's angle-correction profile, given as its
// weights g of the coefficients (`weights` maps the profile to them), for a covariance of those
// coefficients; nothing when the fit has no profile or no such covariance for that camera.
std::optional<double> linearVariance(const ExtrinsicFit &fit, CameraId camera, const Eigen::MatrixXd &cov,
                                     const std::function<Eigen::VectorXd(const PitchProfile &)> &weights)
{
    const auto &profile = camera == CameraId::Top ? fit.top_angle : fit.bottom_angle;
    if (!profile || cov.rows() != Eigen::Index(profile->coefficients.size()) || cov.rows() == 0)
        return std::nullopt;
    const Eigen::VectorXd g = weights(*profile);
    return std::max(0.0, g.dot(cov * g));
}

// b(q)^T C b(q): the variance of the correction at a reading.
std::optional<double> coefficientVariance(const ExtrinsicFit &fit, CameraId camera,
                                          const Eigen::MatrixXd &cov, double reading_rad)
{
    return linearVariance(fit, camera, cov,
                          [&](const PitchProfile &p) { return profileBasis(p, reading_rad); });
}

// The spread of the degrees the held-out frames could not tell apart, for a value of the profile:
// the mean squared difference from the chosen profile's over them and it.
double rivalSpread(const ExtrinsicFit &fit, CameraId camera,
                   const std::function<double(const PitchProfile &)> &value)
{
    const auto &profile = camera == CameraId::Top ? fit.top_angle : fit.bottom_angle;
    const auto &rivals = fit.angle_profile_rivals[std::size_t(camIndex(camera))];
    const double here = value(*profile);
    double spread = 0.0;
    for (const PitchProfile &r : rivals)
        spread += (value(r) - here) * (value(r) - here);
    return spread / double(rivals.size() + 1);
}

} // namespace

double angleProfileStdRad(const ExtrinsicFit &fit, CameraId camera, double reading_rad)
{
    const auto var = coefficientVariance(
        fit, camera, fit.angle_profile_covariance[std::size_t(camIndex(camera))], reading_rad);
    if (!var)
        return 0.0;
    // The noise's part, and the spread of the rival degrees.
    return std::sqrt(*var + rivalSpread(fit, camera, [&](const PitchProfile &p) {
                         return evaluateProfilePolynomial(p, reading_rad);
                     }));
}

double angleProfileChangeStdRad(const ExtrinsicFit &fit, CameraId camera, double from_rad, double to_rad)
{
    // As angleProfileStdRad, of the change.
    const auto var = linearVariance(fit, camera, fit.angle_profile_covariance[std::size_t(camIndex(camera))],
                                    [&](const PitchProfile &p) -> Eigen::VectorXd {
                                        return profileBasis(p, to_rad) - profileBasis(p, from_rad);
                                    });
    if (!var)
        return 0.0;
    return std::sqrt(*var + rivalSpread(fit, camera, [&](const PitchProfile &p) {
                         return evaluateProfilePolynomial(p, to_rad) - evaluateProfilePolynomial(p, from_rad);
                     }));
}

double angleProfileLensStdRad(const ExtrinsicFit &fit, CameraId camera, double reading_rad)
{
    const auto var = coefficientVariance(
        fit, camera, fit.angle_profile_lens_covariance[std::size_t(camIndex(camera))], reading_rad);
    return var ? std::sqrt(*var) : 0.0;
}

double angleProfileMountStdRad(const ExtrinsicFit &fit, CameraId camera, double reading_rad)
{
    const auto var = coefficientVariance(
        fit, camera, fit.angle_profile_mount_covariance[std::size_t(camIndex(camera))], reading_rad);
    return var ? std::sqrt(*var) : 0.0;
}

namespace {

// The largest of a standard error over a camera's swept range, in 0.25-degree steps.
std::optional<ProfileUncertainty> worstOverRange(const ExtrinsicFit &fit, CameraId camera,
                                                 const std::function<double(double)> &std_at)
{
    const auto &profile = camera == CameraId::Top ? fit.top_angle : fit.bottom_angle;
    if (!profile || fit.angle_profile_covariance[std::size_t(camIndex(camera))].rows() == 0)
        return std::nullopt;
    ProfileUncertainty worst;
    const double lo = profile->min_alpha_rad, hi = profile->max_alpha_rad;
    const int steps = std::max(1, int(std::ceil((hi - lo) / degToRad(0.25))));
    for (int k = 0; k <= steps; ++k) {
        const double q = lo + (hi - lo) * k / steps;
        const double sd = std_at(q);
        if (sd > worst.max_std_rad)
            worst = {sd, q};
    }
    return worst;
}

} // namespace

std::optional<ProfileUncertainty> angleProfileWorstStd(const ExtrinsicFit &fit, CameraId camera)
{
    return worstOverRange(fit, camera, [&](double q) { return angleProfileStdRad(fit, camera, q); });
}

std::optional<ProfileUncertainty> angleProfileLensWorstStd(const ExtrinsicFit &fit, CameraId camera)
{
    return worstOverRange(fit, camera, [&](double q) { return angleProfileLensStdRad(fit, camera, q); });
}

std::optional<ProfileUncertainty> angleProfileMountWorstStd(const ExtrinsicFit &fit, CameraId camera)
{
    return worstOverRange(fit, camera, [&](double q) { return angleProfileMountStdRad(fit, camera, q); });
}

std::optional<ProfileUncertainty> angleProfileSweepWorstStd(const ExtrinsicFit &fit, CameraId camera)
{
    return worstOverRange(fit, camera, [&](double q) {
        const double all = angleProfileStdRad(fit, camera, q), lens = angleProfileLensStdRad(fit, camera, q),
                     mount = angleProfileMountStdRad(fit, camera, q);
        return std::sqrt(std::max(0.0, all * all - lens * lens - mount * mount));
    });
}

} // namespace hm
