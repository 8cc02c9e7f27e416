#include "hm/core/camera_model.h"
#include "hm/core/head_aiming.h"
#include "hm/core/nao_head.h"
#include "hm/core/units.h"

#include <gtest/gtest.h>

#include <cmath>

using namespace hm;

namespace {

CameraModel naoV6(Distortion d = {})
{
    return CameraModel(Intrinsics::fromFov(640, 480, degToRad(56.3), degToRad(43.7)), d);
}

} // namespace

TEST(NaoHead, NominalTopCameraIsAbout520mmUp)
{
    const HeadGeometry g = HeadGeometry::naoNominal();
    EXPECT_NEAR(cameraHeightMm(g, CameraId::Top, {}), 520.0, 1e-9);
    // Looking down lowers the top camera (it sits in front of and above the neck).
    EXPECT_LT(cameraHeightMm(g, CameraId::Top, {0.0, 0.3}), 520.0);
}

TEST(NaoHead, PositivePitchLooksDownPositiveYawLooksLeft)
{
    const HeadGeometry g = HeadGeometry::naoNominal();
    const Eigen::Vector3d axis0 = robotFromCamera(g, CameraId::Top, {}).linear().col(2);
    const Eigen::Vector3d down = robotFromCamera(g, CameraId::Top, {0.0, 0.2}).linear().col(2);
    const Eigen::Vector3d left = robotFromCamera(g, CameraId::Top, {0.3, 0.0}).linear().col(2);
    EXPECT_LT(down.z(), axis0.z());
    EXPECT_GT(left.y(), 0.0);
    // Optical axis of the bottom camera is tilted 39.7 degrees down at zero pitch.
    const Eigen::Vector3d b = robotFromCamera(g, CameraId::Bottom, {}).linear().col(2);
    EXPECT_NEAR(radToDeg(std::asin(-b.z())), 39.7, 1e-9);
}

TEST(NaoHead, CentrePixelMatchesEquivalentAngleTriangulation)
{
    // The paper's special case: on the centre column, D = h cot(pitch + tilt) from the camera's
    // foot point.
    const HeadGeometry g = HeadGeometry::naoNominal();
    const HeadAngles head{0.0, degToRad(10.0)};
    const CameraView view(naoV6(), robotFromCamera(g, CameraId::Bottom, head));
    const GroundPoint p = view.pixelToGround({319.5, 239.5});
    ASSERT_TRUE(p.onGround());
    const Eigen::Vector3d c = view.robotFromCamera().translation();
    const double alpha = head.pitch_rad + g.bottom.tilt_rad;
    EXPECT_NEAR(p.robot_xy_mm.x() - c.x(), c.z() / std::tan(alpha), 1e-6);
    EXPECT_NEAR(p.bearing_rad, 0.0, 1e-12);
}

TEST(NaoHead, PixelToGroundAndBackRoundTrips)
{
    const HeadGeometry g = HeadGeometry::naoNominal();
    const CameraView view(naoV6(Distortion::perAxis({-0.15, 0.04, 0.0}, {-0.1, 0.02, 0.0})),
                          robotFromCamera(g, CameraId::Top, {0.4, 0.35}));
    for (double v = 100; v < 480; v += 60)
        for (double u = 0; u < 640; u += 80) {
            const GroundPoint p = view.pixelToGround({u, v});
            if (!p.onGround())
                continue;
            auto back = view.groundToPixel(p.robot_xy_mm);
            ASSERT_TRUE(back.has_value());
            EXPECT_LT((*back - Eigen::Vector2d(u, v)).norm(), 1e-6);
        }
}

TEST(NaoHead, RayAboveHorizonIsReportedAsSuch)
{
    const HeadGeometry g = HeadGeometry::naoNominal();
    const CameraView view(naoV6(), robotFromCamera(g, CameraId::Top, {0.0, -0.3}));
    const GroundPoint p = view.pixelToGround({319.5, 0.0});
    EXPECT_EQ(p.kind, GroundPoint::Kind::AboveHorizon);
    EXPECT_EQ(p.distance_mm, 0.0);
}

TEST(NaoHead, PlacementTransformsAreInverse)
{
    const Placement pl{-1200.0, 300.0, degToRad(30.0)};
    const Eigen::Vector2d f(500.0, -250.0);
    EXPECT_LT((pl.toField(pl.toRobot(f)) - f).norm(), 1e-9);
    // One metre straight ahead of a robot facing 90 degrees is +y in the field.
    const Placement up{0.0, 0.0, degToRad(90.0)};
    EXPECT_LT((up.toField({1000.0, 0.0}) - Eigen::Vector2d(0.0, 1000.0)).norm(), 1e-9);
}

TEST(HeadAiming, PutsAPointOnTheRequestedPixel)
{
    const HeadGeometry g = HeadGeometry::naoNominal();
    const CameraModel cam = naoV6(Distortion::perAxis({-0.1, 0.0, 0.0}, {-0.1, 0.0, 0.0}));
    const Eigen::Vector3d p(1500.0, 400.0, 0.0);
    for (CameraId id : {CameraId::Top, CameraId::Bottom}) {
        auto a = aimCamera(g, cam, id, p, {100.0, 400.0});
        ASSERT_TRUE(a.ok()) << a.message();
        const CameraView view(cam, robotFromCamera(g, id, *a));
        auto px = view.robotToPixel(p);
        ASSERT_TRUE(px.has_value());
        EXPECT_LT((*px - Eigen::Vector2d(100.0, 400.0)).norm(), 1e-4);
    }
}

TEST(HeadAiming, RefusesAnglesOutsideTheHeadRange)
{
    const HeadGeometry g = HeadGeometry::naoNominal();
    // A point right at the feet cannot be centred in the top camera: pitch would exceed 29.5°.
    auto a = aimCamera(g, naoV6(), CameraId::Top, {80.0, 0.0, 0.0}, {319.5, 239.5});
    EXPECT_FALSE(a.ok());
}
