#include "hm/core/camera_model.h"

#include <Eigen/Dense>

#include <algorithm>
#include <cmath>
#include <limits>

namespace hm {

namespace {

// Largest normalised radius we consider at all: far beyond any Nao lens (the V6 image corner is
// at about 0.67), but the scan must stop somewhere.
constexpr double kMaxRadius = 4.0;
constexpr int kNewtonIterations = 60;
// Newton stops when a step moves the estimate by less than this (normalised units). With fx about
// 550 px it is far below the 1e-6 px round trip we promise.
constexpr double kNewtonTolerance = 1e-13;

// Derivative of a distortion factor with respect to r^2.
double factorDerivative(DistortionModel model, const std::array<double, 3> &k, double r2)
{
    switch (model) {
    case DistortionModel::None:
        return 0.0;
    case DistortionModel::PerAxisRadial:
        return k[0] + 2.0 * k[1] * r2 + 4.0 * k[2] * r2 * r2 * r2;
    case DistortionModel::Brown:
        return k[0] + 2.0 * k[1] * r2 + 3.0 * k[2] * r2 * r2;
    }
    return 0.0;
}

double factor(DistortionModel model, const std::array<double, 3> &k, double r2)
{
    switch (model) {
    case DistortionModel::None:
        return 0.0;
    case DistortionModel::PerAxisRadial: {
        const double r4 = r2 * r2;
        return k[0] * r2 + k[1] * r4 + k[2] * r4 * r4;
    }
    case DistortionModel::Brown:
        return r2 * (k[0] + r2 * (k[1] + r2 * k[2]));
    }
    return 0.0;
}

// The map (x, y) -> (x (1 + fu(r2)), y (1 + fv(r2))) and its Jacobian.
struct MapEval {
    Eigen::Vector2d value;
    Eigen::Matrix2d jacobian;
};

MapEval evalMap(const Distortion &d, const Eigen::Vector2d &p)
{
    const double r2 = p.squaredNorm();
    const double fu = d.factorU(r2);
    const double fv = d.factorV(r2);
    const double dfu = factorDerivative(d.model, d.k_u, r2);
    const double dfv = factorDerivative(d.model, d.model == DistortionModel::Brown ? d.k_u : d.k_v,
                                        r2);
    MapEval e;
    e.value = Eigen::Vector2d(p.x() * (1.0 + fu), p.y() * (1.0 + fv));
    e.jacobian << 1.0 + fu + 2.0 * p.x() * p.x() * dfu, 2.0 * p.x() * p.y() * dfu,
        2.0 * p.x() * p.y() * dfv, 1.0 + fv + 2.0 * p.y() * p.y() * dfv;
    return e;
}

} // namespace

Intrinsics Intrinsics::fromFov(int width, int height, double hfov_rad, double vfov_rad)
{
    Intrinsics in;
    in.width = width;
    in.height = height;
    // The image spans [-0.5, width - 0.5] because (0,0) is the centre of the top-left pixel.
    in.fx = 0.5 * width / std::tan(0.5 * hfov_rad);
    in.fy = 0.5 * height / std::tan(0.5 * vfov_rad);
    in.u0 = 0.5 * (width - 1);
    in.v0 = 0.5 * (height - 1);
    return in;
}

double Intrinsics::hfovRad() const
{
    return 2.0 * std::atan(0.5 * width / fx);
}

double Intrinsics::vfovRad() const
{
    return 2.0 * std::atan(0.5 * height / fy);
}

std::string toString(DistortionModel model)
{
    switch (model) {
    case DistortionModel::None:
        return "none";
    case DistortionModel::PerAxisRadial:
        return "per-axis-radial";
    case DistortionModel::Brown:
        return "brown";
    }
    return "none";
}

std::optional<DistortionModel> distortionModelFromString(const std::string &name)
{
    for (auto m : {DistortionModel::None, DistortionModel::PerAxisRadial, DistortionModel::Brown})
        if (toString(m) == name)
            return m;
    return std::nullopt;
}

Distortion Distortion::perAxis(std::array<double, 3> ku, std::array<double, 3> kv)
{
    Distortion d;
    d.model = DistortionModel::PerAxisRadial;
    d.k_u = ku;
    d.k_v = kv;
    return d;
}

Distortion Distortion::brown(double k1, double k2, double k3)
{
    Distortion d;
    d.model = DistortionModel::Brown;
    d.k_u = {k1, k2, k3};
    d.k_v = d.k_u;
    return d;
}

double Distortion::factorU(double r2) const
{
    return factor(model, k_u, r2);
}

double Distortion::factorV(double r2) const
{
    return factor(model, model == DistortionModel::Brown ? k_u : k_v, r2);
}

CameraModel::CameraModel(Intrinsics intrinsics, Distortion distortion)
    : m_intrinsics(intrinsics), m_distortion(distortion)
{
    // The valid region is the disc around the centre in which the distortion map keeps a positive
    // Jacobian determinant in every direction: there it is one-to-one and Newton's method on it
    // converges. Beyond the first fold the lens model says nothing physical.
    m_valid_radius = kMaxRadius;
    if (m_distortion.model == DistortionModel::None)
        return;
    // March outwards in coarse steps to the first bad sample, then bisect to the fold: a fold
    // narrower than a step (5 px at Nao focal lengths) would be a lens no calibration produces.
    constexpr int kDirections = 12;
    constexpr double kStep = 0.01;
    auto good = [&](double r, const Eigen::Vector2d &dir) {
        const MapEval e = evalMap(m_distortion, r * dir);
        return e.jacobian.determinant() > 0.0 && e.jacobian(0, 0) > 0.0 && e.jacobian(1, 1) > 0.0;
    };
    for (int i = 0; i <= kDirections; ++i) {
        const double theta = 0.5 * 3.14159265358979323846 * i / kDirections;
        const Eigen::Vector2d dir(std::cos(theta), std::sin(theta));
        for (double r = kStep; r < m_valid_radius; r += kStep) {
            if (good(r, dir))
                continue;
            double lo = r - kStep, hi = r; // good at lo (or the centre), bad at hi
            while (hi - lo > 1e-6) {
                const double mid = 0.5 * (lo + hi);
                (good(mid, dir) ? lo : hi) = mid;
            }
            m_valid_radius = lo;
            break;
        }
    }
}

Eigen::Vector2d CameraModel::distort(const Eigen::Vector2d &ideal_px) const
{
    const Intrinsics &in = m_intrinsics;
    const Eigen::Vector2d p((ideal_px.x() - in.u0) / in.fx, (ideal_px.y() - in.v0) / in.fy);
    const double r2 = p.squaredNorm();
    return {ideal_px.x() + (ideal_px.x() - in.u0) * m_distortion.factorU(r2),
            ideal_px.y() + (ideal_px.y() - in.v0) * m_distortion.factorV(r2)};
}

Result<Eigen::Vector2d> CameraModel::undistort(const Eigen::Vector2d &distorted_px) const
{
    const Intrinsics &in = m_intrinsics;
    const Eigen::Vector2d target((distorted_px.x() - in.u0) / in.fx,
                                 (distorted_px.y() - in.v0) / in.fy);
    if (m_distortion.model == DistortionModel::None)
        return distorted_px;

    Eigen::Vector2d p = target;
    bool converged = false;
    for (int it = 0; it < kNewtonIterations; ++it) {
        const MapEval e = evalMap(m_distortion, p);
        const double det = e.jacobian.determinant();
        if (!(det > 0.0))
            break;
        const Eigen::Vector2d step = e.jacobian.inverse() * (e.value - target);
        p -= step;
        if (!std::isfinite(p.x()) || !std::isfinite(p.y()) || p.norm() > kMaxRadius)
            break;
        if (step.norm() < kNewtonTolerance * (1.0 + p.norm())) {
            converged = true;
            break;
        }
    }
    auto where = [&] {
        return "(" + std::to_string(distorted_px.x()) + ", " + std::to_string(distorted_px.y()) +
               ")";
    };
    if (!converged)
        return makeError("undistort: no convergence for pixel " + where() +
                         ": outside the region where the lens model is invertible");
    if (p.norm() > m_valid_radius)
        return makeError("undistort: pixel " + where() +
                         " lies beyond the lens model's valid radius " +
                         std::to_string(m_valid_radius));
    // A converged Newton step may still have landed on the wrong branch; insist on consistency.
    const Eigen::Vector2d back = evalMap(m_distortion, p).value;
    if ((back - target).norm() * std::max(in.fx, in.fy) > 1e-7)
        return makeError("undistort: inconsistent solution for pixel " + where());
    return Eigen::Vector2d(in.u0 + in.fx * p.x(), in.v0 + in.fy * p.y());
}

std::optional<Eigen::Vector2d> CameraModel::project(const Eigen::Vector3d &p_camera) const
{
    if (!(p_camera.z() > 1e-9))
        return std::nullopt;
    const double x = p_camera.x() / p_camera.z();
    const double y = p_camera.y() / p_camera.z();
    if (std::hypot(x, y) > m_valid_radius)
        return std::nullopt;
    const Intrinsics &in = m_intrinsics;
    return distort({in.u0 + in.fx * x, in.v0 + in.fy * y});
}

Result<Eigen::Vector3d> CameraModel::ray(const Eigen::Vector2d &distorted_px) const
{
    auto ideal = undistort(distorted_px);
    if (!ideal)
        return ideal.error();
    const Intrinsics &in = m_intrinsics;
    return Eigen::Vector3d((ideal->x() - in.u0) / in.fx, (ideal->y() - in.v0) / in.fy, 1.0)
        .normalized();
}

double CameraModel::cornerRadius() const
{
    const Intrinsics &in = m_intrinsics;
    const double du = std::max(in.u0 + 0.5, in.width - 0.5 - in.u0) / in.fx;
    const double dv = std::max(in.v0 + 0.5, in.height - 0.5 - in.v0) / in.fy;
    return std::hypot(du, dv);
}

bool CameraModel::monotonicOverImage() const
{
    const Intrinsics &in = m_intrinsics;
    const double us[2] = {-0.5, in.width - 0.5};
    const double vs[2] = {-0.5, in.height - 0.5};
    for (double u : us) {
        for (double v : vs) {
            auto ideal = undistort({u, v});
            if (!ideal)
                return false;
        }
    }
    // Every corner maps back inside the disc where the map is one-to-one, so the whole image is.
    return true;
}

} // namespace hm
