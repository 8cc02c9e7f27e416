#pragma once
// Headless batch re-fitting (docs/refit.md): every fit a set's frames allow, for many sets
// in parallel. See docs/refit.md.
#include "hm/core/colour_statistics.h"
#include "hm/core/distance_eval.h"
#include "hm/core/extrinsic_calibration.h"
#include "hm/core/lut.h"
#include "hm/core/radial_sweep.h"
#include "hm/core/robot_config.h"

#include <functional>
#include <map>
#include <optional>
#include <string>
#include <vector>

namespace hm {

/// One SET argument of a batch: an image set folder, or a folder of image sets taken in one
/// calibration session of one robot (each subfolder with a manifest), fitted together.
struct RefitInput {
    std::string name;                  ///< unique within the batch; names the output
    std::string path;                  ///< as given
    std::vector<std::string> set_dirs; ///< the image sets, sorted
    int frames = 0; ///< frames in their manifests (0 where a manifest does not read; refitSet says why)
};

/// Resolves SET arguments; names are the folder names, made unique with -2, -3, ... in order.
/// A path that is neither an image set nor holds one is an error naming it.
Result<std::vector<RefitInput>> resolveRefitInputs(const std::vector<std::string> &paths);

struct RefitOptions {
    std::optional<RobotConfig> base; ///< the robot's configuration the fits start from and keep
    /// For the colour statistics of every set; when absent, a set uses the one *.hmlut file in
    /// its folder (a corrupt one fails the set), and without either has no colour statistics.
    std::optional<ColourLut> lut;
    std::string tool_version;
    std::string date_utc;            ///< written into every fit's provenance; empty = now
    ExtrinsicOptions extrinsic;
};

/// What one fit of a set did.
struct FitRun {
    std::string fit;    ///< "intrinsic", "extrinsic", "evaluation", "colour"
    bool ok = false;
    std::string reason; ///< why it failed: the set, the frame where one is to blame, the cause
    double seconds = 0.0;
};

struct SetRefit {
    RefitInput input;
    bool ok = false;
    std::string reason;             ///< the first failure, "" when ok
    std::vector<FitRun> fits;       ///< in the order run
    std::map<std::string, int> frames_by_purpose;
    int frames = 0;
    std::optional<IntrinsicCalibration> intrinsic;
    std::optional<ExtrinsicCalibration> extrinsic;
    std::optional<DistanceEvaluation> evaluation;
    std::optional<ColourStatistics> colour;
    RobotConfig config;             ///< valid when ok
    std::vector<std::string> warnings;
    double seconds = 0.0;
};

/// Progress of one set: `stage` is what runs now, done/total count the set's frames.
using RefitProgress =
    std::function<void(std::size_t set_index, const std::string &stage, int done, int total)>;

/// Every fit the set's frames allow, in dependency order: the lens from radial sweeps; the pitch
/// profile, placement and top/bottom offset from pitch sweeps and offset frames (using that
/// lens); the distance evaluation (paper Fig. 7) of validation frames with the new configuration;
/// colour statistics when a table is given. A fit that fails fails the set (the other fits are
/// still reported); a set with frames for no fit fails.
SetRefit refitSet(const RefitInput &input, const RefitOptions &options,
                  const RefitProgress &progress = {}, std::size_t set_index = 0);

/// refitSet over all inputs on `jobs` threads (at least 1). Results are in input order and do not
/// depend on `jobs`. Progress calls are serialised.
std::vector<SetRefit> refitBatch(const std::vector<RefitInput> &inputs, const RefitOptions &options,
                                 int jobs, const RefitProgress &progress = {});

} // namespace hm
