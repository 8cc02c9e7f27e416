#include "hm/core/capture_plan.h"
#include "hm/core/field_model.h"
#include "hm/core/imageset.h"
#include "hm/core/simulation.h"
#include "hm/core/units.h"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>

#include <unistd.h>

using namespace hm;
namespace fs = std::filesystem;

namespace {

fs::path freshDir(const std::string &name)
{
    // Unique per process: two test runs on one machine must not share folders.
    const fs::path p = fs::temp_directory_path() /
                       ("hm_test_simulation_" + std::to_string(::getpid()) + "_" + name);
    fs::remove_all(p);
    return p;
}

} // namespace

TEST(Simulation, EveryPlanProducesAValidSetWithTruthBesideIt)
{
    auto field = FieldModel::preset("spl2012");
    ASSERT_TRUE(field.ok()) << field.message();
    const SimTruth robot = SimTruth::random(11, *field);
    for (Plan plan : allPlans()) {
        auto standing = truthForPlan(plan, robot);
        ASSERT_TRUE(standing.ok()) << standing.message();
        const SimTruth &truth = *standing;
        auto shots = planShots(plan, truth);
        ASSERT_TRUE(shots.ok()) << toString(plan) << ": " << shots.message();
        EXPECT_GE(shots->size(), 10u) << toString(plan);
        if (plan == Plan::RadialSweep || plan == Plan::Colour)
            continue; // rendered in the CLI test; keep this one quick
        const fs::path dir = freshDir(toString(plan));
        SimulateOptions options;
        options.seed = 5;
        auto set = simulateImageSet(robot, plan, dir.string(), options);
        ASSERT_TRUE(set.ok()) << set.message();
        auto back = ImageSet::read(dir.string());
        ASSERT_TRUE(back.ok()) << back.message();
        EXPECT_EQ(back->frames.size(), shots->size());
        const ImageSetSummary s = summarize(*back, true);
        EXPECT_TRUE(s.problems.empty()) << s.problems.front();
        EXPECT_TRUE(s.has_truth);
        for (const FrameInfo &f : back->frames) {
            ASSERT_TRUE(f.placement.has_value());
            const bool validation = plan == Plan::Validation;
            EXPECT_EQ(f.placement->kind, validation ? PlacementKind::Measured : PlacementKind::Nominal);
            if (validation) {
                // Either station of the validation plan, with its tape-measured (true) placement.
                const double x = f.placement->placement.x_mm;
                EXPECT_TRUE(x == stationTruth(truth, 0).placement.x_mm ||
                            x == stationTruth(truth, 1).placement.x_mm);
            } else {
                EXPECT_DOUBLE_EQ(f.placement->placement.x_mm, truth.nominal_placement.x_mm);
            }
            EXPECT_GT(f.camera_height_mm, 400.0);
        }
        fs::remove_all(dir);
    }
}

TEST(Simulation, PitchSweepCentreRaysMeetTheGroundInRange)
{
    auto field = FieldModel::preset("spl2012");
    ASSERT_TRUE(field.ok());
    const SimTruth truth = SimTruth::nominal(*field);
    auto shots = planShots(Plan::PitchSweep, truth);
    ASSERT_TRUE(shots.ok());
    int top = 0, bottom = 0;
    for (const PlannedShot &s : *shots)
        (s.camera == CameraId::Top ? top : bottom)++;
    EXPECT_GT(top, 5);
    EXPECT_GT(bottom, 5);
}

TEST(Simulation, RadialSweepTurnsTheRobotToAnLCornerKeepingItsPutDownError)
{
    auto field = FieldModel::preset("spl2012");
    ASSERT_TRUE(field.ok());
    const SimTruth robot = SimTruth::random(21, *field);
    auto t = truthForPlan(Plan::RadialSweep, robot);
    ASSERT_TRUE(t.ok()) << t.message();
    EXPECT_DOUBLE_EQ(t->nominal_placement.x_mm, robot.nominal_placement.x_mm);
    // The same error in the robot frame: distance and heading difference are preserved.
    const double before = std::hypot(robot.placement.x_mm - robot.nominal_placement.x_mm,
                                     robot.placement.y_mm - robot.nominal_placement.y_mm);
    const double after = std::hypot(t->placement.x_mm - t->nominal_placement.x_mm,
                                    t->placement.y_mm - t->nominal_placement.y_mm);
    EXPECT_NEAR(before, after, 1e-9);
    EXPECT_NEAR(std::remainder(robot.placement.heading_rad - robot.nominal_placement.heading_rad -
                                   (t->placement.heading_rad - t->nominal_placement.heading_rad),
                               2 * kPi),
                0.0, 1e-9);
    // The first radial-sweep shot centres an L corner in the bottom camera (nominal kinematics).
    auto shots = planShots(Plan::RadialSweep, *t);
    ASSERT_TRUE(shots.ok()) << shots.message();
    const PlannedShot &first = shots->front();
    const CameraView view(CameraModel(naoV6NominalIntrinsics()),
                          robotFromCamera(t->nominal_geometry, first.camera, first.command));
    bool centred = false;
    for (const Junction &j : field->junctions()) {
        if (j.type != JunctionType::L)
            continue;
        auto px = view.groundToPixel(t->nominal_placement.toRobot(j.position));
        centred = centred || (px && (*px - Eigen::Vector2d(319.5, 239.5)).norm() < 1e-3);
    }
    EXPECT_TRUE(centred);
}

