#pragma once
// A configuration holding a simulated robot's true lenses: what a perfect intrinsic calibration
// would give, so that a test of the extrinsic fit sees none of the lens fit's errors.
#include "hm/core/robot_config.h"
#include "hm/core/sim_truth.h"

namespace hmtest {

inline hm::RobotConfig trueLenses(const hm::SimTruth &truth)
{
    hm::RobotConfig lens;
    lens.robot_id = truth.robot_id;
    for (hm::CameraId c : {hm::CameraId::Top, hm::CameraId::Bottom}) {
        hm::LensCalibration l;
        l.intrinsics = truth.camera(c).intrinsics;
        l.distortion = truth.camera(c).distortion;
        lens.camera(c).lens = l;
    }
    return lens;
}

} // namespace hmtest
