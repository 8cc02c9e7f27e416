#include "hm/core/simulation.h"

#include "hm/core/camera_offset.h"
#include "hm/core/capture_plan.h"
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

// Pitch step of the validation plan's held-out sweeps (the calibration sweep's default step).
constexpr double kSweepStepRad = degToRad(1.0);
// For a radial sweep the team clears the view of the corner: no other robot or ball within this
// of the sight line from the robot to just past the corner (beyond their own half size; a robot
// standing off the line still hides the ground behind it where the camera looks down).
constexpr double kSightClearanceMm = 300.0;

double distanceToSegment(const Eigen::Vector2d &p, const Eigen::Vector2d &a, const Eigen::Vector2d &b)
{
    const Eigen::Vector2d ab = b - a;
    const double t = std::clamp((p - a).dot(ab) / std::max(ab.squaredNorm(), 1e-9), 0.0, 1.0);
    return (p - (a + t * ab)).norm();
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
    // The same put-down error, facing the corner.
    Placement facing = truth.nominal_placement;
    const Eigen::Vector2d to = best->position - spot;
    facing.heading_rad = std::atan2(to.y(), to.x());
    SimTruth standing = truth.putDownAt(facing);
    // Nothing between the robot and the corner (random robot 7 had another robot there, and
    // every view lost the corner).
    const Eigen::Vector2d from(standing.placement.x_mm, standing.placement.y_mm);
    const Eigen::Vector2d past = best->position + kSightClearanceMm * (best->position - from).normalized();
    auto &d = standing.distractors;
    d.erase(std::remove_if(d.begin(), d.end(),
                           [&](const Distractor &o) {
                               return distanceToSegment(o.field_xy_mm, from, past) <
                                      0.5 * o.size_mm + kSightClearanceMm;
                           }),
            d.end());
    return standing;
}

SimTruth stationTruth(const SimTruth &truth, int station)
{
    if (station == 0)
        return truth;
    auto field = FieldModel::preset(truth.field_preset);
    Placement spot_nominal = truth.nominal_placement;
    for (double step : {-1000.0, 1000.0}) {
        const Eigen::Vector2d spot = truth.nominal_placement.toField({step, 0.0});
        if (field && !field->onCarpet(spot))
            continue;
        spot_nominal.x_mm = spot.x();
        spot_nominal.y_mm = spot.y();
        break;
    }
    return truth.putDownAt(spot_nominal);
}

Result<std::vector<PlannedShot>> planShots(Plan plan, const SimTruth &truth)
{
    auto field = FieldModel::preset(truth.field_preset);
    if (!field)
        return field.error();
    if (plan != Plan::Validation)
        return planCapture(plan, *field, truth.nominal_placement, truth.nominal_geometry,
                           truth.top.intrinsics, truth.bottom.intrinsics);
    // Held-out views: pitch offset by half a sweep step, looking slightly left and right too.
    std::vector<PlannedShot> shots;
    for (int station : {0, 1}) {
        const SimTruth at = stationTruth(truth, station);
        for (double yaw : {degToRad(-15.0), 0.0, degToRad(15.0)}) {
            auto s = pitchSweepShots(at.nominal_geometry, at.top.intrinsics, at.bottom.intrinsics,
                                     yaw, 0.5 * kSweepStepRad, kSweepStepRad);
            for (std::size_t i = 0; i < s.size(); i += 3) {
                s[i].station = station;
                shots.push_back(s[i]);
            }
        }
    }
    return shots;
}

Result<ImageSet> simulateImageSet(const SimTruth &robot, Plan plan, const std::string &dir,
                                  const SimulateOptions &options)
{
    if (options.put_downs.size() > 1 && plan != Plan::RadialSweep)
        return makeError(toString(plan) +
                         ": one placement per set (only radial sweeps from several spots share a set)");
    // Each put-down in turn, with the plan's shots from there.
    struct PutDown {
        SimTruth truth;
        std::vector<PlannedShot> shots;
    };
    std::vector<PutDown> put_downs;
    std::vector<SimTruth> robots;
    for (const Placement &p : options.put_downs)
        robots.push_back(robot.putDownAt(p));
    if (robots.empty())
        robots.push_back(robot);
    std::size_t total_shots = 0;
    for (const SimTruth &r : robots) {
        auto standing = truthForPlan(plan, r);
        if (!standing)
            return standing.error();
        auto shots = planShots(plan, *standing);
        if (!shots)
            return Error{toString(plan) + ": " + shots.message()};
        total_shots += shots->size();
        put_downs.push_back(PutDown{*standing, std::move(*shots)});
    }
    const SimTruth &first = put_downs.front().truth;
    auto field = FieldModel::preset(first.field_preset);
    if (!field)
        return field.error();

    auto writer = ImageSetWriter::create(dir, first.field_preset, first.robot_id, options.overwrite);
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

    const int total = int(total_shots);
    int i = 0;
    for (const PutDown &put_down : put_downs) {
        const SimTruth &truth = put_down.truth;
        for (const PlannedShot &shot : put_down.shots) {
            // The servo settles on the command as its own sensor reads it; the recorded reading
            // carries the encoder's noise. The picture comes from the true angles.
            const HeadAngles reading = shot.command;
            HeadAngles recorded = reading;
            recorded.yaw_rad += truth.encoder_noise_rad * encoder(rng);
            recorded.pitch_rad += truth.encoder_noise_rad * encoder(rng);

            const SimTruth at = stationTruth(truth, shot.station);
            const RenderedFrame frame = renderer.render(at, shot.camera, reading,
                                                        options.seed * 1000003ULL + std::uint64_t(i));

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
            ++i;
            if (options.progress)
                options.progress(i, total);
        }
    }
    const Status truth_saved = writeTruth((std::filesystem::path(dir) / "truth.xml").string(), first);
    if (!truth_saved)
        return Error{truth_saved.message()};
    return writer->finish();
}

} // namespace hm