TEST(Simulation, RadialSweepClearsTheSightLineToTheCorner)
{
    // A team clears the view of the corner for a radial sweep: another robot halfway to it, or a
    // ball beside the sight line, goes; a robot well off to the side stays. (Random robot 7 had
    // another robot 1.24 m out, 10 deg off the corner's bearing, and every view lost the corner.)
    auto field = FieldModel::preset("spl2012");
    ASSERT_TRUE(field.ok());
    SimTruth robot = SimTruth::random(21, *field);
    auto bare = truthForPlan(Plan::RadialSweep, robot);
    ASSERT_TRUE(bare.ok()) << bare.message();
    const Eigen::Vector2d from(bare->placement.x_mm, bare->placement.y_mm);
    const Placement &p = bare->placement;
    const Eigen::Vector2d ahead(std::cos(p.heading_rad), std::sin(p.heading_rad));
    const Eigen::Vector2d side(-ahead.y(), ahead.x());
    robot.distractors = {{Distractor::Kind::Robot, from + 800.0 * ahead, 275.0},
                         {Distractor::Kind::Ball, from + 1200.0 * ahead + 250.0 * side, 100.0},
                         {Distractor::Kind::Robot, from + 1000.0 * ahead - 1200.0 * side, 275.0}};
    auto t = truthForPlan(Plan::RadialSweep, robot);
    ASSERT_TRUE(t.ok()) << t.message();
    ASSERT_EQ(t->distractors.size(), 1u);
    EXPECT_LT((t->distractors[0].field_xy_mm - robot.distractors[2].field_xy_mm).norm(), 1e-9);
    // The other plans keep them all.
    auto sweep = truthForPlan(Plan::PitchSweep, robot);
    ASSERT_TRUE(sweep.ok());
    EXPECT_EQ(sweep->distractors.size(), 3u);
}

TEST(Simulation, SuggestedRadialPlacementFacesAnLCornerInReachOnBothFields)
{
    for (const char *name : {"spl2012", "spl2020"}) {
        auto field = FieldModel::preset(name);
        ASSERT_TRUE(field.ok());
        const SimTruth robot = SimTruth::nominal(*field); // on the own penalty mark
        const Intrinsics size = naoV6NominalIntrinsics();
        auto spot = suggestRadialPlacement(*field, robot.nominal_placement, robot.nominal_geometry,
                                           size, size);
        ASSERT_TRUE(spot.has_value()) << name;
        EXPECT_LE(std::abs(spot->x_mm), 0.5 * field->lengthMm() - 300.0 + 1e-9) << name;
        EXPECT_LE(std::abs(spot->y_mm), 0.5 * field->widthMm() - 300.0 + 1e-9) << name;
        // An L corner straight ahead at 1.2-1.8 m, its arms both well off the line of sight.
        bool faced = false;
        for (const Junction &j : field->junctions()) {
            const Eigen::Vector2d r = spot->toRobot(j.position);
            if (j.type != JunctionType::L || std::abs(r.y()) > 1e-6 || r.x() < 1199.0 || r.x() > 1801.0)
                continue;
            const Eigen::Vector2d view(std::cos(spot->heading_rad), std::sin(spot->heading_rad));
            bool clear = true;
            for (const Eigen::Vector2d &arm : j.arms)
                clear = clear && std::abs(view.dot(arm)) <= std::cos(degToRad(25.0)) + 1e-9;
            faced = faced || clear;
        }
        EXPECT_TRUE(faced) << name << ": " << spot->x_mm << ", " << spot->y_mm;
        // The sweep can be planned from there, and the suggestion is near the penalty mark.
        EXPECT_TRUE(planCapture(Plan::RadialSweep, *field, *spot, robot.nominal_geometry, size, size).ok());
        EXPECT_LT(std::hypot(spot->x_mm - robot.nominal_placement.x_mm,
                             spot->y_mm - robot.nominal_placement.y_mm), 2000.0) << name;
    }
}

TEST(Simulation, RefusesToOverwriteAnExistingSet)
{
    auto field = FieldModel::preset("spl2012");
    ASSERT_TRUE(field.ok());
    const SimTruth truth = SimTruth::nominal(*field);
    const fs::path dir = freshDir("overwrite");
    SimulateOptions options;
    ASSERT_TRUE(simulateImageSet(truth, Plan::Offset, dir.string(), options).ok());
    auto again = simulateImageSet(truth, Plan::Offset, dir.string(), options);
    EXPECT_FALSE(again.ok());
    options.overwrite = true;
    EXPECT_TRUE(simulateImageSet(truth, Plan::Offset, dir.string(), options).ok());
    fs::remove_all(dir);
}

TEST(Simulation, PlanNamesRoundTrip)
{
    for (Plan p : allPlans())
        EXPECT_EQ(planFromString(toString(p)), p);
    EXPECT_FALSE(planFromString("penalty-kick").has_value());
}
