#pragma once
// The robot of the agent's end-to-end tests, in one process: a fake LoLA with joint dynamics
// under LolaLoop, two fake V4L2 devices whose frames core's renderer draws from a truth at the
// head's joint angles of that moment, a configuration folder, and AgentServer over all of them.
#include "hm/agent/agent_server.h"
#include "hm/agent/lola_client.h"
#include "hm/core/field_model.h"
#include "hm/core/renderer.h"
#include "hm/core/sim_truth.h"

#include "fake_lola.h"
#include "fake_v4l2.h"

#include <gtest/gtest.h>

#include <atomic>
#include <cstdlib>
#include <cstring>
#include <memory>

#include <sys/stat.h>

namespace hm::agent::test {

inline std::string resource(const std::string &name) { return std::string(HM_SOURCE_DIR) + "/resources/agent/" + name; }

/// The robot: fake LoLA + LolaLoop standing, two rendered cameras, the server, a config folder.
struct Robot {
    std::string dir;
    Posture stand, sit;
    std::unique_ptr<FakeLola> lola;
    std::unique_ptr<LolaLoop> loop;
    hm::FieldModel field;
    hm::SimTruth truth;
    std::array<FakeDevice, 2> devices;
    std::unique_ptr<V4l2CameraSource> cameras;
    std::unique_ptr<LolaHeadDriver> head;
    std::unique_ptr<ConfigFolder> config;
    std::unique_ptr<AgentServer> server;
    std::atomic<int> rendered{0};

    Robot()
    {
        char name[] = "/tmp/hm-agent-e2e-XXXXXX";
        dir = ::mkdtemp(name);
        stand = *loadPosture(resource("stand.xml"));
        sit = *loadPosture(resource("sit.xml"));
        lola = std::make_unique<FakeLola>(dir + "/lola", stand.position_rad);
        LolaLoop::Options lo;
        lo.socket_path = dir + "/lola";
        loop = std::make_unique<LolaLoop>(stand, sit, lo);
        loop->start();

        field = *hm::FieldModel::preset("spl2012");
        truth = hm::SimTruth::nominal(field);
        // The truth's robot stands as the agent's chain says it does in the stand posture.
        const NaoLinks links;
        const double neck_mm = cameraHeightMm(links, Camera::Top, stand.position_rad) - links.top_z_mm;
        truth.neck_height_mm = neck_mm;
        truth.nominal_geometry.neck_height_mm = neck_mm;

        std::array<SysCalls, 2> sys;
        std::array<V4l2Camera::Options, 2> options;
        for (std::size_t i = 0; i < 2; ++i) {
            const hm::CameraId id = i == 0 ? hm::CameraId::Top : hm::CameraId::Bottom;
            // One renderer per camera (a renderer is single-threaded); the truth is only read.
            auto renderer = std::make_shared<hm::Renderer>(field);
            auto sampled = std::make_shared<double>(0.0);
            devices[i].renderer = [this, renderer, sampled, id](std::uint8_t *yuyv, std::uint32_t w, std::uint32_t h) {
                // The head's joint angles when the picture is taken, as a camera sees the world.
                const JointArray q = lola->positions();
                *sampled = monotonicSeconds();
                const auto frame = renderer->render(truth, id, {q[HeadYaw], q[HeadPitch]}, std::uint64_t(++rendered));
                if (frame.yuyv.cols == int(w) && frame.yuyv.rows == int(h) && frame.yuyv.isContinuous())
                    std::memcpy(yuyv, frame.yuyv.data, std::size_t(w) * h * 2);
            };
            devices[i].clock = [sampled] { return *sampled; };
            sys[i] = devices[i].sys();
            options[i].device = i == 0 ? "/dev/video-top" : "/dev/video-bottom";
        }
        cameras = std::make_unique<V4l2CameraSource>(sys, options);
        head = std::make_unique<LolaHeadDriver>(*loop);
        config = std::make_unique<ConfigFolder>(ConfigFolder::Options{dir + "/config", "config.xml", {}});
        AgentServer::Options so;
        so.port = 0;
        so.robot_id = "nao-e2e";
        so.config_poll_ms = 100;
        so.log = false;
        server = std::make_unique<AgentServer>(*cameras, *head, config.get(), so);
        EXPECT_TRUE(server->start());
    }
    ~Robot()
    {
        server->stop();
        loop->quit();
        [[maybe_unused]] int rc = std::system(("rm -rf '" + dir + "'").c_str());
    }
    bool standing(int timeout_ms = 10000)
    {
        const auto until = std::chrono::steady_clock::now() + std::chrono::milliseconds(timeout_ms);
        while (loop->state() != BodyController::State::Standing && std::chrono::steady_clock::now() < until)
            std::this_thread::sleep_for(std::chrono::milliseconds(20));
        return loop->state() == BodyController::State::Standing;
    }
};

} // namespace hm::agent::test
