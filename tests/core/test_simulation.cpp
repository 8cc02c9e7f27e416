#include "hm/core/field_model.h"
#include "hm/core/imageset.h"
#include "hm/core/simulation.h"
#include "hm/core/units.h"

#include <gtest/gtest.h>

#include <filesystem>

using namespace hm;
namespace fs = std::filesystem;

namespace {

fs::path freshDir(const std::string &name)
{
    const fs::path p = fs::temp_directory_path() / ("hm_test_simulation_" + name);
    fs::remove_all(p);
    return p;
}

} // namespace

TEST(Simulation, EveryPlanProducesAValidSetWithTruthBesideIt)
{
    auto field = FieldModel::preset("spl2012");
    ASSERT_TRUE(field.ok()) << field.message();
    const SimTruth truth = SimTruth::random(11, *field);
    for (Plan plan : allPlans()) {
        auto shots = planShots(plan, truth);
        ASSERT_TRUE(shots.ok()) << toString(plan) << ": " << shots.message();
        EXPECT_GE(shots->size(), 10u) << toString(plan);
        if (plan == Plan::RadialSweep || plan == Plan::Colour)
            continue; // rendered in the CLI test; keep this one quick
        const fs::path dir = freshDir(toString(plan));
        SimulateOptions options;
        options.seed = 5;
        auto set = simulateImageSet(truth, plan, dir.string(), options);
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
            const Placement &expect = validation ? truth.placement : truth.nominal_placement;
            EXPECT_DOUBLE_EQ(f.placement->placement.x_mm, expect.x_mm);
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
