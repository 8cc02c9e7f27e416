// The agent's LoLA side: MessagePack codec and posture files, then the whole LoLA loop against
// a fake LoLA peer at 12 ms cycles: take-over ramp, head servo, a dropped protocol client,
// stop, and malformed packets from the peer.
#include "fake_lola.h"

#include "hm/agent/lola_client.h"

#include <gtest/gtest.h>

#include <chrono>
#include <cstdlib>
#include <functional>
#include <thread>

using namespace hm::agent;
using hm::agent::test::FakeLola;

namespace {

Posture resourcePosture(const char *name)
{
    auto p = loadPosture(std::string(HM_SOURCE_DIR) + "/resources/agent/" + name);
    EXPECT_TRUE(p.ok()) << (p.ok() ? "" : p.message());
    return p.ok() ? *p : Posture{};
}

/// Waits until the condition holds, at most timeout_s.
bool waitFor(const std::function<bool()> &condition, double timeout_s)
{
    const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
    while (std::chrono::steady_clock::now() < end) {
        if (condition())
            return true;
        std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
    return condition();
}

double maxError(const JointArray &a, const JointArray &b)
{
    double e = 0.0;
    for (std::size_t j = 0; j < kJointCount; ++j)
        e = std::max(e, std::abs(a[j] - b[j]));
    return e;
}

/// A temporary folder with LoLA's socket in it, and the fake peer, and the agent's loop.
struct Rig {
    std::string dir;
    Posture stand = resourcePosture("stand.xml");
    Posture sit = resourcePosture("sit.xml");
    std::unique_ptr<FakeLola> lola;
    std::unique_ptr<LolaLoop> loop;

    Rig()
    {
        char templ[] = "/tmp/hm-agent-lola-XXXXXX";
        dir = ::mkdtemp(templ);
        lola = std::make_unique<FakeLola>(dir + "/robocup", sit.position_rad);
        LolaLoop::Options options;
        options.socket_path = dir + "/robocup";
        options.reconnect_ms = 20;
        loop = std::make_unique<LolaLoop>(stand, sit, options);
        loop->start();
    }
    ~Rig()
    {
        loop.reset();
        lola.reset();
        ::rmdir(dir.c_str());
    }
    bool standing(double timeout_s = 10.0)
    {
        return waitFor([this] { return loop->state() == BodyController::State::Standing; }, timeout_s);
    }
};

} // namespace

TEST(AgentLolaCodec, ActuatorsRoundTripAndBadPacketsAreRefused)
{
    LolaActuators a;
    for (std::size_t j = 0; j < kJointCount; ++j) {
        a.position_rad[j] = 0.01 * double(j);
        a.stiffness[j] = 0.5;
    }
    const Bytes packed = packActuators(a);
    auto back = unpackJointMap(packed.data(), packed.size());
    ASSERT_TRUE(back.ok()) << back.message();
    EXPECT_LT(maxError(back->position_rad, a.position_rad), 1e-6); // single precision on the wire

    const std::uint8_t notMap[] = {0x93, 0x01, 0x02, 0x03};      // [1, 2, 3]
    const std::uint8_t shortArray[] = {0x82, 0xa8, 'P', 'o', 's', 'i', 't', 'i', 'o', 'n', 0x91, 0x00,
                                       0xa9, 'S', 't', 'i', 'f', 'f', 'n', 'e', 's', 's', 0x91, 0x00};
    const std::uint8_t hugeString[] = {0xdb, 0x7f, 0xff, 0xff, 0xff}; // str32 of 2 GiB announced
    const std::uint8_t reserved[] = {0xc1};                        // never used in MessagePack
    EXPECT_FALSE(unpackJointMap(notMap, sizeof notMap).ok());
    EXPECT_FALSE(unpackJointMap(shortArray, sizeof shortArray).ok());
    EXPECT_FALSE(unpackJointMap(hugeString, sizeof hugeString).ok());
    EXPECT_FALSE(unpackJointMap(reserved, sizeof reserved).ok());
    Bytes trailing = packed;
    trailing.push_back(0x00);
    EXPECT_FALSE(unpackJointMap(trailing.data(), trailing.size()).ok());
}

TEST(AgentLolaCodec, StreamReaderSkipsGarbageAndReadsTheNextPacket)
{
    LolaActuators a;
    a.position_rad.fill(0.25);
    const Bytes good = packActuators(a);
    LolaStreamReader r;
    const std::uint8_t garbage[] = {0xc1, 0xc1};
    r.feed(garbage, sizeof garbage);
    auto first = r.next();
    ASSERT_TRUE(first);
    EXPECT_FALSE(first->ok());
    // The good packet, split in two.
    r.feed(good.data(), 10);
    EXPECT_FALSE(r.next());
    r.feed(good.data() + 10, good.size() - 10);
    auto second = r.next();
    ASSERT_TRUE(second);
    ASSERT_TRUE(second->ok()) << second->message();
    EXPECT_DOUBLE_EQ((**second).position_rad[HeadPitch], 0.25);
    // A flood without a complete packet is dropped at the bound, not buffered.
    Bytes flood(kMaxLolaPacketBytes + 10, 0xdc); // array16 headers, never complete
    r.feed(flood.data(), flood.size());
    auto dropped = r.next();
    ASSERT_TRUE(dropped);
    EXPECT_FALSE(dropped->ok());
}

TEST(AgentPosture, ResourceTablesLoadAndBadTablesAreRefused)
{
    const Posture stand = resourcePosture("stand.xml");
    const Posture sit = resourcePosture("sit.xml");
    EXPECT_GT(stand.stiffness[LKneePitch], 0.3);
    EXPECT_GT(sit.position_rad[LKneePitch], stand.position_rad[LKneePitch]); // sitting bends more
    const std::string one = "<joint name=\"HeadYaw\" position_rad=\"0\" stiffness=\"0.5\"/>";
    EXPECT_FALSE(parsePosture("<posture>" + one + "</posture>").ok()); // 24 joints missing
    EXPECT_FALSE(parsePosture("<posture><joint name=\"Tail\" position_rad=\"0\" stiffness=\"0\"/></posture>").ok());
    std::string xml = "<posture>";
    for (std::size_t j = 0; j < kJointCount; ++j)
        xml += std::string("<joint name=\"") + jointName(j) + "\" position_rad=\"0.1\" stiffness=\"0.4\"/>";
    EXPECT_TRUE(parsePosture(xml + "</posture>").ok());
    EXPECT_FALSE(parsePosture(xml + one + "</posture>").ok()); // HeadYaw twice
    std::string stiff = xml;
    stiff.replace(stiff.find("0.4"), 3, "1.5");
    EXPECT_FALSE(parsePosture(stiff + "</posture>").ok());
    std::string nan = xml;
    nan.replace(nan.find("0.1"), 3, "nan");
    EXPECT_FALSE(parsePosture(nan + "</posture>").ok());
}

TEST(AgentLola, TakeOverRampsToStandingWithoutAJump)
{
    Rig rig;
    ASSERT_TRUE(rig.lola->ok());
    ASSERT_TRUE(rig.standing()) << rig.loop->lastError();
    std::this_thread::sleep_for(std::chrono::milliseconds(50)); // the last ramp step in flight
    const auto commands = rig.lola->commands();
    ASSERT_GT(commands.size(), 20u);
    const double step = BodyController::Options{}.max_joint_step_rad + 1e-6;
    // The first command starts at the measured (sitting, limp) posture.
    EXPECT_LT(maxError(commands.front().position_rad, rig.sit.position_rad), step);
    for (std::size_t j = 0; j < kJointCount; ++j)
        EXPECT_LE(commands.front().stiffness[j], BodyController::Options{}.stiffness_step + 1e-6);
    for (std::size_t i = 1; i < commands.size(); ++i) {
        ASSERT_LT(maxError(commands[i].position_rad, commands[i - 1].position_rad), step) << "cycle " << i;
        ASSERT_LT(maxError(commands[i].stiffness, commands[i - 1].stiffness), BodyController::Options{}.stiffness_step + 1e-6);
    }
    EXPECT_LT(maxError(commands.back().position_rad, rig.stand.position_rad), 1e-6);
    EXPECT_TRUE(waitFor([&] { return maxError(rig.lola->positions(), rig.stand.position_rad) < 0.01; }, 2.0));
}

TEST(AgentLola, HeadCommandsReachTheirTargetsAtTheSpeedLimit)
{
    Rig rig;
    ASSERT_TRUE(rig.standing());
    const std::size_t before = rig.lola->commandCount();
    ASSERT_FALSE(rig.loop->commandHead(HeadCommand{7, 0.6, 0.3, 1.0}));
    ASSERT_TRUE(waitFor([&] { return rig.loop->headState().settled; }, 5.0));
    const HeadState s = rig.loop->headState();
    EXPECT_EQ(s.command_id, 7u);
    EXPECT_NEAR(s.reading_yaw_rad, 0.6, 0.005);
    EXPECT_NEAR(s.reading_pitch_rad, 0.3, 0.005);
    const auto settled = rig.loop->takeSettled();
    ASSERT_EQ(settled.size(), 1u);
    EXPECT_EQ(settled[0].command_id, 7u);
    // The set point never moved faster than the command's 1 rad/s.
    const auto commands = rig.lola->commands();
    for (std::size_t i = before + 1; i < commands.size(); ++i)
        ASSERT_LE(std::abs(commands[i].position_rad[HeadYaw] - commands[i - 1].position_rad[HeadYaw]),
                  1.0 * 0.012 + 1e-6);
    // 0.6 rad at 1 rad/s takes at least 0.6 s: about 50 cycles.
    EXPECT_GE(commands.size() - before, 45u);
    // Out of the joint range: refused, the old target stays.
    auto refused = rig.loop->commandHead(HeadCommand{8, 0.0, 0.9, 0.0});
    ASSERT_TRUE(refused);
    EXPECT_EQ(refused->code, ErrorMessage::OutOfRange);
    EXPECT_EQ(rig.loop->headState().command_id, 7u);
}

TEST(AgentLola, ADroppedClientOrExitLeavesTheRobotStanding)
{
    Rig rig;
    ASSERT_TRUE(rig.standing());
    ASSERT_FALSE(rig.loop->commandHead(HeadCommand{3, -0.4, 0.1, 0.0}));
    // The protocol client vanishes mid-move: nothing is told to the body, which goes on.
    const std::size_t n = rig.lola->commandCount();
    ASSERT_TRUE(waitFor([&] { return rig.lola->commandCount() > n + 60; }, 5.0));
    EXPECT_EQ(rig.loop->state(), BodyController::State::Standing);
    const auto last = rig.lola->commands().back();
    for (std::size_t j = 0; j < kJointCount; ++j)
        EXPECT_DOUBLE_EQ(last.stiffness[j], float(rig.stand.stiffness[j])) << jointName(j);
    // The agent exits: the last command (standing, stiff) is what LoLA holds.
    rig.loop->quit();
    const auto held = rig.lola->commands().back();
    EXPECT_LT(maxError(held.stiffness, rig.stand.stiffness), 1e-6);
    EXPECT_LT(std::abs(held.position_rad[LKneePitch] - rig.stand.position_rad[LKneePitch]), 1e-6);
}

TEST(AgentLola, StopSitsDownThenRampsStiffnessToZero)
{
    Rig rig;
    ASSERT_TRUE(rig.standing());
    const std::size_t from = rig.lola->commandCount();
    rig.loop->stop();
    ASSERT_TRUE(waitFor([&] { return rig.loop->state() == BodyController::State::Off; }, 10.0));
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
    const auto commands = rig.lola->commands();
    bool releasing = false;
    for (std::size_t i = from + 1; i < commands.size(); ++i) {
        ASSERT_LT(maxError(commands[i].position_rad, commands[i - 1].position_rad),
                  BodyController::Options{}.max_joint_step_rad + 1e-6) << "cycle " << i;
        double drop = 0.0;
        for (std::size_t j = 0; j < kJointCount; ++j)
            drop = std::max(drop, commands[i - 1].stiffness[j] - commands[i].stiffness[j]);
        ASSERT_LE(drop, BodyController::Options{}.stiffness_step + 1e-6);
        // Stiffness only falls to zero once the robot sits.
        if (commands[i].stiffness[LKneePitch] < rig.sit.stiffness[LKneePitch] - 1e-6) {
            releasing = true;
            EXPECT_LT(std::abs(commands[i].position_rad[LKneePitch] - rig.sit.position_rad[LKneePitch]), 1e-6);
        }
    }
    EXPECT_TRUE(releasing);
    EXPECT_LT(maxError(commands.back().stiffness, JointArray{}), 1e-9);
    EXPECT_LT(maxError(rig.lola->positions(), rig.sit.position_rad), 0.02);
    // A head command now is refused: the robot sits.
    auto busy = rig.loop->commandHead(HeadCommand{4, 0.0, 0.0, 0.0});
    ASSERT_TRUE(busy);
    EXPECT_EQ(busy->code, ErrorMessage::Busy);
}

TEST(AgentLola, MalformedPacketsFromThePeerAreSurvived)
{
    Rig rig;
    ASSERT_TRUE(rig.standing());
    rig.lola->inject({0xc1, 0xc1, 0xc1});                       // not MessagePack
    rig.lola->inject({0x93, 0x01, 0x02, 0x03});                 // not a map
    rig.lola->inject({0x81, 0xa8, 'P', 'o', 's', 'i', 't', 'i', 'o', 'n', 0x90}); // empty array
    rig.lola->inject({0xdb, 0x7f, 0xff, 0xff, 0xff});           // a 2 GiB string announced
    rig.lola->inject(Bytes(kMaxLolaPacketBytes + 100, 0xdc));  // a flood
    const std::uint64_t cycles = rig.loop->cycles();
    ASSERT_TRUE(waitFor([&] { return rig.loop->malformedPackets() >= 4 && rig.loop->cycles() > cycles + 50; }, 5.0))
        << rig.loop->malformedPackets() << " malformed, " << rig.loop->lastError();
    EXPECT_EQ(rig.loop->state(), BodyController::State::Standing);
    EXPECT_LT(maxError(rig.lola->positions(), rig.stand.position_rad), 0.01);
    // The head still answers.
    ASSERT_FALSE(rig.loop->commandHead(HeadCommand{9, 0.2, 0.0, 0.0}));
    EXPECT_TRUE(waitFor([&] { return rig.loop->headState().settled; }, 3.0));
}

TEST(AgentLola, ALolaRestartIsAFreshSmoothTakeOver)
{
    Rig rig;
    ASSERT_TRUE(rig.standing());
    rig.lola->dropConnection();
    ASSERT_TRUE(waitFor([&] { return rig.lola->connectionsAccepted() == 2; }, 3.0));
    ASSERT_TRUE(rig.standing(5.0));
    // The new take-over starts from what LoLA then measures, which lags the last command of the
    // old connection by the joints' response: that one step may be larger, by the lag only.
    const auto commands = rig.lola->commands();
    int larger = 0;
    for (std::size_t i = 1; i < commands.size(); ++i) {
        const double step = maxError(commands[i].position_rad, commands[i - 1].position_rad);
        if (step > BodyController::Options{}.max_joint_step_rad + 1e-6) {
            ++larger;
            EXPECT_LT(step, 0.03);
        }
    }
    EXPECT_LE(larger, 1);
}

// The joints at a frame's timestamp: interpolated between the cycles around it, clamped outside
// the history.
TEST(AgentLola, PositionsAtAMomentFollowTheMeasuredHead)
{
    Rig rig;
    JointArray q{};
    EXPECT_FALSE(rig.loop->positionsAt(monotonicSeconds(), q)) << "no packet yet";
    ASSERT_TRUE(rig.standing());
    ASSERT_FALSE(rig.loop->commandHead(HeadCommand{3, 0.0, 0.4, 0.5}));
    const double start_s = monotonicSeconds();
    ASSERT_TRUE(waitFor([&] { return rig.loop->headState().settled; }, 5.0));
    const double end_s = monotonicSeconds();
    // While the head moved at 0.5 rad/s, readings at later moments are further down.
    JointArray early{}, late{}, after{}, future{};
    ASSERT_TRUE(rig.loop->positionsAt(start_s + 0.2, early));
    ASSERT_TRUE(rig.loop->positionsAt(start_s + 0.6, late));
    ASSERT_TRUE(rig.loop->positionsAt(end_s, after));
    ASSERT_TRUE(rig.loop->positionsAt(end_s + 100.0, future));
    EXPECT_LT(early[HeadPitch], late[HeadPitch] - 0.1);
    EXPECT_NEAR(late[HeadPitch] - early[HeadPitch], 0.5 * 0.4, 0.05);
    EXPECT_NEAR(after[HeadPitch], 0.4, 0.01);
    EXPECT_NEAR(future[HeadPitch], 0.4, 0.01) << "clamped to the newest cycle";
    EXPECT_NEAR(after[LKneePitch], rig.stand.position_rad[LKneePitch], 0.01);
}
