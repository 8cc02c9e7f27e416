#include "hm/core/head_aiming.h"

#include <Eigen/Dense>

#include <cmath>
#include <string>

namespace hm {

bool HeadLimits::contains(const HeadAngles &a) const
{
    return a.yaw_rad >= min_yaw_rad && a.yaw_rad <= max_yaw_rad && a.pitch_rad >= min_pitch_rad &&
           a.pitch_rad <= max_pitch_rad;
}

Result<HeadAngles> aimCamera(const HeadGeometry &geometry, const CameraModel &model,
                             CameraId camera, const Eigen::Vector3d &p_robot_mm,
                             const Eigen::Vector2d &target_px, HeadAngles start,
                             const HeadLimits &limits)
{
    auto pixelAt = [&](const HeadAngles &a) {
        const CameraView view(model, robotFromCamera(geometry, camera, a));
        return view.robotToPixel(p_robot_mm);
    };
    // Start looking straight at the point's bearing so that it is in front of the camera.
    HeadAngles a = start;
    if (!pixelAt(a))
        a.yaw_rad = std::atan2(p_robot_mm.y(), p_robot_mm.x());
    constexpr double kStep = 1e-6;
    for (int it = 0; it < 50; ++it) {
        auto px = pixelAt(a);
        if (!px)
            return makeError("aimCamera: the point is behind the " + toString(camera) +
                             " camera or outside its lens");
        const Eigen::Vector2d r = *px - target_px;
        if (r.norm() < 1e-6)
            break;
        Eigen::Matrix2d J;
        for (int k = 0; k < 2; ++k) {
            HeadAngles b = a;
            (k == 0 ? b.yaw_rad : b.pitch_rad) += kStep;
            auto pb = pixelAt(b);
            if (!pb)
                return makeError("aimCamera: lost the point while aiming");
            J.col(k) = (*pb - *px) / kStep;
        }
        if (std::abs(J.determinant()) < 1e-9)
            return makeError("aimCamera: the head cannot move the point on the image (singular)");
        Eigen::Vector2d delta = J.colPivHouseholderQr().solve(-r);
        // Limit a step to about 10 degrees: far from the solution the linearisation is poor.
        const double n = delta.norm();
        if (n > 0.17)
            delta *= 0.17 / n;
        a.yaw_rad += delta.x();
        a.pitch_rad += delta.y();
        if (it == 49)
            return makeError("aimCamera: no convergence");
    }
    if (!limits.contains(a))
        return makeError("aimCamera: needs head yaw " + std::to_string(a.yaw_rad) + " rad, pitch " +
                         std::to_string(a.pitch_rad) + " rad, outside the head's range");
    return a;
}

} // namespace hm
