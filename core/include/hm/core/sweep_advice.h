#pragma once

// Before a pitch sweep: where to put the robot and which head pitch range to sweep (docs/extrinsic.md).

#include "hm/core/camera_model.h"
#include "hm/core/field_model.h"
#include "hm/core/nao_head.h"

#include <algorithm>
#include <optional>
#include <string>
#include <vector>

namespace hm {

/// What a pitch sweep from a placement can tell, worked out before it is taken: the standard
/// errors the extrinsic fit would reach from the geometry of the sweep alone (the capture plan's
/// head angles, the lines each frame's centre column would cross, 0.5 px of noise on each crossing
/// and 0.1 deg of encoder noise shared by a frame's crossings), for the unknowns the fit has: the
/// placement, the neck height, the cameras' mount roll, the top camera's mount yaw and a cubic
/// profile per camera over the range the plan sweeps it; and, for the offset taken at the same
/// station, the bottom profile where the offset is read against it. Lines met obliquely let the heading
/// trade with the distances; a camera that sees no line over part of its range has the profile
/// there only by extrapolation; both show as a large error. A linearised prediction at the
/// nominal robot, a guide rather than a promise: it does not see the lens calibration's errors,
/// detection faults, other robots in the view, or the lower degree cross-validation may choose.
/// On rendered spl2020 robots the real errors were up to 10 times these at some stations and
/// under them at another, in a different order (docs/extrinsic.md), so it is reported beside the
/// coverage and does not rank.
struct SweepAccuracy {
    bool ok = false;                  ///< false: the plan shows neither camera a usable line
    double bottom_profile_std_rad = 0.0; ///< worst over the bottom camera's swept range
    double top_profile_std_rad = 0.0;    ///< worst over the top camera's swept range
    /// Worst error of a ray's depression along the image's middle row over the swept range: the
    /// profile's, and the mount roll's at the side edges (it turns a pixel at the edge by the
    /// sine of its angle off the axis), with their correlation.
    double bottom_ray_std_rad = 0.0, top_ray_std_rad = 0.0;
    /// The bottom profile's error at the head pitch the top camera centres the offset's mark at
    /// (the offset is read against the bottom profile there): large where no line near the feet
    /// carries the bottom profile that far. 0 when the placement has no mark for the offset.
    double offset_std_rad = 0.0;
    double x_std_mm = 0.0, y_std_mm = 0.0, heading_std_rad = 0.0;
    double bottom_roll_std_rad = 0.0, top_roll_std_rad = 0.0, top_yaw_std_rad = 0.0;
    int crossings = 0;                ///< crossings the sweep's frames would measure
    /// The highest head pitch of the plan's bottom-camera frames, and of those that would measure
    /// a line: above it the bottom profile is extrapolated.
    double bottom_sweep_max_pitch_rad = 0.0, bottom_lines_max_pitch_rad = 0.0;
    /// The mean head pitch of the top camera's offset views (0 when the placement has no mark).
    double offset_top_pitch_rad = 0.0;
    /// The largest of the two cameras' ray errors and the offset's: what ranks a station.
    double worstRayStdRad() const { return std::max({bottom_ray_std_rad, top_ray_std_rad, offset_std_rad}); }
};

SweepAccuracy predictSweepAccuracy(const FieldModel &field, const HeadGeometry &nominal,
                                   const Intrinsics &camera, const Placement &placement);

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
    /// What the fit could reach from here: filled by adviseSweepAt, and by adviseSweepPlacements
    /// for the placements it returns.
    SweepAccuracy predicted;
    /// A field mark 1-3.5 m ahead, which the offset's centring needs (calibrate takes the offset
    /// frames from the sweep's station).
    bool offset_mark = false;
};

/// The line coverage a pitch sweep (straight ahead and kPitchSweepSideYawRad to each side, as
/// the capture plan turns the head) would have at one
/// placement. A placement that sees no line 500-3500 mm away gets crossings 0 and score 0.
SweepAdvice adviseSweepAt(const FieldModel &field, const HeadGeometry &nominal,
                          const Intrinsics &camera, const Placement &placement);

/// Placements with a mark ahead for the offset first, then by score; equal keys keep their order.
std::vector<SweepAdvice> rankSweepAdvice(std::vector<SweepAdvice> advice);

/// Ranks candidate placements (the field's marks and a grid of spots and headings) as
/// rankSweepAdvice does, best first, and predicts the accuracy of the first `count`.
std::vector<SweepAdvice> adviseSweepPlacements(const FieldModel &field, const HeadGeometry &nominal,
                                               const Intrinsics &camera, std::size_t count = 5);

/// A second pitch-sweep station for the offset, or nullopt when `first` needs none: when the
/// offset measured from `first` (it has a mark) is predicted to carry more than half of the 0.1
/// deg the fit aims at, because its bottom camera sees no line up to the head pitch at which the
/// top camera centres the mark, the best-covered station whose bottom camera does (the bottom
/// profile, the servo's error and the bottom mount's tilt, is the same from every station). Fit
/// both sweeps with `first`'s offset frames. spl2020's (-2000, -500, 180 deg): robots f1-f4's
/// offsets 0.12-0.33 deg off from it alone, 0.016-0.061 deg with a sweep from the own penalty
/// mark beside it (docs/extrinsic.md).
std::optional<SweepAdvice> adviseOffsetSweep(const FieldModel &field, const HeadGeometry &nominal,
                                             const Intrinsics &camera, const SweepAdvice &first);

/// Why a placement is a poor station for a pitch sweep, or nullopt when it is fine: its line
/// coverage scores below a third of the field's best. A station with few lines in view can fit
/// a wrong profile with small standard errors (spl2020's own penalty mark: lines only 0.35 m and
/// 2.4-4 m ahead, score 3.5 against a best of 34.1; random robot 7 there came out with the bottom
/// profile 2.7 deg off, at a better station 0.12 deg). spl2012's penalty mark (24.6 of 40.0) fits
/// well. The text names the field's best station (rankSweepAdvice's first).
std::optional<std::string> poorSweepStation(const FieldModel &field, const HeadGeometry &nominal,
                                            const Intrinsics &camera, const Placement &placement);

} // namespace hm
