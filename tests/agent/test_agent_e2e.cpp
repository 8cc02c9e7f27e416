// hm-agent end to end in one process: AgentServer over LolaLoop (a fake LoLA with joint dynamics)
// and V4l2CameraSource (two fake V4L2 devices whose frames core's renderer draws from a truth at
// the head's current joint angles), spoken to by hmanager's own RobotClient and RobotLink.
#include "hm/agent/agent_server.h"
#include "hm/agent/lola_client.h"
#include "hm/agent/sha256.h"
#include "hm/core/field_model.h"
#include "hm/core/renderer.h"
#include "hm/core/sim_truth.h"
#include "hm/net/robot_client.h"

#include "../net/net_test_util.h"
#include "fake_robot.h"

#include <gtest/gtest.h>

#include <QTimer>

#include <cstdlib>
#include <cstring>
#include <fstream>
#include <memory>
#include <mutex>

#include <sys/stat.h>

using namespace hm::agent;
using hm::agent::test::Robot;

namespace {

double meanLuma(const hm::net::Image &image)
{
    double sum = 0.0;
    for (std::size_t i = 0; i < std::size_t(image.data.size()); i += 2)
        sum += static_cast<unsigned char>(image.data[int(i)]);
    return sum / double(image.data.size() / 2);
}

} // namespace

TEST(AgentEndToEnd, RobotClientStreamsBothCamerasMovesTheHeadAndSeesTheConfiguration)
{
    hmtest::app();
    Robot robot;
    ASSERT_TRUE(robot.lola->ok());
    ASSERT_TRUE(robot.standing());

    hm::net::RobotClient client;
    hm::net::RobotLink link(client);
    client.connectToRobot(QStringLiteral("127.0.0.1"), robot.server->port());
    auto hello = link.waitConnected(5000);
    ASSERT_TRUE(hello) << hello.message();
    EXPECT_EQ(hello->robot_id.toStdString(), "nao-e2e");
    EXPECT_TRUE(hello->capabilities & hm::net::CapHead);
    ASSERT_EQ(hello->cameras.size(), 2u);
    EXPECT_EQ(hello->cameras[0].width, 640);

    // The head follows commands like a servo; the readings the frames carry follow it.
    for (double pitch : {0.35, -0.3}) {
        auto settled = link.moveHead({0.1, pitch}, 10000);
        ASSERT_TRUE(settled) << settled.message();
        EXPECT_NEAR(settled->reading.pitch_rad, pitch, 0.01);
        EXPECT_NEAR(settled->reading.yaw_rad, 0.1, 0.01);
        for (hm::CameraId id : {hm::CameraId::Top, hm::CameraId::Bottom}) {
            auto image = link.captureImage(id, hm::net::ImageFormat::Yuyv, 10000);
            ASSERT_TRUE(image) << image.message();
            EXPECT_EQ(image->width, 640);
            EXPECT_EQ(image->data.size(), 640 * 480 * 2);
            EXPECT_NEAR(image->head.pitch_rad, pitch, 0.01);
            EXPECT_NEAR(image->head.yaw_rad, 0.1, 0.01);
            // The height the agent's chain gives is the one the truth's robot has.
            EXPECT_NEAR(image->camera_height_mm,
                        hm::cameraHeightMm(robot.truth.nominal_geometry, id, image->head), 1.0);
            EXPECT_GT(meanLuma(*image), 5.0) << "a rendered picture, not an empty buffer";
        }
    }

    // Both cameras streamed while the head moves: frames keep coming, their readings move along.
    std::vector<hm::net::Image> frames;
    QObject::connect(&client, &hm::net::RobotClient::imageReceived, [&](const hm::net::Image &i) {
        if (i.request_id == 0)
            frames.push_back(i);
    });
    client.startStream(hm::CameraId::Top, 15.0);
    client.startStream(hm::CameraId::Bottom, 15.0);
    ASSERT_TRUE(hmtest::waitFor([&] { return frames.size() >= 4; }, 20000));
    const std::uint32_t id = client.commandHead({-0.2, 0.3}, 1.0);
    bool settled = false;
    QObject::connect(&client, &hm::net::RobotClient::headSettled,
                     [&](const hm::net::HeadState &s) { settled = settled || s.command_id == id; });
    ASSERT_TRUE(hmtest::waitFor([&] { return settled; }, 20000));
    const std::size_t before = frames.size();
    ASSERT_TRUE(hmtest::waitFor([&] { return frames.size() >= before + 4; }, 20000));
    client.stopStream(hm::CameraId::Top);
    client.stopStream(hm::CameraId::Bottom);
    int top = 0, bottom = 0;
    double minPitch = 1.0, maxPitch = -1.0;
    for (const auto &f : frames) {
        (f.camera == hm::CameraId::Top ? top : bottom)++;
        minPitch = std::min(minPitch, f.head.pitch_rad);
        maxPitch = std::max(maxPitch, f.head.pitch_rad);
    }
    EXPECT_GT(top, 1);
    EXPECT_GT(bottom, 1);
    EXPECT_LT(minPitch, -0.25);
    EXPECT_NEAR(frames.back().head.pitch_rad, 0.3, 0.02);

    // A configuration pushed to the folder is loaded and reported with its digest.
    ::mkdir((robot.dir + "/config").c_str(), 0755);
    const std::string xml = "<?xml version=\"1.0\"?>\n<hmanager-config version=\"4\" robot=\"nao-e2e\"/>\n";
    std::ofstream(robot.dir + "/config/config.xml") << xml;
    auto status = link.waitForConfig([](const hm::net::ConfigStatus &s) { return s.loaded; }, 5000);
    ASSERT_TRUE(status) << status.message();
    EXPECT_EQ(status->digest.toStdString(), hm::agent::sha256Hex(xml));
    EXPECT_EQ(status->generation, 1u);
    auto again = link.readConfigStatus(5000);
    ASSERT_TRUE(again);
    EXPECT_EQ(again->digest, status->digest);
    client.disconnectFromRobot();
}
