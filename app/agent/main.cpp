// hm-agent: the robot side of the robot protocol, run on a Nao V6 (docs/agent.md). Links no Qt
// and no OpenCV, and is built as one static executable so that it runs whatever libraries the
// robot's operating system carries.
//
// Takes over LoLA, ramps the robot to the stand posture and holds it, and serves the robot
// protocol (cameras, head, configuration status) to one client at a time; on SIGINT or SIGTERM it
// sits down, ramps the stiffness to zero and exits.
#include "hm/agent/agent_server.h"
#include "hm/agent/lola_client.h"

#include <cstdlib>

#include <array>
#include <atomic>
#include <optional>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <cstring>
#include <string>
#include <thread>

#ifndef HM_VERSION
#define HM_VERSION "0"
#endif

namespace {

std::atomic<bool> g_stop{false};

void onSignal(int) { g_stop = true; }

void usage(std::FILE *out)
{
    std::fprintf(out,
                 "usage: hm-agent [options]\n"
                 "  --lola PATH        LoLA's socket (default %s)\n"
                 "  --stand FILE       posture to take over to and hold (default RESOURCES/agent/stand.xml)\n"
                 "  --sit FILE         posture to sit down to on SIGINT/SIGTERM before going limp\n"
                 "  --links FILE       the kinematic chain (default RESOURCES/agent/nao-v6-links.xml)\n"
                 "  --bind ADDRESS     IPv4 address to serve on (default 127.0.0.1: reach it through ssh)\n"
                 "  --port PORT        TCP port (default 5710)\n"
                 "  --robot-id ID      the Hello's robot id (default the host name)\n"
                 "  --config-dir DIR   where push puts config.xml (default $HOME/hmanager; '' for none)\n"
                 "  --lut-out FILE     where the loaded colour table is copied (default DIR/active/lut.bin)\n"
                 "  --top DEVICE       top camera (default /dev/video-top)\n"
                 "  --bottom DEVICE    bottom camera (default /dev/video-bottom)\n"
                 "  --top-size WxH     640x480 (default) or 1280x960\n"
                 "  --version\n"
                 "RESOURCES is $HMANAGER_RESOURCES, else the folder resources/ beside the executable.\n",
                 hm::agent::kDefaultLolaSocket);
}

std::string resourceDir(const char *argv0)
{
    if (const char *env = std::getenv("HMANAGER_RESOURCES"))
        return env;
    std::string self = argv0;
    const auto slash = self.rfind('/');
    return (slash == std::string::npos ? std::string(".") : self.substr(0, slash)) + "/resources";
}

} // namespace

