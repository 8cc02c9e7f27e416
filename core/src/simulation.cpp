#include "hm/core/simulation.h"

#include "hm/core/camera_offset.h"
#include "hm/core/field_model.h"
#include "hm/core/head_aiming.h"
#include "hm/core/renderer.h"
#include "hm/core/units.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <random>

namespace hm {

namespace {

// Ground distances at which a pitch-sweep frame is worth taking: the centre column must meet the
// ground where field lines can be measured.
constexpr double kSweepMinDistanceMm = 300.0;
constexpr double kSweepMaxDistanceMm = 5000.0;
constexpr double kSweepStepRad = degToRad(1.0);

// Distance of the image centre's ray on the ground, nominal kinematics and pinhole.
std::optional<double> centreDistance(const SimTruth &truth, CameraId camera, const HeadAngles &a)
{
    const Intrinsics &size = truth.camera(camera).intrinsics;
    const CameraModel pinhole(naoV6NominalIntrinsics(size.width, size.height));
    const CameraView view(pinhole, robotFromCamera(truth.nominal_geometry, camera, a));
    const Intrinsics &in = pinhole.intrinsics();
    const GroundPoint g = view.pixelToGround({in.u0, in.v0});
    if (!g.onGround())
        return std::nullopt;
    return g.distance_mm;
}

std::vector<PlannedShot> pitchSweep(const SimTruth &truth, double yaw_rad, double offset_rad)
{
    const HeadLimits limits;
    std::vector<PlannedShot> shots;
    for (CameraId cam : {CameraId::Bottom, CameraId::Top}) {
        for (double p = limits.min_pitch_rad + offset_rad; p <= limits.max_pitch_rad;
             p += kSweepStepRad) {
            const HeadAngles a{yaw_rad, p};
            const auto d = centreDistance(truth, cam, a);
            if (d && *d >= kSweepMinDistanceMm && *d <= kSweepMaxDistanceMm)
                shots.push_back({cam, a});
        }
    }
    return shots;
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

Result<std::vector<PlannedShot>> aimedGrid(const SimTruth &truth, const Junction &target,
                                           const std::vector<Eigen::Vector2d> &fractions)
{
    std::vector<PlannedShot> shots;
    const Eigen::Vector2d r = truth.nominal_placement.toRobot(target.position);
    const Eigen::Vector3d p(r.x(), r.y(), 0.0);
    for (CameraId cam : {CameraId::Bottom, CameraId::Top}) {
        // The planner knows the nominal camera only, as a team does before calibrating.
        const Intrinsics &size = truth.camera(cam).intrinsics;
        const Intrinsics in = naoV6NominalIntrinsics(size.width, size.height);
        const CameraModel pinhole(in);
        HeadAngles start{std::atan2(r.y(), r.x()), 0.0};
        for (const Eigen::Vector2d &f : fractions) {
            const Eigen::Vector2d px(in.u0 + f.x() * 0.5 * in.width,
                                     in.v0 + f.y() * 0.5 * in.height);
            auto a = aimCamera(truth.nominal_geometry, pinhole, cam, p, px, start);
            if (a)
                shots.push_back({cam, *a});
        }
    }
    if (shots.empty())
        return makeError("no head angles bring the target junction into either camera");
    return shots;
}

} // namespace

std::string toString(Plan plan)
{
    switch (plan) {
    case Plan::PitchSweep:
        return "pitch-sweep";
    case Plan::Offset:
        return "offset";
    case Plan::RadialSweep:
        return "radial-sweep";
    case Plan::Colour:
        return "colour";
    case Plan::Validation:
        return "validation";
    }
    return "pitch-sweep";
}

std::vector<Plan> allPlans()
{
    return {Plan::PitchSweep, Plan::Offset, Plan::RadialSweep, Plan::Colour, Plan::Validation};
}

std::optional<Plan> planFromString(const std::string &name)
{
    for (Plan p : allPlans())
        if (toString(p) == name)
            return p;
    return std::nullopt;
}

Result<SimTruth> truthForPlan(Plan plan, const SimTruth &truth)
{
    if (plan != Plan::RadialSweep)
        return truth;
    auto field = FieldModel::preset(truth.field_preset);
    if (!field)
        return field.error();
    const Eigen::Vector2d spot(truth.nominal_placement.x_mm, truth.nominal_placement.y_mm);
    std::optional<Junction> best;
    for (const Junction &j : field->junctions()) {
        const double d = (j.position - spot).norm();
        if (j.type != JunctionType::L || d < 800.0 || d > 3500.0)
            continue;
        if (!best || d < (best->position - spot).norm())
            best = j;
    }
    if (!best)
        return makeError("radial-sweep: no L corner 0.8-3.5 m from the nominal placement");
    // Keep the put-down error: true = nominal * error, in the robot's own frame.
    const Eigen::Isometry2d error =
        truth.nominal_placement.fieldFromRobot().inverse() * truth.placement.fieldFromRobot();
    SimTruth t = truth;
    const Eigen::Vector2d to = best->position - spot;
    t.nominal_placement.heading_rad = std::atan2(to.y(), to.x());
    const Eigen::Isometry2d moved = t.nominal_placement.fieldFromRobot() * error;
    t.placement.x_mm = moved.translation().x();
    t.placement.y_mm = moved.translation().y();
    t.placement.heading_rad = std::atan2(moved.linear()(1, 0), moved.linear()(0, 0));
    return t;
}

SimTruth stationTruth(const SimTruth &truth, int station)
{
    if (station == 0)
        return truth;
    auto field = FieldModel::preset(truth.field_preset);
    const Eigen::Isometry2d error =
        truth.nominal_placement.fieldFromRobot().inverse() * truth.placement.fieldFromRobot();
    SimTruth t = truth;
    for (double step : {-1000.0, 1000.0}) {
        const Eigen::Vector2d spot = truth.nominal_placement.toField({step, 0.0});
        if (field && !field->onCarpet(spot))
            continue;
        t.nominal_placement.x_mm = spot.x();
        t.nominal_placement.y_mm = spot.y();
        break;
    }
    const Eigen::Isometry2d moved = t.nominal_placement.fieldFromRobot() * error;
    t.placement = {moved.translation().x(), moved.translation().y(),
                   std::atan2(moved.linear()(1, 0), moved.linear()(0, 0))};
    return t;
}

Result<std::vector<PlannedShot>> planShots(Plan plan, const SimTruth &truth)
{
    auto field = FieldModel::preset(truth.field_preset);
    if (!field)
        return field.error();
    switch (plan) {
    case Plan::PitchSweep: {
        // Straight ahead at every step, and coarser sweeps looking left and right: lines met
        // obliquely make the placement's heading and lateral offset observable.
        auto shots = pitchSweep(truth, 0.0, 0.0);
        for (double yaw : {degToRad(-25.0), degToRad(25.0)}) {
            auto side = pitchSweep(truth, yaw, 0.0);
            for (std::size_t i = 0; i < side.size(); i += 2)
                shots.push_back(side[i]);
        }
        if (shots.empty())
            return makeError("pitch-sweep: no head pitch puts the image centre on the ground");
        return shots;
    }
    case Plan::Validation: {
        // Held-out views: pitch offset by half a sweep step, looking slightly left and right too.
        std::vector<PlannedShot> shots;
        for (int station : {0, 1}) {
            const SimTruth at = stationTruth(truth, station);
            for (double yaw : {degToRad(-15.0), 0.0, degToRad(15.0)}) {
                auto s = pitchSweep(at, yaw, 0.5 * kSweepStepRad);
                for (std::size_t i = 0; i < s.size(); i += 3) {
                    s[i].station = station;
                    shots.push_back(s[i]);
                }
            }
        }
        return shots;
    }
    case Plan::Offset: {
        // The same field mark centred in each camera, plus the small detours a closed loop makes
        // on its way there.
        auto mark = offsetTargetMark(*field, truth.nominal_placement);
        if (!mark)
            return makeError("offset: no field mark 1-3.5 m in front of the nominal placement");
        Junction target;
        target.position = *mark;
        std::vector<Eigen::Vector2d> f = {{0, 0}, {0, 0}, {0, 0}};
        for (double fy : {-0.1, 0.0, 0.1})
            for (double fx : {-0.1, 0.0, 0.1})
                if (fx != 0.0 || fy != 0.0)
                    f.emplace_back(fx, fy);
        return aimedGrid(truth, target, f);
    }
    case Plan::RadialSweep: {
        auto j = targetJunction(*field, truth.nominal_placement, JunctionType::L);
        if (!j)
            return makeError("radial-sweep: no L corner 0.8-3.5 m in front of the nominal placement");
        // Centre first, then radii spread to the corners, both axes, both signs.
        std::vector<Eigen::Vector2d> f = {{0, 0}};
        for (double fy : {-0.9, -0.6, -0.3, 0.0, 0.3, 0.6, 0.9})
            for (double fx : {-0.9, -0.6, -0.3, 0.0, 0.3, 0.6, 0.9})
                if (fx != 0.0 || fy != 0.0)
                    f.emplace_back(fx, fy);
        return aimedGrid(truth, *j, f);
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

Result<ImageSet> simulateImageSet(const SimTruth &robot, Plan plan, const std::string &dir,
                                  const SimulateOptions &options)
{
    auto standing = truthForPlan(plan, robot);
    if (!standing)
        return standing.error();
    const SimTruth &truth = *standing;
    auto field = FieldModel::preset(truth.field_preset);
    if (!field)
        return field.error();
    auto shots = planShots(plan, truth);
    if (!shots)
        return Error{toString(plan) + ": " + shots.message()};

    auto writer = ImageSetWriter::create(dir, truth.field_preset, truth.robot_id, options.overwrite);
    if (!writer)
        return writer.error();

    const Renderer renderer(*field);
    std::mt19937_64 rng(options.seed * 0x9E3779B97F4A7C15ULL + 17);
    std::normal_distribution<double> encoder(0.0, 1.0);
    const Purpose purpose = [plan] {
        switch (plan) {
        case Plan::PitchSweep:
            return Purpose::PitchSweep;
        case Plan::Offset:
            return Purpose::Offset;
        case Plan::RadialSweep:
            return Purpose::RadialSweep;
        case Plan::Colour:
            return Purpose::Colour;
        case Plan::Validation:
            return Purpose::Validation;
        }
        return Purpose::Free;
    }();

    const int total = int(shots->size());
    for (int i = 0; i < total; ++i) {
        const PlannedShot &shot = (*shots)[std::size_t(i)];
        // The servo settles on the command as its own sensor reads it; the recorded reading
        // carries the encoder's noise. The picture comes from the true angles.
        const HeadAngles reading = shot.command;
        HeadAngles recorded = reading;
        recorded.yaw_rad += truth.encoder_noise_rad * encoder(rng);
        recorded.pitch_rad += truth.encoder_noise_rad * encoder(rng);

        const SimTruth at = stationTruth(truth, shot.station);
        const RenderedFrame frame =
            renderer.render(at, shot.camera, reading, options.seed * 1000003ULL + std::uint64_t(i));

        FrameInfo info;
        info.camera = shot.camera;
        info.head = recorded;
        info.camera_height_mm = cameraHeightMm(truth.nominal_geometry, shot.camera, recorded);
        info.timestamp_s = 0.1 * i;
        info.robot_id = truth.robot_id;
        info.purpose = purpose;
        info.format = options.format;
        // Calibration sweeps know only where the robot was meant to stand; validation frames
        // carry the tape-measured placement (exact in simulation).
        if (plan == Plan::Validation)
            info.placement = FramePlacement{at.placement, PlacementKind::Measured};
        else
            info.placement = FramePlacement{at.nominal_placement, PlacementKind::Nominal};

        const Status saved =
            writer->addFrame(info, options.format == ImageFormat::Yuyv ? frame.yuyv : frame.bgr);
        if (!saved)
            return Error{saved.message()};
        if (options.progress)
            options.progress(i + 1, total);
    }
    const Status truth_saved =
        writeTruth((std::filesystem::path(dir) / "truth.xml").string(), truth);
    if (!truth_saved)
        return Error{truth_saved.message()};
    return writer->finish();
}

} // namespace hm
