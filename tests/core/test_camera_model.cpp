#include "hm/core/camera_model.h"
#include "hm/core/units.h"

#include <gtest/gtest.h>

#include <cmath>

using namespace hm;

namespace {

Intrinsics naoV6()
{
    return Intrinsics::fromFov(640, 480, degToRad(56.3), degToRad(43.7));
}

// Distortions a Nao lens can plausibly have, and one much stronger than any.
std::vector<Distortion> realisticDistortions()
{
    return {Distortion::perAxis({-0.08, 0.02, 0.0}, {-0.06, 0.01, 0.0}),
            Distortion::perAxis({-0.20, 0.08, 0.05}, {-0.14, -0.05, 0.05}),
            Distortion::perAxis({0.05, -0.03, 0.01}, {0.07, 0.0, -0.02}),
            Distortion::brown(-0.15, 0.05, -0.01), Distortion::brown(0.1, -0.02, 0.0)};
}

} // namespace

TEST(CameraModel, FovRoundTrip)
{
    const Intrinsics in = naoV6();
    EXPECT_NEAR(radToDeg(in.hfovRad()), 56.3, 1e-9);
    EXPECT_NEAR(radToDeg(in.vfovRad()), 43.7, 1e-9);
    EXPECT_DOUBLE_EQ(in.u0, 319.5);
    EXPECT_DOUBLE_EQ(in.v0, 239.5);
}

TEST(CameraModel, PaperModelMatchesEquationOne)
{
    // du = (u - u0)(k1u r^2 + k2u r^4 + k3u r^8), with r from the ideal normalised coordinates.
    const Intrinsics in = naoV6();
    const Distortion d = Distortion::perAxis({-0.1, 0.02, 0.3}, {-0.05, 0.01, -0.2});
    const CameraModel cam(in, d);
    const Eigen::Vector2d ideal(600.0, 30.0);
    const double x = (ideal.x() - in.u0) / in.fx, y = (ideal.y() - in.v0) / in.fy;
    const double r2 = x * x + y * y;
    const Eigen::Vector2d got = cam.distort(ideal);
    EXPECT_NEAR(got.x() - ideal.x(),
                (ideal.x() - in.u0) * (-0.1 * r2 + 0.02 * r2 * r2 + 0.3 * std::pow(r2, 4)), 1e-12);
    EXPECT_NEAR(got.y() - ideal.y(),
                (ideal.y() - in.v0) * (-0.05 * r2 + 0.01 * r2 * r2 - 0.2 * std::pow(r2, 4)), 1e-12);
}

TEST(CameraModel, BrownUsesSixthPower)
{
    const Intrinsics in = naoV6();
    const CameraModel cam(in, Distortion::brown(0.0, 0.0, 0.5));
    const Eigen::Vector2d ideal(500.0, 400.0);
    const double x = (ideal.x() - in.u0) / in.fx, y = (ideal.y() - in.v0) / in.fy;
    const double r2 = x * x + y * y;
    EXPECT_NEAR(cam.distort(ideal).x() - ideal.x(), (ideal.x() - in.u0) * 0.5 * r2 * r2 * r2, 1e-12);
}

TEST(CameraModel, UndistortInvertsDistortWithinMicroPixelOverWholeImage)
{
    for (const Distortion &d : realisticDistortions()) {
        const CameraModel cam(naoV6(), d);
        ASSERT_TRUE(cam.monotonicOverImage());
        double worst = 0.0;
        for (double v = -0.5; v <= 479.5; v += 4.0)
            for (double u = -0.5; u <= 639.5; u += 4.0) {
                auto ideal = cam.undistort({u, v});
                ASSERT_TRUE(ideal.ok()) << ideal.message();
                worst = std::max(worst, (cam.distort(*ideal) - Eigen::Vector2d(u, v)).norm());
            }
        EXPECT_LT(worst, 1e-6) << toString(d.model);
    }
}

TEST(CameraModel, UndistortFailsClearlyOutsideValidRegion)
{
    // Strong barrel with a fold: r(1 + k1 r^2) stops growing at r = 1/sqrt(3|k1|) = 0.816 for
    // k1 = -0.5, so far pixels have no inverse.
    const CameraModel cam(naoV6(), Distortion::perAxis({-0.5, 0, 0}, {-0.5, 0, 0}));
    EXPECT_NEAR(cam.validRadius(), 1.0 / std::sqrt(1.5), 0.01);
    auto far = cam.undistort({319.5 + 5000.0, 239.5});
    ASSERT_FALSE(far.ok());
    EXPECT_NE(far.message().find("undistort"), std::string::npos);
    EXPECT_FALSE(cam.project({1.0, 0.0, 1.0}).has_value()); // r = 1 is beyond the fold
}

TEST(CameraModel, NonMonotonicDistortionIsNotValidOverImage)
{
    const CameraModel bad(naoV6(), Distortion::perAxis({-1.2, 0, 0}, {-1.2, 0, 0}));
    EXPECT_FALSE(bad.monotonicOverImage());
}

TEST(CameraModel, ProjectAndRayAgree)
{
    const CameraModel cam(naoV6(), realisticDistortions()[1]);
    const Eigen::Vector3d p(120.0, -80.0, 400.0);
    auto px = cam.project(p);
    ASSERT_TRUE(px.has_value());
    auto ray = cam.ray(*px);
    ASSERT_TRUE(ray.ok());
    EXPECT_LT((ray->normalized() - p.normalized()).norm(), 1e-9);
    EXPECT_FALSE(cam.project({0.0, 0.0, -1.0}).has_value()); // behind the camera
}

TEST(CameraModel, ModelNamesRoundTrip)
{
    for (auto m : {DistortionModel::None, DistortionModel::PerAxisRadial, DistortionModel::Brown})
        EXPECT_EQ(distortionModelFromString(toString(m)), m);
    EXPECT_FALSE(distortionModelFromString("fisheye").has_value());
}