int main(int argc, char **argv)
{
    using namespace hm::agent;
    LolaLoop::Options options;
    std::string standPath = resourceDir(argv[0]) + "/agent/stand.xml";
    std::string sitPath = resourceDir(argv[0]) + "/agent/sit.xml";
    std::string linksPath = resourceDir(argv[0]) + "/agent/nao-v6-links.xml";
    AgentServer::Options serverOptions;
    ConfigFolder::Options configOptions;
    if (const char *home = std::getenv("HOME"))
        configOptions.dir = std::string(home) + "/hmanager";
    std::array<V4l2Camera::Options, 2> cameraOptions;
    cameraOptions[1].device = "/dev/video-bottom";
    for (int i = 1; i < argc; ++i) {
        const std::string a = argv[i];
        const bool hasValue = i + 1 < argc;
        if (a == "--version") {
            std::printf("hm-agent %s (robot protocol %u)\n", HM_VERSION, unsigned(kProtocolVersion));
            return 0;
        } else if (a == "--help" || a == "-h") {
            usage(stdout);
            return 0;
        } else if (a == "--lola" && hasValue) {
            options.socket_path = argv[++i];
        } else if (a == "--stand" && hasValue) {
            standPath = argv[++i];
        } else if (a == "--sit" && hasValue) {
            sitPath = argv[++i];
        } else if (a == "--links" && hasValue) {
            linksPath = argv[++i];
        } else if (a == "--bind" && hasValue) {
            serverOptions.bind_address = argv[++i];
        } else if (a == "--port" && hasValue) {
            char *end = nullptr;
            const long port = std::strtol(argv[++i], &end, 10);
            if (*end || port < 1 || port > 65535) {
                std::fprintf(stderr, "hm-agent: --port needs 1..65535, not '%s'\n", argv[i]);
                return 2;
            }
            serverOptions.port = std::uint16_t(port);
        } else if (a == "--robot-id" && hasValue) {
            serverOptions.robot_id = argv[++i];
        } else if (a == "--config-dir" && hasValue) {
            configOptions.dir = argv[++i];
        } else if (a == "--lut-out" && hasValue) {
            configOptions.lut_out = argv[++i];
        } else if (a == "--top" && hasValue) {
            cameraOptions[0].device = argv[++i];
        } else if (a == "--bottom" && hasValue) {
            cameraOptions[1].device = argv[++i];
        } else if (a == "--top-size" && hasValue) {
            const std::string size = argv[++i];
            if (size != "640x480" && size != "1280x960") {
                std::fprintf(stderr, "hm-agent: --top-size is 640x480 or 1280x960, not '%s'\n", size.c_str());
                return 2;
            }
            cameraOptions[0].width = size == "640x480" ? 640 : 1280;
            cameraOptions[0].height = size == "640x480" ? 480 : 960;
        } else {
            std::fprintf(stderr, "hm-agent: unknown argument or missing value '%s'\n", argv[i]);
            usage(stderr);
            return 2;
        }
    }
    auto stand = loadPosture(standPath);
    auto sit = loadPosture(sitPath);
    if (!stand || !sit) {
        std::fprintf(stderr, "hm-agent: %s\n", (!stand ? stand.message() : sit.message()).c_str());
        return 1;
    }
    auto links = loadNaoLinks(linksPath);
    if (!links) {
        std::fprintf(stderr, "hm-agent: %s\n", links.message().c_str());
        return 1;
    }
    serverOptions.links = *links;
    std::signal(SIGINT, onSignal);
    std::signal(SIGTERM, onSignal);

    LolaLoop loop(*stand, *sit, options);
    loop.start();
    std::fprintf(stderr, "hm-agent: taking over LoLA at %s\n", options.socket_path.c_str());
    std::optional<ConfigFolder> config;
    if (!configOptions.dir.empty())
        config.emplace(configOptions);
    V4l2CameraSource cameras(SysCalls::system(), cameraOptions);
    LolaHeadDriver head(loop);
    AgentServer server(cameras, head, config ? &*config : nullptr, serverOptions);
    if (hm::Status s = server.start(); !s) {
        std::fprintf(stderr, "hm-agent: %s; sitting down\n", s.message().c_str());
        g_stop = true;
    } else {
        std::fprintf(stderr, "hm-agent: serving the robot protocol on %s:%u\n",
                     serverOptions.bind_address.c_str(), unsigned(server.port()));
    }
    auto reported = BodyController::State::WaitingForSensors;
    while (!g_stop) {
        std::this_thread::sleep_for(std::chrono::milliseconds(50));
        if (loop.state() != reported) {
            reported = loop.state();
            std::fprintf(stderr, "hm-agent: %s\n", toString(reported));
        }
    }
    server.stop();
    std::fprintf(stderr, "hm-agent: sitting down\n");
    loop.stop();
    // Sitting takes a few seconds; a robot LoLA never answered for is left as it is.
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(20);
    while (loop.state() != BodyController::State::Off && loop.connections() > 0 &&
           std::chrono::steady_clock::now() < deadline)
        std::this_thread::sleep_for(std::chrono::milliseconds(20));
    loop.quit();
    std::fprintf(stderr, "hm-agent: %s, exiting\n", toString(loop.state()));
    return 0;
}
