#pragma once

#include "hm/core/robot_config.h"

#include <optional>
#include <string>
#include <vector>

namespace hm {

/// One calibrated value in two configurations of the same robot.
struct ValueChange {
    std::string name;  ///< e.g. "bottom.lens.fx", "offset.pitch"
    std::string unit;  ///< "px", "deg", "mm", ""
    double old_value = 0.0;
    double new_value = 0.0;
    double old_std = 0.0; ///< 0 where the configuration records no uncertainty
    double new_std = 0.0;
    double delta() const { return new_value - old_value; }
    /// Combined standard error of the difference, sqrt(old_std^2 + new_std^2); 0 when unknown.
    double sigma() const;
    /// |delta| / sigma, or nullopt when no uncertainty is recorded on either side.
    std::optional<double> zScore() const;
};

struct ConfigComparison {
    std::vector<ValueChange> values; ///< values present in both, in a fixed order
    std::vector<std::string> only_old; ///< parts the old configuration has and the new lacks
    std::vector<std::string> only_new;
    std::vector<std::string> notes;  ///< parts that cannot be compared value by value, and why
    /// Values whose change exceeds `threshold` combined standard errors.
    std::vector<const ValueChange *> moved(double threshold = 3.0) const;
};

/// Compares two configurations of one robot value by value: the top/bottom offset, each camera's
/// pitch profile evaluated at the middle and the ends of the angle range both fits saw (with the
/// standard error from the coefficients' errors; their correlation is not stored, so it is an
/// approximation) and its height offset, and each camera's lens (fx, fy, u0, v0, the distortion
/// terms, and the distortion at the image corner). A value is compared only when both sides have
/// it in the same form.
ConfigComparison compareConfigs(const RobotConfig &old_config, const RobotConfig &new_config);

} // namespace hm
