#pragma once

#include "hm/core/camera_model.h"
#include "hm/core/field_model.h"
#include "hm/core/nao_head.h"
#include "hm/core/result.h"
#include "hm/core/simulation.h"
#include "hm/core/units.h"

#include <array>
#include <optional>
#include <vector>

namespace hm {

/// How finely a plan samples the head.
struct CapturePlanOptions {
    /// Pitch step of the pitch sweeps (the straight-ahead sweep, with two more frames a step in
    /// the outer fifth of each camera's range; the side sweeps take every second step). 0.5° is
    /// the default the simulator, the tests and `calibrate` use (about 450 frames): each frame's
    /// reading carries the encoder's noise, and at 1° (227 frames) the bottom camera's profile
    /// missed 0.1° in 10 of 21 robot-draws against 3 (docs/extrinsic.md). A coarser step trades
    /// profile points for time on a live robot.
    double pitch_step_rad = degToRad(0.5);
};

/// The lowest and highest head pitch of each camera's shots: [0] the bottom camera's, [1] the
/// top's; a camera without shots gets lo 1e9 and hi -1e9 (lo > hi).
struct ShotPitchRange {
    std::array<double, 2> lo{1e9, 1e9}, hi{-1e9, -1e9};
};
ShotPitchRange shotPitchRange(const std::vector<PlannedShot> &shots);

/// How far to each side the pitch sweep's side sweeps turn the head.
inline constexpr double kPitchSweepSideYawRad = degToRad(40.0);

/// The head commands of a plan for a robot put down at `nominal` on `field`, planned as a team
/// does before calibrating: from the nominal placement, the nominal kinematics `geometry` and the
/// nominal Nao V6 pinhole at each camera's image size (only width and height of `top_size` and
/// `bottom_size` are used). Usable with a live robot: nothing hidden is read. The validation plan
/// needs a second, measured station and is planned by planShots only (an error here).
Result<std::vector<PlannedShot>> planCapture(Plan plan, const FieldModel &field,
                                             const Placement &nominal, const HeadGeometry &geometry,
                                             const Intrinsics &top_size, const Intrinsics &bottom_size,
                                             const CapturePlanOptions &options = {});

/// Where to put the robot down for a radial sweep when the placement it stands at has no L
/// corner in reach: the spot nearest `near` (position first, then heading) that stands 1.2-1.8 m
/// in front of an L corner and faces it, on the field inside its lines (300 mm margin), looking
/// at least 25 degrees off both of the corner's arms (so both show as lines), and from which the
/// radial-sweep plan succeeds. nullopt when the field has no such spot.
std::optional<Placement> suggestRadialPlacement(const FieldModel &field, const Placement &near,
                                                const HeadGeometry &geometry,
                                                const Intrinsics &top_size,
                                                const Intrinsics &bottom_size);

/// One pitch sweep per camera (bottom first) at a fixed head yaw: every pitch from the lower head
/// limit + `pitch_offset_rad` in steps of `step_rad` whose image centre meets the ground 0.3-5 m
/// away (nominal kinematics and pinhole).
std::vector<PlannedShot> pitchSweepShots(const HeadGeometry &geometry, const Intrinsics &top_size,
                                         const Intrinsics &bottom_size, double yaw_rad,
                                         double pitch_offset_rad, double step_rad);

} // namespace hm
