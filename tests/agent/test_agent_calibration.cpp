// A calibration against hm-agent in one process: hmanager's CalibrationSession (a short pitch
// sweep, 2 degree steps, no radial sweep) over the agent serving the fake LoLA and the rendered
// fake cameras. The truth has no servo error, so the fitted profile must be near zero and the
// placement near the truth's.
#include "hm/net/calibration_session.h"

#include "../net/net_test_util.h"
#include "fake_robot.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>

using hm::agent::test::Robot;

TEST(AgentCalibration, APitchSweepOverTheAgentFitsASaneProfile)
{
    hmtest::app();
    Robot robot;
    ASSERT_TRUE(robot.lola->ok());
    ASSERT_TRUE(robot.standing());

    hm::net::CalibrationRequest request;
    request.station = {"nominal", robot.truth.nominal_placement};
    request.pitch_step_rad = 2.0 * M_PI / 180.0;
    request.set_dir = robot.dir + "/set";
    request.tool_version = "test";
    request.timeout_ms = 20000;
    hm::net::CalibrationObserver observer;
    std::vector<std::string> notes;
    observer.note = [&](const std::string &line) { notes.push_back(line); };
    // Nothing to carry: the fake robot stands where the truth says.
    observer.putDownByHand = [](const hm::Placement &, const std::string &) { return hm::Status(); };

    hm::net::RobotClient client;
    hm::net::CalibrationSession session(client, request, observer);
    hm::Status st = session.connect(QStringLiteral("127.0.0.1"), robot.server->port());
    ASSERT_TRUE(st) << st.message();
    for (auto step : {&hm::net::CalibrationSession::capturePitchSweep, &hm::net::CalibrationSession::captureOffset,
                      &hm::net::CalibrationSession::finishCapture}) {
        st = (session.*step)();
        ASSERT_TRUE(st) << st.message();
    }
    client.disconnectFromRobot();
    auto outcome = session.fit();
    ASSERT_TRUE(outcome) << outcome.message();
    const hm::ExtrinsicCalibration &cal = outcome->extrinsic;
    for (const auto &w : cal.warnings)
        std::printf("warning: %s\n", w.c_str());
    EXPECT_GT(outcome->frames[hm::Purpose::PitchSweep], 20);
    EXPECT_LT(std::abs(cal.pitch_bias_rad), 0.3 * M_PI / 180.0);
    EXPECT_LT(std::abs(cal.fit.height_offset_mm), 5.0);
    ASSERT_FALSE(cal.fit.placements.empty());
    EXPECT_LT(std::hypot(cal.fit.placements[0].x_mm - robot.truth.placement.x_mm,
                         cal.fit.placements[0].y_mm - robot.truth.placement.y_mm), 30.0);
    std::printf("frames %d, pitch bias %.3f deg, height offset %.1f mm, placement (%.0f, %.0f)\n",
                outcome->frames[hm::Purpose::PitchSweep], cal.pitch_bias_rad * 180.0 / M_PI,
                cal.fit.height_offset_mm, cal.fit.placements[0].x_mm, cal.fit.placements[0].y_mm);
}
