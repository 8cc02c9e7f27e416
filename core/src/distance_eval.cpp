#include "hm/core/distance_eval.h"

#include "hm/core/parallel.h"

#include "hm/core/line_scan.h"
#include "hm/core/pitch_profile.h"
#include "hm/core/units.h"

#include <algorithm>
#include <cmath>
#include <map>

namespace hm {

namespace {

constexpr double kBinHalfWidthMm = 250.0;
// A sample's truth is the distance along the camera's bearing to the line it shows, and that
// bearing is known to about a degree only: the tape's heading, and the head's yaw offset and the
// cameras' mount yaw, which a pitch sweep cannot tell from the robot's heading (the fit's heading
// carries all three). A bearing error d moves the crossing of a line met at incidence i by
// D d / tan(i). Where that exceeds 2 % of D the truth is too loose to judge distances to a few
// percent, and the sample is left out like a grazing one: i below atan(d / 0.02), 41 degrees for
// d = 1 degree. (At 25-35 degrees the centre circle's crossings of random robots came out 1-5 %
// off on average with profiles within 0.1 degrees, against 0.5-0.8 % above 60 degrees.)
constexpr double kBearingToleranceRad = degToRad(1.0);
constexpr double kMaxTruthShiftFraction = 0.02;
const double kMinIncidenceRad = std::atan(kBearingToleranceRad / kMaxTruthShiftFraction);
// Paint of another element this close to a line's own paint along the ray images as one band
// with it (a few pixels of carpet between them are lost to blur at 0.5-3 m).
constexpr double kMergeGapMinMm = 100.0;
constexpr double kMergeGapFraction = 0.05;

} // namespace

std::optional<LineCrossing> lineAtEstimate(const FieldModel &field, const Placement &ray, double est_mm)
{
    // Lines met at a grazing angle have no well-defined distance along the ray, and a crossing
    // far from the estimate is not the line this pixel shows.
    std::optional<LineCrossing> best;
    bool ambiguous = false;
    const auto crossings = field.crossingsAlongBearing(ray, 0.0, 8000.0);
    for (const LineCrossing &lc : crossings) {
        if (lc.incidence_rad < kMinIncidenceRad) {
            // Paint the ray runs along: near the estimate it makes the sample ambiguous.
            ambiguous = ambiguous || std::abs(lc.distance_mm - est_mm) < std::max(150.0, 0.15 * est_mm);
            continue;
        }
        if (!best || std::abs(lc.distance_mm - est_mm) < std::abs(best->distance_mm - est_mm))
            best = lc;
    }
    if (!best || ambiguous)
        return std::nullopt;
    // Two crossings close together (a ray near a circle's tangent, a junction) image as one
    // merged band whose midpoint is neither: ambiguous.
    for (const LineCrossing &lc : crossings)
        if (lc.element != best->element || lc.distance_mm != best->distance_mm)
            if (std::abs(lc.distance_mm - best->distance_mm) < std::max(150.0, 0.15 * best->distance_mm))
                return std::nullopt;
    // Other paint touching or close to the line's own (a circle's paint next to a line crossing
    // it, where the ray passes just outside the circle's centre line; a line's end cap; a mark):
    // the detector sees one band.
    const double margin = std::max(kMergeGapMinMm, kMergeGapFraction * best->distance_mm);
    const auto spans = field.paintAlongBearing(ray, 0.0, best->distance_mm + 1000.0);
    const PaintSpan *own = nullptr;
    for (const PaintSpan &p : spans)
        if (p.element == best->element && p.from_mm <= best->distance_mm && best->distance_mm <= p.to_mm)
            own = &p;
    if (!own) // the crossing lies in its own paint; if not, trust nothing
        return std::nullopt;
    for (const PaintSpan &p : spans)
        if (&p != own && p.from_mm < own->to_mm + margin && own->from_mm < p.to_mm + margin)
            return std::nullopt;
    if (std::abs(best->distance_mm - est_mm) > std::max(100.0, 0.08 * best->distance_mm))
        return std::nullopt;
    // Other paint the ray meets within the bearing's uncertainty that lies about as near the
    // estimate as the line does: the pixel may show that instead (random robot 48 looked along
    // the centre circle's tangent, just outside it by the measured heading, and its band there
    // was taken for the centre line 180 mm behind: 7.8 % off with profiles within 0.06 deg).
    const double explained = std::abs(best->distance_mm - est_mm) + margin;
    for (double turn : {-kBearingToleranceRad, kBearingToleranceRad}) {
        Placement turned = ray;
        turned.heading_rad += turn;
        for (const PaintSpan &p : field.paintAlongBearing(turned, 0.0, est_mm + explained + 1000.0)) {
            if (p.element == best->element)
                continue;
            const double gap = est_mm < p.from_mm ? p.from_mm - est_mm : est_mm > p.to_mm ? est_mm - p.to_mm : 0.0;
            if (gap < explained)
                return std::nullopt;
        }
    }
    return best;
}

std::string toString(ImagePosition position)
{
    switch (position) {
    case ImagePosition::Centre:
        return "centre";
    case ImagePosition::Lower:
        return "lower";
    case ImagePosition::Upper:
        return "upper";
    }
    return "centre";
}

double DistanceSample::rawErrorPct() const
{
    return 100.0 * std::abs(raw_mm - true_mm) / true_mm;
}

double DistanceSample::adjustedErrorPct() const
{
    return 100.0 * std::abs(adjusted_mm - true_mm) / true_mm;
}

std::vector<double> evaluationBinsMm()
{
    return {500, 1000, 1500, 2000, 2500, 3000};
}

Result<DistanceEvaluation> evaluateDistances(const ImageSet &set, const FieldModel &field,
                                             const RobotConfig &config, const HeadGeometry &nominal)
{
    DistanceEvaluation ev;
    int unmatched = 0;
    int with_placement = 0;
    std::vector<std::size_t> frames;
    bool warned_profile[2] = {false, false};
    for (std::size_t i = 0; i < set.frames.size(); ++i) {
        const FrameInfo &f = set.frames[i];
        if (!f.placement || f.placement->kind != PlacementKind::Measured)
            continue;
        ++with_placement;
        frames.push_back(i);
        if (!config.camera(f.camera).pitch_profile && !warned_profile[f.camera == CameraId::Top]) {
            ev.warnings.push_back("the configuration has no pitch profile for the " +
                                  toString(f.camera) + " camera: adjusted equals raw");
            warned_profile[f.camera == CameraId::Top] = true;
        }
    }
    // Frames are measured in parallel, each into its own slot, and merged in frame order.
    struct Slot {
        std::vector<DistanceSample> samples;
        int unmatched = 0;
        std::string error;
    };
    std::vector<Slot> slots(frames.size());
    parallelFor(int(frames.size()), [&](int k) {
        const std::size_t i = frames[std::size_t(k)];
        Slot &slot = slots[std::size_t(k)];
        const FrameInfo &f = set.frames[i];
        auto image = set.loadBgr(f);
        if (!image) {
            slot.error = image.message();
            return;
        }
        const CameraModel lens = configuredLens(&config, f.camera, f.width, f.height);
        const Intrinsics &in = lens.intrinsics();
        const CameraView raw_view(lens, robotFromCamera(nominal, f.camera, f.head));
        const std::optional<PitchProfile> &profile = config.camera(f.camera).pitch_profile;
        const std::optional<MountCorrection> &mount = config.camera(f.camera).mount;
        LineScanOptions opt;
        opt.width_tolerance = 3.5;
        opt.expected_width_px = lineWidthOnColumn(raw_view, in.u0, field.lineWidthMm());
        const Placement &measured = f.placement->placement;
        for (const LineCrossingPx &c : scanColumnForLines(*image, in.u0, opt)) {
            const Eigen::Vector2d px(in.u0, c.v_px);
            const GroundPoint raw = raw_view.pixelToGround(px);
            const GroundPoint adj =
                profile ? triangulate(nominal, f.camera, f.head, lens, *profile, px, mount.value_or(MountCorrection{})) : raw;
            if (!adj.onGround())
                continue;
            // The true distance of the line this pixel shows: along the adjusted ray's ground
            // track from the camera foot, the crossing nearest to the adjusted estimate.
            const Eigen::Vector2d foot = raw_view.robotFromCamera().translation().head<2>();
            const Eigen::Vector2d track = adj.robot_xy_mm - foot;
            const double est = track.norm();
            if (est < 1.0)
                continue;
            const Eigen::Vector2d dir = track / est;
            const Eigen::Vector2d foot_field = measured.toField(foot);
            const Placement from{foot_field.x(), foot_field.y(),
                                 measured.heading_rad + std::atan2(dir.y(), dir.x())};
            const auto line = lineAtEstimate(field, from, est);
            if (!line) {
                ++slot.unmatched;
                continue;
            }
            DistanceSample s;
            s.frame = int(i);
            s.camera = f.camera;
            s.v_px = c.v_px;
            s.element = line->element;
            const double third = in.height / 6.0;
            s.position = c.v_px < in.v0 - third   ? ImagePosition::Upper
                         : c.v_px > in.v0 + third ? ImagePosition::Lower
                                                  : ImagePosition::Centre;
            s.true_mm = (foot + line->distance_mm * dir).norm();
            s.adjusted_mm = adj.distance_mm;
            s.raw_mm = raw.onGround() ? raw.distance_mm : 1e9;
            if (s.true_mm < evaluationBinsMm().front() - kBinHalfWidthMm ||
                s.true_mm > evaluationBinsMm().back() + kBinHalfWidthMm)
                continue;
            if (!raw.onGround()) {
                // Raw triangulation saw the line above the horizon: infinitely wrong. Count it
                // as 100 % (the paper's worst cases were above that).
                s.raw_mm = 2.0 * s.true_mm;
            }
            slot.samples.push_back(s);
        }
    });
    for (Slot &slot : slots) {
        if (!slot.error.empty())
            return makeError(slot.error);
        ++ev.frames;
        unmatched += slot.unmatched;
        ev.samples.insert(ev.samples.end(), slot.samples.begin(), slot.samples.end());
    }
    if (unmatched > 0)
        ev.warnings.push_back(std::to_string(unmatched) +
                              " detections left out: no field line matches them, or the line is ambiguous there "
                              "(grazing, two lines close together, clutter)");
    if (with_placement == 0)
        return makeError(set.dir + ": no frame carries a measured placement; the evaluation needs "
                                   "a validation set (placement kind=\"measured\")");
    if (ev.samples.empty())
        return makeError(set.dir + ": no field line was measured 250-3250 mm away on any frame's "
                                   "centre column");
    // Bins and totals.
    std::map<std::pair<int, int>, std::vector<const DistanceSample *>> groups;
    const auto bins = evaluationBinsMm();
    for (const DistanceSample &s : ev.samples) {
        int b = 0;
        for (std::size_t k = 1; k < bins.size(); ++k)
            if (std::abs(s.true_mm - bins[k]) < std::abs(s.true_mm - bins[std::size_t(b)]))
                b = int(k);
        groups[{b, int(s.position)}].push_back(&s);
    }
    double raw_sum = 0, adj_sum = 0;
    for (const DistanceSample &s : ev.samples) {
        raw_sum += s.rawErrorPct();
        adj_sum += s.adjustedErrorPct();
        ev.raw_max_pct = std::max(ev.raw_max_pct, s.rawErrorPct());
        ev.adjusted_max_pct = std::max(ev.adjusted_max_pct, s.adjustedErrorPct());
    }
    ev.raw_mean_pct = raw_sum / double(ev.samples.size());
    ev.adjusted_mean_pct = adj_sum / double(ev.samples.size());
    for (const auto &[key, list] : groups) {
        DistanceBin bin;
        bin.distance_mm = bins[std::size_t(key.first)];
        bin.position = ImagePosition(key.second);
        bin.samples = int(list.size());
        for (const DistanceSample *s : list) {
            bin.raw_mean_pct += s->rawErrorPct() / double(list.size());
            bin.adjusted_mean_pct += s->adjustedErrorPct() / double(list.size());
            bin.raw_max_pct = std::max(bin.raw_max_pct, s->rawErrorPct());
            bin.adjusted_max_pct = std::max(bin.adjusted_max_pct, s->adjustedErrorPct());
        }
        ev.bins.push_back(bin);
    }
    return ev;
}

} // namespace hm
