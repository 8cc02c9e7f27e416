#pragma once

#include "hm/core/result.h"
#include "hm/core/robot_config.h"

#include <opencv2/core/mat.hpp>

#include <string>
#include <vector>

namespace hm {

/// A headline number of a configuration, for following a robot over time.
struct HeadlineValue {
    std::string name; ///< e.g. "offset.pitch", "bottom.correction_mid", "top.lens.fx"
    std::string unit;
    double value = 0.0;
    double std = 0.0; ///< 0 where the configuration records none
};

/// The top/bottom offset, each camera's pitch correction (or, for the polynomial form, distance)
/// at the middle of its valid range and its height offset, each lens's fx, fy, u0, v0 and its
/// distortion at the image corner. Only what the configuration has.
std::vector<HeadlineValue> headlineValues(const RobotConfig &config);

struct HistoryEntry {
    std::string file;
    std::string date_utc; ///< the newest provenance date, "" when the file has none
    RobotConfig config;
};

struct ConfigHistory {
    std::string robot_id;
    std::vector<HistoryEntry> entries;   ///< oldest first; undated last, by file name
    std::vector<std::string> unreadable; ///< "file: reason" for configurations that fail to parse
};

/// Every hmanager configuration under `dir` (recursively; other files are ignored), of one robot:
/// `robot_id`, or the only robot found. Several robots without `robot_id` is an error listing them.
Result<ConfigHistory> loadConfigHistory(const std::string &dir, const std::string &robot_id = "");

/// One panel per headline value that at least two entries have: value with its standard error
/// against the calibration's position in time. BGR.
cv::Mat plotConfigHistory(const ConfigHistory &history, int width = 900);

} // namespace hm
