#pragma once

// Before a pitch sweep: where to put the robot and which head pitch range to sweep (DESIGN §4.3).

#include "hm/core/camera_model.h"
#include "hm/core/field_model.h"
#include "hm/core/nao_head.h"

#include <optional>
#include <string>
#include <vector>

namespace hm {

/// Advice before a sweep: how well a placement's view covers field lines.
struct SweepAdvice {
    Placement placement;
    int crossings = 0;            ///< line crossings 500-3500 mm along the sweep's bearings
    double spread_mm = 0.0;       ///< range of their distances
    double score = 0.0;
    /// Head pitch range that centres the nearest to the farthest of those lines in each camera,
    /// clipped to the head's range; `*_reaches` is false (and the range zero) when the camera
    /// can centre none of them.
    double bottom_min_pitch_rad = 0.0, bottom_max_pitch_rad = 0.0;
    double top_min_pitch_rad = 0.0, top_max_pitch_rad = 0.0;
    bool bottom_reaches = false, top_reaches = false;
};

/// The line coverage a pitch sweep (straight ahead and 20 degrees to each side) would have at one
/// placement. A placement that sees no line 500-3500 mm away gets crossings 0 and score 0.
SweepAdvice adviseSweepAt(const FieldModel &field, const HeadGeometry &nominal,
                          const Intrinsics &camera, const Placement &placement);

/// Best score first; equal scores keep their order.
std::vector<SweepAdvice> rankSweepAdvice(std::vector<SweepAdvice> advice);

/// Ranks candidate placements (the field's marks and a grid of spots and headings) by the line
/// coverage a pitch sweep would have there; best first.
std::vector<SweepAdvice> adviseSweepPlacements(const FieldModel &field, const HeadGeometry &nominal,
                                               const Intrinsics &camera, std::size_t count = 5);

/// Why a placement is a poor station for a pitch sweep, or nullopt when it is fine: its line
/// coverage scores below a third of the field's best. A station with few lines in view can fit
/// a wrong profile with small standard errors (spl2020's own penalty mark: lines only 0.35 m and
/// 2.4-4 m ahead, score 7.8 against a best of 28.5; random robot 7 there came out with the bottom
/// profile 2.7 deg off, at the best station 0.12 deg). spl2012's penalty mark (19.8 of 43.3) fits
/// well. The text names the field's best station.
std::optional<std::string> poorSweepStation(const FieldModel &field, const HeadGeometry &nominal,
                                            const Intrinsics &camera, const Placement &placement);

} // namespace hm
