#include "hm/core/sweep_advice.h"

#include "hm/core/head_aiming.h"
#include "hm/core/units.h"
#include "sweep_limits.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <map>
#include <mutex>

namespace hm {

namespace {

// Line crossings a sweep's advice counts: near enough to be several pixels wide.
constexpr double kAdviceMinMm = 500.0;
constexpr double kAdviceMaxMm = 3500.0;

} // namespace

SweepAdvice adviseSweepAt(const FieldModel &field, const HeadGeometry &nominal,
                          const Intrinsics &camera, const Placement &placement)
{
    SweepAdvice a;
    a.placement = placement;
    double dmin = 1e18, dmax = 0;
    // The capture plan sweeps straight ahead and to both sides.
    for (double yaw : {0.0, degToRad(-20.0), degToRad(20.0)})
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

std::vector<SweepAdvice> rankSweepAdvice(std::vector<SweepAdvice> advice)
{
    // Stable: equal scores keep the caller's order, so the ranking is reproducible.
    std::stable_sort(advice.begin(), advice.end(),
                     [](const SweepAdvice &a, const SweepAdvice &b) { return a.score > b.score; });
    return advice;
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

    std::vector<SweepAdvice> out;
    for (const Placement &p : candidates) {
        SweepAdvice a = adviseSweepAt(field, nominal, camera, p);
        if (a.crossings > 0)
            out.push_back(a);
    }
    out = rankSweepAdvice(std::move(out));
    if (out.size() > count)
        out.resize(count);
    return out;
}

std::optional<std::string> poorSweepStation(const FieldModel &field, const HeadGeometry &nominal,
                                            const Intrinsics &camera, const Placement &placement)
{
    const SweepAdvice here = adviseSweepAt(field, nominal, camera, placement);
    // The field's best takes ~0.2 s to search: once per field and camera size (a refit fits many
    // sets of one field).
    static std::mutex mutex;
    static std::map<std::string, std::optional<SweepAdvice>> cache;
    char key[160];
    std::snprintf(key, sizeof key, "%s/%.1f/%.1f/%dx%d", field.name().c_str(), field.lengthMm(),
                  field.widthMm(), camera.width, camera.height);
    std::optional<SweepAdvice> best;
    {
        std::lock_guard<std::mutex> lock(mutex);
        auto it = cache.find(key);
        if (it == cache.end()) {
            const std::vector<SweepAdvice> ranked = adviseSweepPlacements(field, nominal, camera, 1);
            it = cache.emplace(key, ranked.empty() ? std::nullopt
                                                   : std::optional<SweepAdvice>(ranked.front())).first;
        }
        best = it->second;
    }
    if (!best || here.score >= best->score / 3.0)
        return std::nullopt;
    char text[400];
    std::snprintf(text, sizeof text,
                  "the placement sees few field lines for a pitch sweep (%d crossings 0.5-3.5 m "
                  "ahead over %.0f mm, score %.1f): the profile may come out wrong without it "
                  "showing in its errors. The field's best station scores %.1f: ",
                  here.crossings, here.spread_mm, here.score, best->score);
    return text + placementArgument(best->placement) + " (x, y mm, heading deg; hmanager-cli advise)";
}

} // namespace hm
