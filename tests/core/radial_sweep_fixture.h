#pragma once
// A simulated robot's radial sweep of one camera as the simulator plans it: the truth turned to
// face the L corner, the planned head commands and the corner the first (centred) view aims at.
// Shared by the intrinsic tests and the lens-uncertainty tests.
#include "field_fixture.h"
#include "hm/core/field_model.h"
#include "hm/core/radial_sweep.h"
#include "hm/core/simulation.h"

#include <gtest/gtest.h>

#include <cstdint>
#include <vector>

namespace hmtest {

struct Sweep {
    hm::SimTruth truth;
    std::vector<hm::HeadAngles> commands;
    hm::Junction corner;
};

/// The sweep the simulator plans for `robot` (turned by truthForPlan to face its L corner).
inline Sweep plannedSweep(const hm::SimTruth &robot, const hm::FieldModel &field, hm::CameraId camera)
{
    Sweep s;
    s.truth = *hm::truthForPlan(hm::Plan::RadialSweep, robot);
    auto shots = hm::planShots(hm::Plan::RadialSweep, s.truth);
    EXPECT_TRUE(shots.ok());
    for (const hm::PlannedShot &p : *shots)
        if (p.camera == camera)
            s.commands.push_back(p.command);
    const hm::CameraView first(hm::CameraModel(hm::naoV6NominalIntrinsics()),
                               hm::robotFromCamera(s.truth.nominal_geometry, camera, s.commands.front()));
    auto target = hm::sweepTarget(field, first, s.truth.nominal_placement);
    EXPECT_TRUE(target.has_value());
    s.corner = *target;
    return s;
}

inline Sweep radialSweep(std::uint64_t seed, const hm::FieldModel &field, hm::CameraId camera)
{
    return plannedSweep(hm::SimTruth::random(seed, field), field, camera);
}

/// The same robot's second radial sweep, as a team takes it: put down again (same put-down error)
/// 1.5 m in front of the field corner beside its own goal, (-2140, 770) on SPL fields, which the
/// radial-sweep plan then faces (`simulate --placement=-2140,770,0 --plan radial-sweep`).
inline Sweep secondRadialSweep(std::uint64_t seed, const hm::FieldModel &field, hm::CameraId camera)
{
    return plannedSweep(hm::SimTruth::random(seed, field).putDownAt({-2140.0, 770.0, 0.0}), field, camera);
}

} // namespace hmtest
