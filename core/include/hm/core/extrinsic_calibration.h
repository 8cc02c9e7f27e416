#pragma once

#include "hm/core/camera_offset.h"
#include "hm/core/extrinsic_fit.h"
#include "hm/core/robot_config.h"

#include <functional>
#include <optional>
#include <string>
#include <vector>

namespace hm {

/// Everything `fit extrinsic` does from saved image sets: measure the pitch sweeps, fit profile and
/// placement, measure the top/bottom offset from offset frames, and fill a configuration.
struct ExtrinsicCalibration {
    ExtrinsicFit fit;
    std::optional<OffsetResult> offset;
    RobotConfig config;
    std::vector<std::string> warnings;
    /// The fitted correction at the middle of the bottom (else top) camera's swept range, rad.
    double pitch_bias_rad = 0.0;
};

struct ExtrinsicRunOptions {
    ExtrinsicOptions fit;
    std::string tool_version;
    std::string date_utc; ///< provenance date; empty = now
    /// Digests already computed in this run (null: hash each set here).
    ImageSetDigests *digests = nullptr;
    std::function<void(const std::string &stage, int done, int total)> progress;
};

/// Runs the extrinsic calibration on image sets. `existing` (optional) is the robot's current
/// configuration: its lens calibrations are used to turn pixels into angles and everything the
/// extrinsic fit does not touch is kept.
Result<ExtrinsicCalibration> calibrateExtrinsicFromSets(const std::vector<std::string> &dirs,
                                                        const RobotConfig *existing,
                                                        const ExtrinsicRunOptions &options);

/// The current time as ISO 8601 UTC ("2026-12-14T10:00:00Z").
std::string utcNowIso();

} // namespace hm
