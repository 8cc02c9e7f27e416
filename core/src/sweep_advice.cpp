#include "hm/core/sweep_advice.h"

#include "hm/core/capture_plan.h"
#include "hm/core/head_aiming.h"
#include "hm/core/units.h"
#include "sweep_limits.h"

#include <Eigen/Dense>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <limits>
#include <map>
#include <mutex>

namespace hm {

namespace {

// The offset's target (the 0.1 deg), and the share of it a station's predicted offset
// error may take before the advice looks for a second sweep to carry the bottom profile.
constexpr double kOffsetTargetRad = degToRad(0.1);
constexpr double kOffsetAdviceShare = 0.5;

// Line crossings a sweep's advice counts: near enough to be several pixels wide.
constexpr double kAdviceMinMm = 500.0;
constexpr double kAdviceMaxMm = 3500.0;

// The prediction's noise and priors: what the fit's own options and a standing Nao have.
constexpr double kPredictPixelNoisePx = 0.5;
constexpr double kPredictEncoderNoiseRad = degToRad(0.1);
constexpr double kPredictPlacementPriorMm = 200.0;
constexpr double kPredictHeadingPriorRad = degToRad(10.0);
constexpr double kPredictNeckPriorMm = 30.0;
constexpr double kPredictMountPriorRad = degToRad(2.0);
constexpr double kPredictProfilePriorRad = degToRad(5.0);
constexpr int kProfileTerms = 4; // cubic
// Unknowns: x, y, heading, neck height, bottom and top mount roll, top mount yaw, then each
// camera's profile terms.
constexpr int kPlacementX = 0, kPlacementY = 1, kHeading = 2, kNeck = 3, kRollBottom = 4,
              kRollTop = 5, kYawTop = 6, kProfileBottom = 7, kProfileTop = 7 + kProfileTerms;
constexpr int kUnknowns = 7 + 2 * kProfileTerms;

// Chebyshev terms at t in [-1, 1]: well conditioned over the range, unlike plain powers.
std::array<double, kProfileTerms> chebyshev(double t)
{
    std::array<double, kProfileTerms> T{};
    T[0] = 1.0;
    T[1] = t;
    for (int k = 2; k < kProfileTerms; ++k)
        T[std::size_t(k)] = 2.0 * t * T[std::size_t(k - 1)] - T[std::size_t(k - 2)];
    return T;
}

// A usable crossing along one bearing, with how its distance moves with the placement.
struct PredictedCrossing {
    double distance_mm = 0.0;
    Eigen::Vector3d d_distance = Eigen::Vector3d::Zero(); // per mm of x, y and per rad of heading
};

std::vector<PredictedCrossing> usableCrossings(const FieldModel &field, const Placement &placement,
                                               double bearing_rad)
{
    auto usable = [](const LineCrossing &c) {
        return c.distance_mm >= kMinCrossingMm && c.distance_mm <= kMaxCrossingMm &&
               c.incidence_rad >= kMinIncidenceRad;
    };
    constexpr double kStepMm = 1.0, kStepRad = 1e-4;
    std::array<Placement, 6> moved;
    for (Placement &m : moved)
        m = placement;
    moved[0].x_mm += kStepMm;
    moved[1].x_mm -= kStepMm;
    moved[2].y_mm += kStepMm;
    moved[3].y_mm -= kStepMm;
    moved[4].heading_rad += kStepRad;
    moved[5].heading_rad -= kStepRad;
    std::array<std::vector<LineCrossing>, 6> around;
    for (std::size_t i = 0; i < moved.size(); ++i)
        around[i] = field.crossingsAlongBearing(moved[i], bearing_rad, kMaxCrossingMm + 100.0);
    // The same line's crossing from a nudged placement: the same element, nearest in distance.
    auto match = [](const std::vector<LineCrossing> &in, const LineCrossing &c) -> std::optional<double> {
        std::optional<double> best;
        for (const LineCrossing &o : in)
            if (o.element == c.element && std::abs(o.distance_mm - c.distance_mm) < 50.0 &&
                (!best || std::abs(o.distance_mm - c.distance_mm) < std::abs(*best - c.distance_mm)))
                best = o.distance_mm;
        return best;
    };
    std::vector<PredictedCrossing> out;
    for (const LineCrossing &c : field.crossingsAlongBearing(placement, bearing_rad, kMaxCrossingMm)) {
        if (!usable(c))
            continue;
        PredictedCrossing pc;
        pc.distance_mm = c.distance_mm;
        bool ok = true;
        for (int j = 0; j < 3 && ok; ++j) {
            const auto plus = match(around[std::size_t(2 * j)], c);
            const auto minus = match(around[std::size_t(2 * j + 1)], c);
            ok = plus && minus;
            if (ok)
                pc.d_distance[j] = (*plus - *minus) / (2.0 * (j == 2 ? kStepRad : kStepMm));
        }
        if (ok)
            out.push_back(pc);
    }
    return out;
}

} // namespace

SweepAccuracy predictSweepAccuracy(const FieldModel &field, const HeadGeometry &nominal,
                                   const Intrinsics &camera, const Placement &placement)
{
    SweepAccuracy acc;
    auto shots = planCapture(Plan::PitchSweep, field, placement, nominal, camera, camera);
    if (!shots)
        return acc;
    const auto [lo, hi] = shotPitchRange(*shots);
    std::map<long, std::vector<PredictedCrossing>> by_bearing; // keyed by the yaw in millirad
    const double sigma2 = std::pow(kPredictPixelNoisePx / camera.fy, 2);
    const double enc2 = kPredictEncoderNoiseRad * kPredictEncoderNoiseRad;
    const double top_row = 4.0, bottom_row = camera.height - 4.0;
    Eigen::Matrix<double, kUnknowns, kUnknowns> info = Eigen::Matrix<double, kUnknowns, kUnknowns>::Zero();
    acc.bottom_sweep_max_pitch_rad = hi[0];
    acc.bottom_lines_max_pitch_rad = -std::numeric_limits<double>::infinity();
    for (const PlannedShot &s : *shots) {
        const long key = std::lround(s.command.yaw_rad * 1000.0);
        auto it = by_bearing.find(key);
        if (it == by_bearing.end())
            it = by_bearing.emplace(key, usableCrossings(field, placement, s.command.yaw_rad)).first;
        const bool top = s.camera == CameraId::Top;
        const std::size_t c = top ? 1 : 0;
        if (!(hi[c] > lo[c]))
            continue;
        const Eigen::Isometry3d pose = robotFromCamera(nominal, s.camera, s.command);
        const Eigen::Matrix3d Rt = pose.linear().transpose();
        const Eigen::Vector3d C = pose.translation();
        const Eigen::Vector3d dir(std::cos(s.command.yaw_rad), std::sin(s.command.yaw_rad), 0.0);
        // A crossing's angle below the optical axis on the centre column.
        auto below = [&](const Eigen::Vector3d &p, const Eigen::Vector3d &from, double &v) {
            const Eigen::Vector3d q = Rt * (p - from);
            if (q.z() < 1.0)
                return false;
            v = camera.v0 + camera.fy * q.y() / q.z();
            return true;
        };
        const double t = (2.0 * s.command.pitch_rad - lo[c] - hi[c]) / (hi[c] - lo[c]);
        const auto T = chebyshev(t);
        std::vector<Eigen::Matrix<double, 1, kUnknowns>> rows;
        for (const PredictedCrossing &pc : it->second) {
            const Eigen::Vector3d p = pc.distance_mm * dir;
            double v = 0.0, v_far = 0.0, v_high = 0.0;
            if (!below(p, C, v) || v < top_row || v > bottom_row || !below(p + dir, C, v_far) ||
                !below(p, C + Eigen::Vector3d::UnitZ(), v_high))
                continue;
            const double phi = std::atan((v - camera.v0) / camera.fy);
            // Angles per mm of distance and of camera height.
            const double dphi_dd = std::atan((v_far - camera.v0) / camera.fy) - phi;
            const double dphi_dh = std::atan((v_high - camera.v0) / camera.fy) - phi;
            Eigen::Matrix<double, 1, kUnknowns> r = Eigen::Matrix<double, 1, kUnknowns>::Zero();
            r[kPlacementX] = dphi_dd * pc.d_distance.x();
            r[kPlacementY] = dphi_dd * pc.d_distance.y();
            r[kHeading] = dphi_dd * pc.d_distance.z();
            r[kNeck] = dphi_dh;
            // A mount roll turns the centre column's ray by about roll * tan(angle off the
            // axis); a mount yaw turns it whole (the bottom camera's is the heading's).
            r[top ? kRollTop : kRollBottom] = dphi_dd * pc.d_distance.z() * std::tan(phi);
            if (top)
                r[kYawTop] = dphi_dd * pc.d_distance.z();
            for (int k = 0; k < kProfileTerms; ++k)
                r[(top ? kProfileTop : kProfileBottom) + k] = -T[std::size_t(k)];
            rows.push_back(r);
        }
        if (rows.empty())
            continue;
        if (!top)
            acc.bottom_lines_max_pitch_rad = std::max(acc.bottom_lines_max_pitch_rad, s.command.pitch_rad);
        acc.crossings += int(rows.size());
        // One frame's crossings share its encoder error: covariance sigma2 I + enc2 1 1^T, whose
        // inverse is (I - enc2 / (sigma2 + n enc2) 1 1^T) / sigma2.
        Eigen::Matrix<double, 1, kUnknowns> sum = Eigen::Matrix<double, 1, kUnknowns>::Zero();
        for (const auto &r : rows) {
            info.noalias() += r.transpose() * r / sigma2;
            sum += r;
        }
        info.noalias() -= sum.transpose() * sum * (enc2 / (sigma2 + double(rows.size()) * enc2)) / sigma2;
    }
    if (acc.crossings == 0)
        return acc;
    const std::array<double, kUnknowns> prior = [] {
        std::array<double, kUnknowns> p{};
        p[kPlacementX] = p[kPlacementY] = kPredictPlacementPriorMm;
        p[kHeading] = kPredictHeadingPriorRad;
        p[kNeck] = kPredictNeckPriorMm;
        p[kRollBottom] = p[kRollTop] = p[kYawTop] = kPredictMountPriorRad;
        for (int k = 0; k < 2 * kProfileTerms; ++k)
            p[std::size_t(kProfileBottom + k)] = kPredictProfilePriorRad;
        return p;
    }();
    for (int j = 0; j < kUnknowns; ++j)
        info(j, j) += 1.0 / (prior[std::size_t(j)] * prior[std::size_t(j)]);
    const Eigen::Matrix<double, kUnknowns, kUnknowns> cov =
        info.ldlt().solve(Eigen::Matrix<double, kUnknowns, kUnknowns>::Identity());
    // A pixel on the middle row at the side edge is this far off the axis.
    const double edge_sine = std::sin(std::atan(0.5 * camera.width / camera.fx));
    for (int c = 0; c < 2; ++c) {
        double worst_profile = 0.0, worst_ray = 0.0;
        const int first = c == 1 ? kProfileTop : kProfileBottom;
        const int roll = c == 1 ? kRollTop : kRollBottom;
        for (int i = 0; i <= 40; ++i) {
            const auto T = chebyshev(-1.0 + i / 20.0);
            for (double side : {0.0, -edge_sine, edge_sine}) {
                Eigen::Matrix<double, kUnknowns, 1> b = Eigen::Matrix<double, kUnknowns, 1>::Zero();
                for (int k = 0; k < kProfileTerms; ++k)
                    b[first + k] = T[std::size_t(k)];
                b[roll] = side;
                const double sd = std::sqrt(std::max(0.0, b.dot(cov * b)));
                worst_ray = std::max(worst_ray, sd);
                if (side == 0.0)
                    worst_profile = std::max(worst_profile, sd);
            }
        }
        (c == 1 ? acc.top_profile_std_rad : acc.bottom_profile_std_rad) = worst_profile;
        (c == 1 ? acc.top_ray_std_rad : acc.bottom_ray_std_rad) = worst_ray;
    }
    // The offset's mark centred in the top camera: the bottom profile there, extrapolated past
    // the bottom camera's swept range where the top camera looks down further than it sweeps.
    if (auto offset = planCapture(Plan::Offset, field, placement, nominal, camera, camera);
        offset && hi[0] > lo[0]) {
        double sum = 0.0;
        int n = 0;
        for (const PlannedShot &s : *offset)
            if (s.camera == CameraId::Top) {
                sum += s.command.pitch_rad;
                ++n;
            }
        if (n > 0) {
            acc.offset_top_pitch_rad = sum / n;
            const auto T = chebyshev((2.0 * sum / n - lo[0] - hi[0]) / (hi[0] - lo[0]));
            Eigen::Matrix<double, kProfileTerms, 1> b;
            for (int k = 0; k < kProfileTerms; ++k)
                b[k] = T[std::size_t(k)];
            acc.offset_std_rad = std::sqrt(std::max(
                0.0, b.dot(cov.block<kProfileTerms, kProfileTerms>(kProfileBottom, kProfileBottom) * b)));
        }
    }
    acc.x_std_mm = std::sqrt(cov(kPlacementX, kPlacementX));
    acc.y_std_mm = std::sqrt(cov(kPlacementY, kPlacementY));
    acc.heading_std_rad = std::sqrt(cov(kHeading, kHeading));
    acc.bottom_roll_std_rad = std::sqrt(cov(kRollBottom, kRollBottom));
    acc.top_roll_std_rad = std::sqrt(cov(kRollTop, kRollTop));
    acc.top_yaw_std_rad = std::sqrt(cov(kYawTop, kYawTop));
    acc.ok = true;
    return acc;
}

namespace {

// The line coverage, the offset's mark and the pitch ranges: cheap enough to search every
// candidate station with.
SweepAdvice coverageAt(const FieldModel &field, const HeadGeometry &nominal, const Intrinsics &camera,
                       const Placement &placement)
{
    SweepAdvice a;
    a.placement = placement;
    double dmin = 1e18, dmax = 0;
    // The capture plan sweeps straight ahead and to both sides.
    for (double yaw : {0.0, -kPitchSweepSideYawRad, kPitchSweepSideYawRad})
        for (const LineCrossing &c : field.crossingsAlongBearing(placement, yaw, kAdviceMaxMm)) {
            if (c.distance_mm < kAdviceMinMm || c.incidence_rad < kMinIncidenceRad)
                continue;
            ++a.crossings;
            dmin = std::min(dmin, c.distance_mm);
            dmax = std::max(dmax, c.distance_mm);
        }
    if (a.crossings == 0)
        return a;
    a.spread_mm = dmax - dmin;
    // Distinct distances over the range matter most: they separate profile from placement.
    a.score = a.crossings * (1.0 + a.spread_mm / 1000.0);
    a.offset_mark = planCapture(Plan::Offset, field, placement, nominal, camera, camera).ok();
    // Pitch range that brings the nearest and farthest line to the image centre, clipped to the
    // head's range (the top camera cannot look down far enough for the nearest lines).
    const CameraModel pinhole(camera);
    const HeadLimits limits;
    HeadLimits unlimited = limits;
    unlimited.min_pitch_rad = -0.5 * kPi;
    unlimited.max_pitch_rad = 0.5 * kPi;
    for (CameraId cam : {CameraId::Bottom, CameraId::Top}) {
        double lo = std::numeric_limits<double>::infinity(), hi = -lo;
        for (double d : {dmin, dmax}) {
            auto ang = aimCamera(nominal, pinhole, cam, {d, 0.0, 0.0}, {camera.u0, camera.v0}, {},
                                 unlimited);
            if (!ang)
                continue;
            lo = std::min(lo, ang->pitch_rad);
            hi = std::max(hi, ang->pitch_rad);
        }
        lo = std::max(lo, limits.min_pitch_rad);
        hi = std::min(hi, limits.max_pitch_rad);
        const bool reaches = lo <= hi;
        if (cam == CameraId::Bottom) {
            a.bottom_reaches = reaches;
            a.bottom_min_pitch_rad = reaches ? lo : 0.0;
            a.bottom_max_pitch_rad = reaches ? hi : 0.0;
        } else {
            a.top_reaches = reaches;
            a.top_min_pitch_rad = reaches ? lo : 0.0;
            a.top_max_pitch_rad = reaches ? hi : 0.0;
        }
    }
    return a;
}

} // namespace

SweepAdvice adviseSweepAt(const FieldModel &field, const HeadGeometry &nominal,
                          const Intrinsics &camera, const Placement &placement)
{
    SweepAdvice a = coverageAt(field, nominal, camera, placement);
    if (a.crossings > 0)
        a.predicted = predictSweepAccuracy(field, nominal, camera, placement);
    return a;
}

std::vector<SweepAdvice> rankSweepAdvice(std::vector<SweepAdvice> advice)
{
    // A station with a mark ahead first: calibrate takes the offset's frames where the sweep was
    // taken, and without a mark the top camera's mount yaw stays unmeasured. Then the coverage.
    // Stable: equal keys keep the caller's order, so the ranking is reproducible.
    std::stable_sort(advice.begin(), advice.end(), [](const SweepAdvice &a, const SweepAdvice &b) {
        if (a.offset_mark != b.offset_mark)
            return a.offset_mark;
        return a.score > b.score;
    });
    return advice;
}

namespace {

// Every candidate station (the field's marks and a grid of spots and headings) that sees a line,
// ranked by coverage alone.
std::vector<SweepAdvice> rankedCoverage(const FieldModel &field, const HeadGeometry &nominal,
                                        const Intrinsics &camera)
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

