#pragma once

#include "hm/agent/joints.h"
#include "hm/core/result.h"

#include <string>

namespace hm::agent {

/// A joint table: target position and holding stiffness of every joint.
struct Posture {
    JointArray position_rad{};
    JointArray stiffness{};
};

/// Reads a posture file (resources/agent/stand.xml, sit.xml): a <posture> element with one
///   <joint name="HeadYaw" position_rad="0" stiffness="0.6"/>
/// per joint, every one of the 25 exactly once, stiffness within 0..1. Only that subset of XML
/// (no entities, no comments inside elements) is read; the file is bounded to 64 KiB.
Result<Posture> parsePosture(const std::string &xml);
Result<Posture> loadPosture(const std::string &path);

} // namespace hm::agent
