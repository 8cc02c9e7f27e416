// hm-agent: the robot side of the robot protocol, run on a Nao V6 (docs/agent.md). Links no Qt
// and no OpenCV, and is built as one static executable so that it runs whatever libraries the
// robot's operating system carries.
//
// What it does so far: takes over LoLA, ramps the robot to the stand posture and holds it; on
// SIGINT or SIGTERM it sits down, ramps the stiffness to zero and exits. Serving the protocol
// over TCP comes next (docs/agent.md).
#include "hm/agent/lola_client.h"

#include <atomic>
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
                 "usage: hm-agent [--lola PATH] [--stand FILE] [--sit FILE] [--version]\n"
                 "  --lola PATH   LoLA's socket (default %s)\n"
                 "  --stand FILE  posture to take over to and hold (default RESOURCES/agent/stand.xml)\n"
                 "  --sit FILE    posture to sit down to on SIGINT/SIGTERM before going limp\n"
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
    std::signal(SIGINT, onSignal);
    std::signal(SIGTERM, onSignal);

    LolaLoop loop(*stand, *sit, options);
    loop.start();
    std::fprintf(stderr, "hm-agent: taking over LoLA at %s\n", options.socket_path.c_str());
    auto reported = BodyController::State::WaitingForSensors;
    while (!g_stop) {
        std::this_thread::sleep_for(std::chrono::milliseconds(50));
        if (loop.state() != reported) {
            reported = loop.state();
            std::fprintf(stderr, "hm-agent: %s\n", toString(reported));
        }
    }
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
