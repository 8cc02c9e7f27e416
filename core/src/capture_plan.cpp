#include "hm/core/capture_plan.h"

#include "hm/core/camera_offset.h"
#include "hm/core/head_aiming.h"
#include "hm/core/units.h"

#include <array>
#include <cmath>
#include <optional>

namespace hm {

namespace {

// Ground distances at which a pitch-sweep frame is worth taking: the centre column must meet the
// ground where field lines can be measured.
constexpr double kSweepMinDistanceMm = 300.0;
constexpr double kSweepMaxDistanceMm = 5000.0;

const Intrinsics &sizeOf(CameraId camera, const Intrinsics &top_size, const Intrinsics &bottom_size)
{
    return camera == CameraId::Top ? top_size : bottom_size;
}

// Distance of the image centre's ray on the ground, nominal kinematics and pinhole.
std::optional<double> centreDistance(const HeadGeometry &geometry, const Intrinsics &size,
                                     CameraId camera, const HeadAngles &a)
{
    const CameraModel pinhole(naoV6NominalIntrinsics(size.width, size.height));
    const CameraView view(pinhole, robotFromCamera(geometry, camera, a));
    const Intrinsics &in = pinhole.intrinsics();
    const GroundPoint g = view.pixelToGround({in.u0, in.v0});
    if (!g.onGround())
        return std::nullopt;
    return g.distance_mm;
}

// The junction of the wanted type nearest to the robot's line of sight, 800..3500 mm ahead, as the
// team would pick it from the nominal placement.
std::optional<Junction> targetJunction(const FieldModel &field, const Placement &nominal,
                                       std::optional<JunctionType> type)
{
    std::optional<Junction> best;
    double best_score = 1e18;
    for (const Junction &j : field.junctions()) {
        if (type && j.type != *type)
            continue;
        const Eigen::Vector2d r = nominal.toRobot(j.position);
        const double d = r.norm();
        const double bearing = std::atan2(r.y(), r.x());
        if (d < 800.0 || d > 3500.0 || std::abs(bearing) > degToRad(100.0))
            continue;
        const double score = std::abs(bearing) * 2000.0 + d;
        if (score < best_score) {
            best_score = score;
            best = j;
        }
    }
    return best;
}

Result<std::vector<PlannedShot>> aimedGrid(const Placement &nominal, const HeadGeometry &geometry,
                                           const Intrinsics &top_size, const Intrinsics &bottom_size,
                                           const Junction &target,
                                           const std::vector<Eigen::Vector2d> &fractions,
                                           const std::vector<Eigen::Vector2d> &top_only = {})
{
    std::vector<PlannedShot> shots;
    const Eigen::Vector2d r = nominal.toRobot(target.position);
    const Eigen::Vector3d p(r.x(), r.y(), 0.0);
    for (CameraId cam : {CameraId::Bottom, CameraId::Top}) {
        // The planner knows the nominal camera only, as a team does before calibrating.
        const Intrinsics &size = sizeOf(cam, top_size, bottom_size);
        const Intrinsics in = naoV6NominalIntrinsics(size.width, size.height);
        const CameraModel pinhole(in);
        HeadAngles start{std::atan2(r.y(), r.x()), 0.0};
        std::vector<Eigen::Vector2d> aims = fractions;
        if (cam == CameraId::Top)
            aims.insert(aims.end(), top_only.begin(), top_only.end());
        for (const Eigen::Vector2d &f : aims) {
            const Eigen::Vector2d px(in.u0 + f.x() * 0.5 * in.width,
                                     in.v0 + f.y() * 0.5 * in.height);
            auto a = aimCamera(geometry, pinhole, cam, p, px, start);
            if (a)
                shots.push_back({cam, *a});
        }
    }
    if (shots.empty())
        return makeError("no head angles bring the target junction into either camera");
    return shots;
}

} // namespace

ShotPitchRange shotPitchRange(const std::vector<PlannedShot> &shots)
{
    ShotPitchRange r;
    for (const PlannedShot &s : shots) {
        const std::size_t c = s.camera == CameraId::Top ? 1 : 0;
        r.lo[c] = std::min(r.lo[c], s.command.pitch_rad);
        r.hi[c] = std::max(r.hi[c], s.command.pitch_rad);
    }
    return r;
}

std::vector<PlannedShot> pitchSweepShots(const HeadGeometry &geometry, const Intrinsics &top_size,
                                         const Intrinsics &bottom_size, double yaw_rad,
                                         double pitch_offset_rad, double step_rad)
{
    const HeadLimits limits;
    std::vector<PlannedShot> shots;
    if (!(step_rad > 0.0))
        return shots;
    for (CameraId cam : {CameraId::Bottom, CameraId::Top}) {
        const Intrinsics &size = sizeOf(cam, top_size, bottom_size);
        for (double p = limits.min_pitch_rad + pitch_offset_rad; p <= limits.max_pitch_rad;
             p += step_rad) {
            const HeadAngles a{yaw_rad, p};
            const auto d = centreDistance(geometry, size, cam, a);
            if (d && *d >= kSweepMinDistanceMm && *d <= kSweepMaxDistanceMm)
                shots.push_back({cam, a});
        }
    }
    return shots;
}

Result<std::vector<PlannedShot>> planCapture(Plan plan, const FieldModel &field,
                                             const Placement &nominal, const HeadGeometry &geometry,
                                             const Intrinsics &top_size, const Intrinsics &bottom_size,
                                             const CapturePlanOptions &options)
{
    switch (plan) {
    case Plan::PitchSweep: {
        if (!(options.pitch_step_rad > 0.0))
            return makeError("pitch-sweep: the pitch step must be positive, got " +
                             std::to_string(radToDeg(options.pitch_step_rad)) + " deg");
        // Straight ahead at every step, and coarser sweeps looking left and right: lines met
        // obliquely make the placement's heading and lateral offset observable. 40 degrees to
        // each side rather than 25: over eight random robots and two noise draws each, the
        // profile came within 0.1 deg of the truth on 7 of 8 robots in both draws (4 of 8 at 25),
        // the worst placement error fell from 29-47 mm to 4-14 mm (docs/extrinsic.md).
        auto shots = pitchSweepShots(geometry, top_size, bottom_size, 0.0, 0.0, options.pitch_step_rad);
        // Three times as many straight-ahead frames in the outer fifth of each camera's range,
        // at a third and two thirds of a step: at the ends a frame shows one or two lines, so its
        // encoder error is hardly averaged, and a polynomial is least certain there. With the
        // cameras' mount roll and yaw in the fit, over eight random robots and three noise draws
        // the profile came within 0.1 deg on both cameras 21 times of 24 (19 at one frame a step,
        // worst 0.110 deg against 0.184; docs/extrinsic.md), for 227 frames instead of 163.
        {
            const auto [lo, hi] = shotPitchRange(shots);
            for (double frac : {1.0 / 3.0, 2.0 / 3.0}) {
                auto extra = pitchSweepShots(geometry, top_size, bottom_size, 0.0,
                                             frac * options.pitch_step_rad, options.pitch_step_rad);
                for (const PlannedShot &s : extra) {
                    const std::size_t c = s.camera == CameraId::Top ? 1 : 0;
                    const double fifth = 0.2 * (hi[c] - lo[c]);
                    const double q = s.command.pitch_rad;
                    if (q >= lo[c] && q <= hi[c] && (q < lo[c] + fifth || q > hi[c] - fifth))
                        shots.push_back(s);
                }
            }
        }
        for (double yaw : {-kPitchSweepSideYawRad, kPitchSweepSideYawRad}) {
            auto side = pitchSweepShots(geometry, top_size, bottom_size, yaw, 0.0,
                                        options.pitch_step_rad);
            for (std::size_t i = 0; i < side.size(); i += 2)
                shots.push_back(side[i]);
        }
        if (shots.empty())
            return makeError("pitch-sweep: no head pitch puts the image centre on the ground");
        return shots;
    }
    case Plan::Validation:
        return makeError("validation: the plan needs a second, measured station; only the "
                         "simulator plans it (planShots)");
    case Plan::Offset: {
        // The same field mark centred in each camera, three times, and on a 5 x 5 grid around
        // the centre (+-80 px across, +-48 px up and down): the views need not be centred, the
        // offset is taken where a line (depression) and a plane (bearing) through them meet the
        // principal point, and a grid this wide carries their slopes (the mounts' roll) well.
        auto mark = offsetTargetMark(field, nominal);
        if (!mark)
            return makeError("offset: no field mark 1-3.5 m in front of the nominal placement");
        Junction target;
        target.position = *mark;
        std::vector<Eigen::Vector2d> f = {{0, 0}, {0, 0}, {0, 0}};
        for (double fy : {-0.2, -0.1, 0.0, 0.1, 0.2})
            for (double fx : {-0.25, -0.125, 0.0, 0.125, 0.25})
                if (fx != 0.0 || fy != 0.0)
                    f.emplace_back(fx, fy);
        return aimedGrid(nominal, geometry, top_size, bottom_size, target, f);
    }
    case Plan::RadialSweep: {
        auto j = targetJunction(field, nominal, JunctionType::L);
        if (!j)
            return makeError("radial-sweep: no L corner 0.8-3.5 m in front of the nominal placement");
        // Centre first, then radii spread to the very corners, both axes, both signs. The plan
        // knows only the nominal robot: heading, servo and mount errors shift where the corner
        // really lands by up to ~70 px, and the barrel distortion pulls it inwards. So the outer
        // columns are sampled densely and past the image edge (those that land outside are
        // simply lost), so that whatever the shift some views land at the image's left and right
        // edges, where the r^4 and r^8 terms show. Rows below the image centre cost few shots:
        // for a corner more than ~1 m away the head's pitch limit keeps the bottom camera from
        // bringing it there, and the model's symmetry in v carries the upper rows over.
        // Both cameras also take the rows halfway between. With the grid's rows alone, at 0.5 px
        // noise, the top camera's field error reached 0.45 px, the bottom camera's 0.41 px over
        // four noise draws of 14 robots (0.31 px with two sweeps); with the rows between, the
        // bottom camera's 0.30 px with one sweep and 0.24 px with two. The top camera, which
        // the pitch limit keeps from the upper rows of a corner this near, lands only about two
        // thirds of the bottom camera's views, and so it alone also takes the columns halfway
        // between on every row (110 -> 210 top shots): over the same 56 draws one sweep's
        // top-camera field error misses issue 4's target twice instead of six times, its mean
        // 0.18 -> 0.14 px, two sweeps' mean 0.12 -> 0.09 px (docs/intrinsic.md).
        const std::vector<double> rows = {-0.95, -0.8, -0.6, -0.3, 0.0, 0.3, 0.6, 0.9};
        const std::vector<double> cols = {-1.15, -1.0, -0.85, -0.6, -0.3, 0.0, 0.3, 0.6, 0.85, 1.0, 1.15};
        std::vector<double> all_rows = rows;
        for (std::size_t i = 0; i + 1 < rows.size(); ++i)
            all_rows.push_back(0.5 * (rows[i] + rows[i + 1]));
        std::vector<Eigen::Vector2d> f = {{0, 0}}, top_only;
        for (double fy : all_rows) {
            for (double fx : cols)
                if (fx != 0.0 || fy != 0.0)
                    f.emplace_back(fx, fy);
            for (std::size_t i = 0; i + 1 < cols.size(); ++i)
                top_only.emplace_back(0.5 * (cols[i] + cols[i + 1]), fy);
        }
        return aimedGrid(nominal, geometry, top_size, bottom_size, *j, f, top_only);
    }
    case Plan::Colour: {
        std::vector<PlannedShot> shots;
        for (double yaw : {-60.0, -30.0, 0.0, 30.0, 60.0})
            for (double pitch : {-10.0, 5.0, 20.0})
                for (CameraId cam : {CameraId::Top, CameraId::Bottom})
                    shots.push_back({cam, {degToRad(yaw), degToRad(pitch)}});
        return shots;
    }
    }
    return makeError("unknown plan");
}

std::optional<Placement> suggestRadialPlacement(const FieldModel &field, const Placement &near,
                                                const HeadGeometry &geometry,
                                                const Intrinsics &top_size,
                                                const Intrinsics &bottom_size)
{
    constexpr double kMarginMm = 300.0;
    constexpr double kMinArmAngle = degToRad(25.0);
    const double half_x = 0.5 * field.lengthMm() - kMarginMm;
    const double half_y = 0.5 * field.widthMm() - kMarginMm;
    const Eigen::Vector2d from(near.x_mm, near.y_mm);
    std::optional<Placement> best;
    double best_cost = 1e18;
    for (const Junction &j : field.junctions()) {
        if (j.type != JunctionType::L || j.arms.size() != 2)
            continue;
        for (int k = 0; k < 72; ++k) {
            const double heading = degToRad(5.0 * k);
            const Eigen::Vector2d view(std::cos(heading), std::sin(heading));
            bool clear = true;
            for (const Eigen::Vector2d &arm : j.arms)
                clear = clear && std::acos(std::min(1.0, std::abs(view.dot(arm)))) >= kMinArmAngle;
            if (!clear)
                continue;
            for (double d : {1200.0, 1500.0, 1800.0}) {
                const Eigen::Vector2d spot = j.position - d * view;
                if (std::abs(spot.x()) > half_x || std::abs(spot.y()) > half_y)
                    continue;
                const double turn = std::abs(std::remainder(heading - near.heading_rad, 2.0 * kPi));
                const double cost = (spot - from).norm() + 500.0 * turn; // 500 mm per radian
                if (cost >= best_cost)
                    continue;
                const Placement p{spot.x(), spot.y(), heading};
                auto plan = planCapture(Plan::RadialSweep, field, p, geometry, top_size, bottom_size);
                if (!plan)
                    continue;
                const auto target = targetJunction(field, p, JunctionType::L);
                if (!target || (target->position - j.position).norm() > 1.0)
                    continue; // the plan would sweep another corner
                best_cost = cost;
                best = p;
            }
        }
    }
    return best;
}

} // namespace hm
