#pragma once

#include "hm/core/imageset.h"
#include "hm/core/sim_truth.h"

#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <vector>

namespace hm {

/// Capture plans the simulator knows (the purposes of docs/imageset.md).
enum class Plan { PitchSweep, Offset, RadialSweep, Colour, Validation };
std::string toString(Plan plan);
std::optional<Plan> planFromString(const std::string &name);
std::vector<Plan> allPlans();

/// One capture of a plan: which camera and which commanded head angles.
struct PlannedShot {
    CameraId camera = CameraId::Bottom;
    HeadAngles command;
    /// Where the robot stands for this shot: 0 = its spot; the validation plan adds a second spot
    /// one metre back so that lines 500-3000 mm away are all measured (see stationTruth).
    int station = 0;
};

/// The robot put down at a plan's station: station 0 is the truth itself; station 1 stands one
/// metre behind the nominal spot (in front when that leaves the carpet), with the same put-down
/// error.
SimTruth stationTruth(const SimTruth &truth, int station);

/// The robot as it stands for a plan. The radial sweep needs an L corner in view, so the robot is
/// turned on its spot to face the nearest L corner 0.8-3.5 m away; the true placement keeps the
/// same put-down error relative to the new nominal one, and the team has cleared the view: other
/// robots and balls within 300 mm (beyond their half size) of the sight line to the corner are
/// taken off. Other plans use the truth as it is.
Result<SimTruth> truthForPlan(Plan plan, const SimTruth &truth);

/// The head angles a plan commands for this robot (uses only the nominal placement and the field;
/// pass the truth from truthForPlan).
Result<std::vector<PlannedShot>> planShots(Plan plan, const SimTruth &truth);

struct SimulateOptions {
    std::uint64_t seed = 1;
    ImageFormat format = ImageFormat::Png;
    bool overwrite = false;
    /// Where the robot is put down, in turn, each time with the truth's put-down error
    /// (SimTruth::putDownAt); every put-down's frames go into the one set, each recording its
    /// nominal placement. Empty: the truth as it stands. More than one only for the radial sweep
    /// (a sweep per spot, as `calibrate --radial-placement` records them); truth.xml then holds the
    /// first put-down (its lens and servo are every put-down's).
    std::vector<Placement> put_downs;
    /// Called after each frame with (done, total).
    std::function<void(int, int)> progress;
};

/// Renders the image set a robot with this truth produces for a plan and writes it to dir with the
/// truth beside it (truth.xml). Sensor readings carry the truth's encoder noise; calibration plans
/// record the nominal placement, validation records the measured (true) placement. Fails before
/// writing anything when a plan cannot be made (no L corner in reach of a radial sweep's spot).
Result<ImageSet> simulateImageSet(const SimTruth &truth, Plan plan, const std::string &dir,
                                  const SimulateOptions &options);

} // namespace hm
