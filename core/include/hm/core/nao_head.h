#pragma once

#include "hm/core/camera_model.h"
#include "hm/core/result.h"

#include <Eigen/Geometry>

#include <optional>
#include <string>

namespace hm {

enum class CameraId { Top, Bottom };

std::string toString(CameraId camera);
std::optional<CameraId> cameraIdFromString(const std::string &name);

/// Head joint angles. Pitch positive looks down (NAOqi HeadPitch), yaw positive turns left.
struct HeadAngles {
    double yaw_rad = 0.0;
    double pitch_rad = 0.0;
};

/// Where a camera sits on the head. Offset is from the neck joint in the head frame (x forward,
/// y left, z up) in mm; tilt is the downward rotation of the optical axis about the head's y axis;
/// roll (about the optical axis) and yaw (about the head's z axis) are mount errors, nominally 0.
struct CameraMount {
    Eigen::Vector3d offset_mm = Eigen::Vector3d::Zero();
    double tilt_rad = 0.0;
    double roll_rad = 0.0;
    double yaw_rad = 0.0;
};

/// The kinematic chain ground -> neck -> head -> camera of a standing Nao.
struct HeadGeometry {
    /// Height of the neck joint (yaw and pitch axes meet there) above the ground, mm.
    double neck_height_mm = 0.0;
    CameraMount top;
    CameraMount bottom;

    /// Nominal Nao geometry (docs/conventions.md): tilts 1.2° / 39.7°, offsets (58.71, 0, 63.64) and
    /// (50.71, 0, 17.74) mm, top camera about 520 mm above the ground at zero pitch.
    static HeadGeometry naoNominal();
    const CameraMount &mount(CameraId camera) const;
    CameraMount &mount(CameraId camera);
};

/// Nominal Nao V6 camera: 56.3° x 43.7° field of view, principal point at the image centre. What a
/// planner assumes before any calibration.
Intrinsics naoV6NominalIntrinsics(int width = 640, int height = 480);

/// T_robot_camera for the optical frame (x right, y down, z forward) of one camera.
Eigen::Isometry3d robotFromCamera(const HeadGeometry &geometry, CameraId camera,
                                  const HeadAngles &head);

/// Height of a camera's optical centre above the ground, as the head kinematics give it.
double cameraHeightMm(const HeadGeometry &geometry, CameraId camera, const HeadAngles &head);

/// Where a pixel's ray meets the ground, in the robot frame.
struct GroundPoint {
    enum class Kind { Ground, AboveHorizon, OutsideLens };
    Kind kind = Kind::AboveHorizon;
    Eigen::Vector2d robot_xy_mm = Eigen::Vector2d::Zero();
    double distance_mm = 0.0; ///< from the robot origin (between the feet)
    double bearing_rad = 0.0; ///< atan2(y, x) in the robot frame, positive to the left

    bool onGround() const { return kind == Kind::Ground; }
};

/// A posed camera: model plus T_robot_camera. Converts between pixels and ground points by exact
/// ray-plane intersection.
class CameraView
{
public:
    CameraView() = default;
    CameraView(CameraModel model, Eigen::Isometry3d robot_from_camera);

    const CameraModel &model() const { return m_model; }
    const Eigen::Isometry3d &robotFromCamera() const { return m_robot_from_camera; }

    /// Distorted pixel -> ground point. A ray at or above the horizon is reported as
    /// AboveHorizon, never as a huge distance.
    GroundPoint pixelToGround(const Eigen::Vector2d &distorted_px) const;
    /// Ray through a distorted pixel, in the robot frame (unit vector); empty outside the lens.
    std::optional<Eigen::Vector3d> rayInRobot(const Eigen::Vector2d &distorted_px) const;
    /// Point in the robot frame (mm) -> distorted pixel; empty behind the camera or off the lens.
    std::optional<Eigen::Vector2d> robotToPixel(const Eigen::Vector3d &p_robot_mm) const;
    std::optional<Eigen::Vector2d> groundToPixel(const Eigen::Vector2d &robot_xy_mm) const;
    /// True when the pixel lies inside the image (with an optional margin in pixels).
    bool inImage(const Eigen::Vector2d &px, double margin_px = 0.0) const;

private:
    CameraModel m_model;
    Eigen::Isometry3d m_robot_from_camera = Eigen::Isometry3d::Identity();
};

/// Robot placement on the field: position of the robot origin in the field frame and heading
/// (rotation about z, 0 = facing +x, the opponent goal).
struct Placement {
    double x_mm = 0.0;
    double y_mm = 0.0;
    double heading_rad = 0.0;

    Eigen::Isometry2d fieldFromRobot() const;
    Eigen::Vector2d toField(const Eigen::Vector2d &robot_xy) const;
    Eigen::Vector2d toRobot(const Eigen::Vector2d &field_xy) const;
};

/// "X,Y,HEADING" in mm, mm and whole degrees, as `--placement` takes a placement.
std::string placementArgument(const Placement &p);

} // namespace hm
