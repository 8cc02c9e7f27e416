#include "hm/core/nao_head.h"

#include "hm/core/units.h"

#include <cmath>
#include <cstdio>

namespace hm {

namespace {

Eigen::Matrix3d rotX(double a)
{
    return Eigen::AngleAxisd(a, Eigen::Vector3d::UnitX()).toRotationMatrix();
}
Eigen::Matrix3d rotY(double a)
{
    return Eigen::AngleAxisd(a, Eigen::Vector3d::UnitY()).toRotationMatrix();
}
Eigen::Matrix3d rotZ(double a)
{
    return Eigen::AngleAxisd(a, Eigen::Vector3d::UnitZ()).toRotationMatrix();
}

// Columns are the optical frame's axes (x right, y down, z forward) in the camera's forward frame
// (x forward, y left, z up).
Eigen::Matrix3d forwardFromOptical()
{
    Eigen::Matrix3d m;
    m << 0, 0, 1, -1, 0, 0, 0, -1, 0;
    return m;
}

// Rays this close to horizontal meet the ground kilometres away; treat them as the horizon.
constexpr double kHorizonRayZ = -1e-6;

} // namespace

std::string toString(CameraId camera)
{
    return camera == CameraId::Top ? "top" : "bottom";
}

std::optional<CameraId> cameraIdFromString(const std::string &name)
{
    if (name == "top")
        return CameraId::Top;
    if (name == "bottom")
        return CameraId::Bottom;
    return std::nullopt;
}

HeadGeometry HeadGeometry::naoNominal()
{
    HeadGeometry g;
    g.top.offset_mm = Eigen::Vector3d(58.71, 0.0, 63.64);
    g.top.tilt_rad = degToRad(1.2);
    g.bottom.offset_mm = Eigen::Vector3d(50.71, 0.0, 17.74);
    g.bottom.tilt_rad = degToRad(39.7);
    // The top camera stands about 520 mm above the ground at zero head pitch.
    g.neck_height_mm = 520.0 - g.top.offset_mm.z();
    return g;
}

Intrinsics naoV6NominalIntrinsics(int width, int height)
{
    return Intrinsics::fromFov(width, height, degToRad(56.3), degToRad(43.7));
}

const CameraMount &HeadGeometry::mount(CameraId camera) const
{
    return camera == CameraId::Top ? top : bottom;
}

CameraMount &HeadGeometry::mount(CameraId camera)
{
    return camera == CameraId::Top ? top : bottom;
}

Eigen::Isometry3d robotFromCamera(const HeadGeometry &geometry, CameraId camera,
                                  const HeadAngles &head)
{
    const CameraMount &m = geometry.mount(camera);
    Eigen::Isometry3d robot_from_head = Eigen::Isometry3d::Identity();
    robot_from_head.translation() = Eigen::Vector3d(0.0, 0.0, geometry.neck_height_mm);
    // Positive rotation about y turns +x downwards, so positive pitch looks down as in NAOqi.
    robot_from_head.linear() = rotZ(head.yaw_rad) * rotY(head.pitch_rad);

    Eigen::Isometry3d head_from_camera = Eigen::Isometry3d::Identity();
    head_from_camera.translation() = m.offset_mm;
    head_from_camera.linear() =
        rotZ(m.yaw_rad) * rotY(m.tilt_rad) * rotX(m.roll_rad) * forwardFromOptical();
    return robot_from_head * head_from_camera;
}

double cameraHeightMm(const HeadGeometry &geometry, CameraId camera, const HeadAngles &head)
{
    return robotFromCamera(geometry, camera, head).translation().z();
}

CameraView::CameraView(CameraModel model, Eigen::Isometry3d robot_from_camera)
    : m_model(std::move(model)), m_robot_from_camera(robot_from_camera)
{
}

std::optional<Eigen::Vector3d> CameraView::rayInRobot(const Eigen::Vector2d &distorted_px) const
{
    auto ray = m_model.ray(distorted_px);
    if (!ray)
        return std::nullopt;
    return m_robot_from_camera.linear() * *ray;
}

GroundPoint CameraView::pixelToGround(const Eigen::Vector2d &distorted_px) const
{
    GroundPoint g;
    auto ray = rayInRobot(distorted_px);
    if (!ray) {
        g.kind = GroundPoint::Kind::OutsideLens;
        return g;
    }
    const Eigen::Vector3d c = m_robot_from_camera.translation();
    if (ray->z() > kHorizonRayZ || c.z() <= 0.0) {
        g.kind = GroundPoint::Kind::AboveHorizon;
        return g;
    }
    const double t = -c.z() / ray->z();
    const Eigen::Vector3d p = c + t * *ray;
    g.kind = GroundPoint::Kind::Ground;
    g.robot_xy_mm = p.head<2>();
    g.distance_mm = g.robot_xy_mm.norm();
    g.bearing_rad = std::atan2(p.y(), p.x());
    return g;
}

std::optional<Eigen::Vector2d> CameraView::robotToPixel(const Eigen::Vector3d &p_robot_mm) const
{
    return m_model.project(m_robot_from_camera.inverse() * p_robot_mm);
}

std::optional<Eigen::Vector2d> CameraView::groundToPixel(const Eigen::Vector2d &robot_xy_mm) const
{
    return robotToPixel(Eigen::Vector3d(robot_xy_mm.x(), robot_xy_mm.y(), 0.0));
}

bool CameraView::inImage(const Eigen::Vector2d &px, double margin_px) const
{
    const Intrinsics &in = m_model.intrinsics();
    return px.x() >= -0.5 + margin_px && px.y() >= -0.5 + margin_px &&
           px.x() <= in.width - 0.5 - margin_px && px.y() <= in.height - 0.5 - margin_px;
}

Eigen::Isometry2d Placement::fieldFromRobot() const
{
    Eigen::Isometry2d t = Eigen::Isometry2d::Identity();
    t.translation() = Eigen::Vector2d(x_mm, y_mm);
    t.linear() = Eigen::Rotation2Dd(heading_rad).toRotationMatrix();
    return t;
}

Eigen::Vector2d Placement::toField(const Eigen::Vector2d &robot_xy) const
{
    return fieldFromRobot() * robot_xy;
}

Eigen::Vector2d Placement::toRobot(const Eigen::Vector2d &field_xy) const
{
    return fieldFromRobot().inverse() * field_xy;
}

std::string placementArgument(const Placement &p)
{
    char text[96];
    std::snprintf(text, sizeof text, "%.0f,%.0f,%.0f", p.x_mm, p.y_mm, radToDeg(p.heading_rad));
    return text;
}

} // namespace hm
