#pragma once

#include "hm/core/camera_model.h"
#include "hm/core/nao_head.h"
#include "hm/core/result.h"

#include <Eigen/Core>

namespace hm {

/// Reachable head joint range of a Nao (rad), as NAOqi documents it (ignoring the yaw-dependent
/// pitch limits near the shoulders).
struct HeadLimits {
    double min_yaw_rad = -2.0857;
    double max_yaw_rad = 2.0857;
    double min_pitch_rad = -0.6720;
    double max_pitch_rad = 0.5149;

    bool contains(const HeadAngles &a) const;
};

/// Head angles that put a point of the robot frame (mm) on a given distorted pixel of a camera,
/// by Gauss-Newton on (yaw, pitch) starting from `start`. Fails when the point cannot be brought
/// there (outside the head's range, behind the camera, no convergence).
Result<HeadAngles> aimCamera(const HeadGeometry &geometry, const CameraModel &model,
                             CameraId camera, const Eigen::Vector3d &p_robot_mm,
                             const Eigen::Vector2d &target_px, HeadAngles start = {},
                             const HeadLimits &limits = {});

} // namespace hm