    std::vector<SweepAdvice> out;
    for (const Placement &p : candidates) {
        SweepAdvice a = coverageAt(field, nominal, camera, p);
        if (a.crossings > 0)
            out.push_back(a);
    }
    return rankSweepAdvice(std::move(out));
}

} // namespace

std::vector<SweepAdvice> adviseSweepPlacements(const FieldModel &field, const HeadGeometry &nominal,
                                               const Intrinsics &camera, std::size_t count)
{
    std::vector<SweepAdvice> out = rankedCoverage(field, nominal, camera);
    if (out.size() > count)
        out.resize(count);
    // The prediction takes about a millisecond a station: only for those returned.
    for (SweepAdvice &a : out)
        a.predicted = predictSweepAccuracy(field, nominal, camera, a.placement);
    return out;
}

std::optional<SweepAdvice> adviseOffsetSweep(const FieldModel &field, const HeadGeometry &nominal,
                                             const Intrinsics &camera, const SweepAdvice &first)
{
    if (!first.offset_mark || !first.predicted.ok ||
        first.predicted.offset_std_rad <= kOffsetAdviceShare * kOffsetTargetRad)
        return std::nullopt;
    // Where the top camera centres the mark, or the top of the bottom camera's sweep when the
    // top camera looks down further than the bottom camera sweeps (no station reaches beyond).
    const double needed = std::min(first.predicted.offset_top_pitch_rad, first.predicted.bottom_sweep_max_pitch_rad);
    if (first.predicted.bottom_lines_max_pitch_rad >= needed)
        return std::nullopt;
    std::vector<SweepAdvice> all = rankedCoverage(field, nominal, camera);
    // The mark does not matter here: by coverage alone.
    std::stable_sort(all.begin(), all.end(),
                     [](const SweepAdvice &a, const SweepAdvice &b) { return a.score > b.score; });
    for (SweepAdvice &a : all) {
        if (std::abs(a.placement.x_mm - first.placement.x_mm) < 1.0 &&
            std::abs(a.placement.y_mm - first.placement.y_mm) < 1.0)
            continue;
        a.predicted = predictSweepAccuracy(field, nominal, camera, a.placement);
        if (a.predicted.ok && a.predicted.bottom_lines_max_pitch_rad >= needed)
            return a;
    }
    return std::nullopt;
}

