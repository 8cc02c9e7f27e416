// Camera heights from the joints: the agent's own chain against core's nominal head geometry.
#include "hm/agent/kinematics.h"
#include "hm/agent/posture.h"
#include "hm/core/nao_head.h"

#include <gtest/gtest.h>

#include <cmath>

using namespace hm::agent;

namespace {

std::string resource(const std::string &name) { return std::string(HM_SOURCE_DIR) + "/resources/agent/" + name; }

JointArray withHead(JointArray q, double yaw_rad, double pitch_rad)
{
    q[HeadYaw] = yaw_rad;
    q[HeadPitch] = pitch_rad;
    return q;
}

double coreHeight(Camera camera, double yaw_rad, double pitch_rad)
{
    return hm::cameraHeightMm(hm::HeadGeometry::naoNominal(),
                              camera == Camera::Top ? hm::CameraId::Top : hm::CameraId::Bottom,
                              {yaw_rad, pitch_rad});
}

} // namespace

TEST(AgentKinematics, TheLinksFileIsTheNominalChain)
{
    auto links = loadNaoLinks(resource("nao-v6-links.xml"));
    ASSERT_TRUE(links) << links.message();
    const NaoLinks nominal;
    EXPECT_DOUBLE_EQ(links->neck_offset_z_mm, nominal.neck_offset_z_mm);
    EXPECT_DOUBLE_EQ(links->tibia_length_mm, nominal.tibia_length_mm);
    EXPECT_DOUBLE_EQ(links->bottom_z_mm, nominal.bottom_z_mm);
}

TEST(AgentKinematics, DamagedLinksFilesAreRefused)
{
    const std::string good = "<nao-links><link name=\"NeckOffsetZ\" mm=\"126.5\"/><link name=\"HipOffsetY\" mm=\"50\"/>"
                             "<link name=\"HipOffsetZ\" mm=\"85\"/><link name=\"ThighLength\" mm=\"100\"/>"
                             "<link name=\"TibiaLength\" mm=\"102.9\"/><link name=\"FootHeight\" mm=\"45.19\"/>"
                             "<camera name=\"top\" x_mm=\"58.71\" y_mm=\"0\" z_mm=\"63.64\"/>"
                             "<camera name=\"bottom\" x_mm=\"50.71\" y_mm=\"0\" z_mm=\"17.74\"/></nao-links>";
    ASSERT_TRUE(parseNaoLinks(good));
    auto refused = [&](const std::string &from, const std::string &to) {
        std::string bad = good;
        bad.replace(bad.find(from), from.size(), to);
        return !parseNaoLinks(bad);
    };
    EXPECT_TRUE(refused("mm=\"100\"", "mm=\"-100\""));
    EXPECT_TRUE(refused("mm=\"100\"", "mm=\"nan\""));
    EXPECT_TRUE(refused("mm=\"100\"", "mm=\"100x\""));
    EXPECT_TRUE(refused("<link name=\"FootHeight\" mm=\"45.19\"/>", ""));
    EXPECT_TRUE(refused("<link name=\"FootHeight\" mm=\"45.19\"/>", "<link name=\"FootHeight\" mm=\"45\"/><link name=\"FootHeight\" mm=\"45\"/>"));
    EXPECT_TRUE(refused("name=\"bottom\"", "name=\"middle\""));
    EXPECT_TRUE(refused("z_mm=\"17.74\"/>", "z_mm=\"17.74\""));
    EXPECT_TRUE(refused("<nao-links>", "<links>"));
    EXPECT_FALSE(parseNaoLinks(std::string(70000, ' ') + good));
}

// Core's nominal geometry is a Nao standing with straight legs (top camera about 520 mm up at
// zero pitch); the agent's chain in that posture gives the same heights within a few mm.
TEST(AgentKinematics, StraightLegsGiveCoresNominalCameraHeights)
{
    const NaoLinks links;
    const JointArray straight{};
    for (double pitch : {-0.6, -0.3, 0.0, 0.2, 0.5})
        for (double yaw : {-1.0, 0.0, 0.7})
            for (Camera c : {Camera::Top, Camera::Bottom})
                EXPECT_NEAR(cameraHeightMm(links, c, withHead(straight, yaw, pitch)), coreHeight(c, yaw, pitch), 4.0)
                    << "pitch " << pitch << " yaw " << yaw;
}

// The stand posture bends the knees with the torso upright: the whole head is lower by the
// legs' shortening, the same at every head angle.
TEST(AgentKinematics, TheStandPostureIsTheNominalChainLoweredByTheBentLegs)
{
    const NaoLinks links;
    auto stand = loadPosture(resource("stand.xml"));
    ASSERT_TRUE(stand) << stand.message();
    const JointArray &q = stand->position_rad;
    const double lowered_mm = links.thigh_length_mm * (1.0 - std::cos(q[LHipPitch])) +
                              links.tibia_length_mm * (1.0 - std::cos(q[LAnklePitch]));
    EXPECT_GT(lowered_mm, 15.0);
    EXPECT_LT(lowered_mm, 25.0);
    const double straightNeck_mm = cameraHeightMm(links, Camera::Top, JointArray{}) - links.top_z_mm;
    for (double pitch : {-0.5, 0.0, 0.4})
        for (Camera c : {Camera::Top, Camera::Bottom}) {
            const double straight = cameraHeightMm(links, c, withHead(JointArray{}, 0.3, pitch));
            EXPECT_NEAR(cameraHeightMm(links, c, withHead(q, 0.3, pitch)), straight - lowered_mm, 0.5);
        }
    EXPECT_NEAR(straightNeck_mm, 459.59, 0.01);
}

TEST(AgentKinematics, ACrouchLowersTheCamerasAndTheStraighterLegCarriesTheRobot)
{
    const NaoLinks links;
    auto stand = loadPosture(resource("stand.xml"));
    auto sit = loadPosture(resource("sit.xml"));
    ASSERT_TRUE(stand && sit);
    for (Camera c : {Camera::Top, Camera::Bottom}) {
        const double standing = cameraHeightMm(links, c, stand->position_rad);
        const double sitting = cameraHeightMm(links, c, sit->position_rad);
        EXPECT_LT(sitting, standing - 80.0);
        EXPECT_GT(sitting, 150.0);
    }
    // One leg lifted (bent), the other straight: the robot stands on the straight one, upright.
    JointArray q{};
    q[RHipPitch] = -0.6;
    q[RKneePitch] = 1.2;
    q[RAnklePitch] = -0.6;
    EXPECT_NEAR(cameraHeightMm(links, Camera::Top, q), cameraHeightMm(links, Camera::Top, JointArray{}), 1e-9);
    // Leaning forward at the ankles (negative ankle pitch: toes down relative to the shank) with
    // straight legs lowers the top camera, which sits in front of the neck; leaning back lifts it.
    JointArray lean{};
    lean[LAnklePitch] = lean[RAnklePitch] = -0.1;
    const double upright = cameraHeightMm(links, Camera::Top, JointArray{});
    // Everything above the ankle axes turns about them; the foot stays flat.
    const double forward = 45.19 + (459.59 - 45.19 + 63.64) * std::cos(0.1) - 58.71 * std::sin(0.1);
    EXPECT_NEAR(cameraHeightMm(links, Camera::Top, lean), forward, 1e-6);
    EXPECT_LT(forward, upright - 5.0);
    lean[LAnklePitch] = lean[RAnklePitch] = 0.1;
    EXPECT_GT(cameraHeightMm(links, Camera::Top, lean), upright);
}
