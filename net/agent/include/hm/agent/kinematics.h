#pragma once

// Camera heights from the measured joint angles through the Nao V6's nominal kinematic chain
// (sole -> ankle -> knee -> hip -> torso -> neck -> camera), with plain 3x3 rotations so that the
// agent links no linear-algebra library.

#include "hm/agent/joints.h"
#include "hm/agent/protocol.h"
#include "hm/core/result.h"

#include <string>

namespace hm::agent {

/// Link lengths of the chain, mm (resources/agent/nao-v6-links.xml; a robot may carry its own).
struct NaoLinks {
    double neck_offset_z_mm = 126.5;  ///< torso origin up to the head yaw/pitch axes
    double hip_offset_y_mm = 50.0;    ///< torso origin sideways to each hip
    double hip_offset_z_mm = 85.0;    ///< torso origin down to the hips
    double thigh_length_mm = 100.0;
    double tibia_length_mm = 102.9;
    double foot_height_mm = 45.19;    ///< ankle axes above the sole
    /// Optical centres from the head yaw/pitch axes in the head frame (x forward, z up).
    double top_x_mm = 58.71, top_y_mm = 0.0, top_z_mm = 63.64;
    double bottom_x_mm = 50.71, bottom_y_mm = 0.0, bottom_z_mm = 17.74;
};

/// Reads a links file: <nao-links> with <link name="NeckOffsetZ" mm="126.5"/> for each of
/// NeckOffsetZ, HipOffsetY, HipOffsetZ, ThighLength, TibiaLength, FootHeight, and
/// <camera name="top|bottom" x_mm y_mm z_mm/>; every one exactly once, lengths positive.
Result<NaoLinks> parseNaoLinks(const std::string &xml);
Result<NaoLinks> loadNaoLinks(const std::string &path);

/// Height of the camera's optical centre above the ground, mm, with the measured joints: the
/// robot stands on the sole that is lowest, that sole flat on the ground.
double cameraHeightMm(const NaoLinks &links, Camera camera, const JointArray &position_rad);

} // namespace hm::agent
