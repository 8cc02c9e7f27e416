#pragma once
// The real Nao V6 frames of tests/core/data/nao-v6-uva/ (pointN/ folders, each with a record.csv of
// the robot's sensor readings; its README says where they come from): where they are and how to
// read a point's head angles.
#include "hm/core/nao_head.h"

#include <fstream>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

namespace hmtest {

inline std::string realNaoDir()
{
    return std::string(HM_TEST_DATA_DIR) + "/nao-v6-uva";
}

/// Head angles (sensor readings) from a point's record.csv; nullopt when it is missing or short.
inline std::optional<hm::HeadAngles> readRealHead(const std::string &csv)
{
    std::ifstream in(csv);
    std::string header, values;
    if (!std::getline(in, header) || !std::getline(in, values))
        return std::nullopt;
    std::vector<std::string> cells;
    std::stringstream ss(values);
    for (std::string cell; std::getline(ss, cell, ',');)
        cells.push_back(cell);
    if (cells.size() < 5)
        return std::nullopt;
    return hm::HeadAngles{std::stod(cells[4]), std::stod(cells[2])}; // headyawsens, headpitchsens
}

} // namespace hmtest
