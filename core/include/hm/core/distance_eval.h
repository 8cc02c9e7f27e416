#pragma once

#include "hm/core/field_model.h"
#include "hm/core/imageset.h"
#include "hm/core/nao_head.h"
#include "hm/core/result.h"
#include "hm/core/robot_config.h"

#include <optional>
#include <string>
#include <vector>

namespace hm {

/// Where in the image a feature was measured (the paper's Fig. 7): the middle third of the rows,
/// the lower third or the upper third.
enum class ImagePosition { Centre, Lower, Upper };
std::string toString(ImagePosition position);

struct DistanceSample {
    int frame = -1;
    CameraId camera = CameraId::Bottom;
    ImagePosition position = ImagePosition::Centre;
    double v_px = 0.0;
    std::string element;     ///< the field line measured
    double true_mm = 0.0;    ///< from the robot origin, with the measured placement
    double raw_mm = 0.0;     ///< nominal kinematics and servo readings
    double adjusted_mm = 0.0; ///< with the configuration's profile and lens
    double rawErrorPct() const;
    double adjustedErrorPct() const;
};

struct DistanceBin {
    double distance_mm = 0.0;
    ImagePosition position = ImagePosition::Centre;
    int samples = 0;
    double raw_mean_pct = 0.0, raw_max_pct = 0.0;
    double adjusted_mean_pct = 0.0, adjusted_max_pct = 0.0;
};

struct DistanceEvaluation {
    std::vector<DistanceSample> samples;
    std::vector<DistanceBin> bins; ///< every (distance, position) with samples, sorted
    double raw_mean_pct = 0.0, raw_max_pct = 0.0;
    double adjusted_mean_pct = 0.0, adjusted_max_pct = 0.0;
    int frames = 0;
    std::vector<std::string> warnings;
};

/// The field line a pixel shows, for the evaluation's truth: `ray` starts at the camera's foot
/// point and looks along the adjusted ray's ground track, `est_mm` is the adjusted distance along
/// it. The crossing nearest the estimate, met at 41 degrees or more, within 8 % (at least
/// 100 mm) of it; nullopt where that is ambiguous: paint the ray grazes near the estimate, two
/// crossings or other paint close enough to image as one band, or other paint about as near the
/// estimate along the ray turned by the bearing's uncertainty (1 degree) either way.
std::optional<LineCrossing> lineAtEstimate(const FieldModel &field, const Placement &ray, double est_mm);

/// Distance bins of the evaluation: 500, 1000, ..., 3000 mm, each +-250 mm.
std::vector<double> evaluationBinsMm();

/// Reproduces the paper's Fig. 7 experiment on a set whose frames carry a measured placement:
/// line crossings on the centre column of every frame, triangulated raw and adjusted, against
/// the true distance of the line from the field model. Frames are never used for fitting.
Result<DistanceEvaluation> evaluateDistances(const ImageSet &set, const FieldModel &field,
                                             const RobotConfig &config,
                                             const HeadGeometry &nominal = HeadGeometry::naoNominal());

} // namespace hm
