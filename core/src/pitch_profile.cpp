#include "hm/core/pitch_profile.h"

#include <cmath>

namespace hm {

double evaluateProfilePolynomial(const PitchProfile &profile, double x)
{
    const double t = (x - profile.centre_rad) / profile.scale_rad;
    double value = 0.0;
    for (auto it = profile.coefficients.rbegin(); it != profile.coefficients.rend(); ++it)
        value = value * t + *it;
    return value;
}

Eigen::VectorXd profileBasis(const PitchProfile &profile, double x)
{
    const double t = (x - profile.centre_rad) / profile.scale_rad;
    Eigen::VectorXd b(Eigen::Index(profile.coefficients.size()));
    double tj = 1.0;
    for (Eigen::Index j = 0; j < b.size(); ++j, tj *= t)
        b(j) = tj;
    return b;
}

double profileStdErrorAt(const PitchProfile &p, double x)
{
    const Eigen::VectorXd b = profileBasis(p, x);
    const std::size_t n = std::size_t(b.size());
    if (p.covariance.size() == n * (n + 1) / 2) {
        double var = 0.0;
        std::size_t k = 0;
        for (std::size_t i = 0; i < n; ++i)
            for (std::size_t j = i; j < n; ++j, ++k)
                var += (i == j ? 1.0 : 2.0) * p.covariance[k] * b(Eigen::Index(i)) * b(Eigen::Index(j));
        return std::sqrt(std::max(0.0, var));
    }
    double var = 0.0;
    for (std::size_t j = 0; j < p.std_errors.size() && Eigen::Index(j) < b.size(); ++j)
        var += (p.std_errors[j] * b(Eigen::Index(j))) * (p.std_errors[j] * b(Eigen::Index(j)));
    return std::sqrt(var);
}

double correctedPitchRad(const PitchProfile &profile, double reading_rad)
{
    return reading_rad + evaluateProfilePolynomial(profile, reading_rad);
}

Result<double> pixelAngleBelowAxisRad(const CameraModel &lens, const Eigen::Vector2d &pixel)
{
    auto ideal = lens.undistort(pixel);
    if (!ideal)
        return ideal.error();
    const Intrinsics &in = lens.intrinsics();
    return std::atan((ideal->y() - in.v0) / in.fy);
}

namespace {

HeadGeometry rolled(const HeadGeometry &nominal, CameraId camera, double mount_roll_rad)
{
    HeadGeometry g = nominal;
    (camera == CameraId::Top ? g.top : g.bottom).roll_rad += mount_roll_rad;
    return g;
}

} // namespace

CameraView adjustedView(const HeadGeometry &nominal, CameraId camera, const HeadAngles &reading,
                        const CameraModel &lens, const PitchProfile &profile, const MountCorrection &mount)
{
    HeadGeometry g = rolled(nominal, camera, mount.roll_rad);
    g.neck_height_mm += profile.height_offset_mm;
    (camera == CameraId::Top ? g.top : g.bottom).tilt_rad += mount.tilt_rad;
    const HeadAngles corrected{reading.yaw_rad, correctedPitchRad(profile, reading.pitch_rad) - mount.tilt_rad};
    return CameraView(lens, robotFromCamera(g, camera, corrected));
}

const LensCalibration *calibratedLens(const RobotConfig *config, CameraId camera, int width, int height)
{
    if (!config)
        return nullptr;
    const std::optional<LensCalibration> &l = config->camera(camera).lens;
    return l && l->intrinsics.width == width && l->intrinsics.height == height ? &*l : nullptr;
}

CameraModel configuredLens(const RobotConfig *config, CameraId camera, int width, int height)
{
    if (const LensCalibration *l = calibratedLens(config, camera, width, height))
        return CameraModel(l->inUse(), l->distortion);
    return CameraModel(naoV6NominalIntrinsics(width, height));
}

CameraModel intrinsicFitLens(const RobotConfig *config, CameraId camera, int width, int height)
{
    if (const LensCalibration *l = calibratedLens(config, camera, width, height))
        return CameraModel(l->intrinsics, l->distortion);
    return CameraModel(naoV6NominalIntrinsics(width, height));
}

CameraView calibratedView(const RobotConfig &config, CameraId camera, const HeadAngles &reading,
                          int width, int height, const HeadGeometry &nominal)
{
    const CameraCalibration &cal = config.camera(camera);
    const CameraModel lens = configuredLens(&config, camera, width, height);
    const MountCorrection mount = cal.mount.value_or(MountCorrection{});
    if (cal.pitch_profile && cal.pitch_profile->form == PitchProfile::Form::AngleCorrection)
        return adjustedView(nominal, camera, reading, lens, *cal.pitch_profile, mount);
    return CameraView(lens, robotFromCamera(rolled(nominal, camera, mount.roll_rad), camera, reading));
}

GroundPoint triangulate(const HeadGeometry &nominal, CameraId camera, const HeadAngles &reading,
                        const CameraModel &lens, const PitchProfile &profile,
                        const Eigen::Vector2d &pixel, const MountCorrection &mount)
{
    if (profile.form == PitchProfile::Form::AngleCorrection)
        return adjustedView(nominal, camera, reading, lens, profile, mount).pixelToGround(pixel);

    // Paper form: distance from the camera's foot point along the pixel's bearing.
    const CameraView view(lens, robotFromCamera(rolled(nominal, camera, mount.roll_rad), camera, reading));
    GroundPoint g;
    auto ray = view.rayInRobot(pixel);
    auto angle = pixelAngleBelowAxisRad(lens, pixel);
    if (!ray || !angle) {
        g.kind = GroundPoint::Kind::OutsideLens;
        return g;
    }
    const double alpha = reading.pitch_rad + nominal.mount(camera).tilt_rad + *angle;
    const double d = evaluateProfilePolynomial(profile, alpha);
    const Eigen::Vector2d horizontal = ray->head<2>();
    if (!(d > 0.0) || horizontal.norm() < 1e-9 || alpha <= 0.0) {
        g.kind = GroundPoint::Kind::AboveHorizon;
        return g;
    }
    const Eigen::Vector2d foot = view.robotFromCamera().translation().head<2>();
    g.kind = GroundPoint::Kind::Ground;
    g.robot_xy_mm = foot + d * horizontal.normalized();
    g.distance_mm = g.robot_xy_mm.norm();
    g.bearing_rad = std::atan2(g.robot_xy_mm.y(), g.robot_xy_mm.x());
    return g;
}

} // namespace hm
