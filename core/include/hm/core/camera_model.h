#pragma once

#include "hm/core/result.h"

#include <Eigen/Core>

#include <array>
#include <optional>
#include <string>

namespace hm {

/// Pinhole parameters in pixels. (0,0) is the centre of the top-left pixel, u right, v down.
struct Intrinsics {
    int width = 640;
    int height = 480;
    double fx = 0.0;
    double fy = 0.0;
    double u0 = 0.0;
    double v0 = 0.0;

    /// Pinhole with the principal point at the image centre and the given full fields of view.
    static Intrinsics fromFov(int width, int height, double hfov_rad, double vfov_rad);
    /// Full horizontal / vertical field of view implied by fx, fy and the image size.
    double hfovRad() const;
    double vfovRad() const;
};

enum class DistortionModel {
    None,
    /// The paper's eq. 1: per image axis, du = (u-u0)(k1u r^2 + k2u r^4 + k3u r^8), same for v.
    PerAxisRadial,
    /// Brown-Conrady radial terms shared by both axes: factor k1 r^2 + k2 r^4 + k3 r^6.
    Brown,
};

std::string toString(DistortionModel model);
std::optional<DistortionModel> distortionModelFromString(const std::string &name);

/// Radial distortion coefficients. For Brown, k_u holds k1..k3 and k_v must equal k_u.
/// r^2 = x^2 + y^2 in normalised ideal coordinates x = (u-u0)/fx, y = (v-v0)/fy.
struct Distortion {
    DistortionModel model = DistortionModel::None;
    std::array<double, 3> k_u{0.0, 0.0, 0.0};
    std::array<double, 3> k_v{0.0, 0.0, 0.0};

    static Distortion none() { return {}; }
    static Distortion perAxis(std::array<double, 3> ku, std::array<double, 3> kv);
    static Distortion brown(double k1, double k2, double k3);

    /// Relative displacement factor of each axis at squared normalised radius r2.
    double factorU(double r2) const;
    double factorV(double r2) const;
};

/// A camera: intrinsics plus lens distortion. Pixels are "distorted" (what the sensor records)
/// or "ideal" (what a perfect pinhole with the same intrinsics would record).
class CameraModel
{
public:
    CameraModel() = default;
    CameraModel(Intrinsics intrinsics, Distortion distortion = {});

    const Intrinsics &intrinsics() const { return m_intrinsics; }
    const Distortion &distortion() const { return m_distortion; }

    /// Ideal pinhole pixel -> distorted pixel (closed form).
    Eigen::Vector2d distort(const Eigen::Vector2d &ideal_px) const;
    /// Distorted pixel -> ideal pixel, by Newton iteration with a convergence check. Fails with a
    /// clear message when the pixel lies outside the region where the distortion is invertible.
    Result<Eigen::Vector2d> undistort(const Eigen::Vector2d &distorted_px) const;

    /// Point in the camera's optical frame (x right, y down, z forward; mm) -> distorted pixel.
    /// Empty when the point is not in front of the camera or outside the valid lens region.
    std::optional<Eigen::Vector2d> project(const Eigen::Vector3d &p_camera) const;
    /// Distorted pixel -> unit ray in the optical frame.
    Result<Eigen::Vector3d> ray(const Eigen::Vector2d &distorted_px) const;

    /// Largest normalised ideal radius up to which the distortion map is monotonic and therefore
    /// invertible (at least the image corners for a valid calibration).
    double validRadius() const { return m_valid_radius; }
    /// True when the distortion is monotonic over the whole image (OpenCV's rule: a non-monotonic
    /// radial distortion means a failed calibration).
    bool monotonicOverImage() const;
    /// Normalised ideal radius of the farthest image corner (pinhole, no distortion).
    double cornerRadius() const;

private:
    Intrinsics m_intrinsics;
    Distortion m_distortion;
    double m_valid_radius = 0.0;
};

} // namespace hm