std::optional<std::string> poorSweepStation(const FieldModel &field, const HeadGeometry &nominal,
                                            const Intrinsics &camera, const Placement &placement)
{
    const SweepAdvice here = coverageAt(field, nominal, camera, placement);
    // The field's best takes a fraction of a second to search: once per field and camera size (a
    // refit fits many sets of one field).
    struct FieldBest {
        Placement station;       // ranked first
        double best_score = 0.0; // the largest line coverage of any station
    };
    static std::mutex mutex;
    static std::map<std::string, std::optional<FieldBest>> cache;
    char key[160];
    std::snprintf(key, sizeof key, "%s/%.1f/%.1f/%dx%d", field.name().c_str(), field.lengthMm(),
                  field.widthMm(), camera.width, camera.height);
    std::optional<FieldBest> best;
    {
        std::lock_guard<std::mutex> lock(mutex);
        auto it = cache.find(key);
        if (it == cache.end()) {
            const std::vector<SweepAdvice> all = rankedCoverage(field, nominal, camera);
            std::optional<FieldBest> b;
            if (!all.empty()) {
                b = FieldBest{all.front().placement, 0.0};
                for (const SweepAdvice &a : all)
                    b->best_score = std::max(b->best_score, a.score);
            }
            it = cache.emplace(key, b).first;
        }
        best = it->second;
    }
    if (!best || here.score >= best->best_score / 3.0)
        return std::nullopt;
    char text[400];
    std::snprintf(text, sizeof text,
                  "the placement sees few field lines for a pitch sweep (%d crossings 0.5-3.5 m "
                  "ahead over %.0f mm, score %.1f, the field's most %.1f): the profile may come "
                  "out wrong without it showing in its errors. The field's best station: ",
                  here.crossings, here.spread_mm, here.score, best->best_score);
    return text + placementArgument(best->station) + " (x, y mm, heading deg; hmanager-cli advise)";
}

} // namespace hm
