#pragma once

#include <array>
#include <cstddef>

namespace hm::agent {

/// The 25 joints of a Nao V6 in LoLA's order: every "Position" and "Stiffness" array LoLA sends
/// or takes is indexed so (docs/agent.md lists the order).
enum Joint : std::size_t {
    HeadYaw, HeadPitch,
    LShoulderPitch, LShoulderRoll, LElbowYaw, LElbowRoll, LWristYaw,
    LHipYawPitch, LHipRoll, LHipPitch, LKneePitch, LAnklePitch, LAnkleRoll,
    RHipRoll, RHipPitch, RKneePitch, RAnklePitch, RAnkleRoll,
    RShoulderPitch, RShoulderRoll, RElbowYaw, RElbowRoll, RWristYaw,
    LHand, RHand,
    kJointCount
};

using JointArray = std::array<double, kJointCount>;

/// LoLA's joint name of an index ("HeadYaw", ...).
const char *jointName(std::size_t joint);

} // namespace hm::agent
