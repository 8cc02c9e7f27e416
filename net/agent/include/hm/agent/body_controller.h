#pragma once

#include "hm/agent/lola_codec.h"
#include "hm/agent/posture.h"
#include "hm/agent/protocol.h"

#include <optional>
#include <vector>

namespace hm::agent {

/// Head joint range of a Nao V6 (sensor readings); targets outside it are refused.
struct HeadRange {
    double min_yaw_rad = -2.0857;
    double max_yaw_rad = 2.0857;
    double min_pitch_rad = -0.6720;
    double max_pitch_rad = 0.5149;
};

/// What the agent does with the body, one LoLA cycle at a time (no I/O: LolaLoop feeds it).
///
/// Taking over: the first packet's measured positions and stiffnesses are the start; every joint
/// then moves towards the stand posture by at most max_joint_step_rad and every stiffness by at
/// most stiffness_step per cycle, so nothing jumps whatever posture the robot was in. Standing:
/// body joints hold the stand posture; the head is a servo: the set point moves towards the
/// commanded readings at the command's speed (capped by the servo's own), and a slow integral
/// term removes the steady error a loaded joint shows, so the readings reach the target. The
/// command is settled once the readings stay within settle_tolerance_rad for settle_cycles.
/// Stopping: every joint ramps to the sit posture, then every stiffness ramps to zero. A client
/// of the robot protocol going away changes nothing: the robot keeps standing.
class BodyController
{
public:
    struct Options {
        double cycle_s = 0.012;              ///< LoLA's cycle (83 Hz)
        double max_joint_step_rad = 0.01;    ///< per cycle while ramping (0.83 rad/s)
        double stiffness_step = 0.01;        ///< per cycle while ramping
        double head_max_speed_rad_s = 2.0;   ///< the head servo's own limit
        double settle_tolerance_rad = 0.005;
        int settle_cycles = 3;
        double head_integral_gain = 0.1;     ///< fraction of the reading's error added per cycle
        double head_integral_limit_rad = 0.05;
        HeadRange head_range;
    };

    enum class State { WaitingForSensors, TakingOver, Standing, SittingDown, Releasing, Off };

    BodyController(Posture stand, Posture sit, Options options);
    BodyController(Posture stand, Posture sit) : BodyController(std::move(stand), std::move(sit), Options{}) {}

    /// One cycle: the sensor values of this packet in, the actuator values to answer with out.
    LolaActuators cycle(const LolaSensors &sensors, double now_s);
    /// The last answer (sent again when a packet could not be read, to keep the cycle fed).
    const std::optional<LolaActuators> &lastActuators() const { return m_last; }

    /// Accepts a head command (replacing an older one) or says why not.
    std::optional<ErrorMessage> commandHead(const HeadCommand &command);
    HeadState headState() const;
    /// HeadStates of commands that settled since the last call (the server broadcasts them).
    std::vector<HeadState> takeSettled();

    /// Sit down, then ramp every stiffness to zero.
    void stop();
    /// Stand up again after stop() (a new take-over from the measured posture).
    void standUp();
    /// LoLA went away: the next packet is a fresh take-over from what it then measures.
    void lolaLost();

    State state() const { return m_state; }
    const Options &options() const { return m_options; }

private:
    bool rampTowards(const Posture &target, bool head_too);
    void headServo(const LolaSensors &sensors, double max_step_rad);

    Posture m_stand;
    Posture m_sit;
    Options m_options;
    State m_state = State::WaitingForSensors;
    LolaActuators m_command;                 ///< what was sent last cycle
    std::optional<LolaActuators> m_last;
    HeadCommand m_head;                      ///< the target; command_id 0 until one came
    double m_headOffsetYaw_rad = 0.0;        ///< integral terms
    double m_headOffsetPitch_rad = 0.0;
    double m_headSetYaw_rad = 0.0;           ///< servo set point before the integral term
    double m_headSetPitch_rad = 0.0;
    double m_readingYaw_rad = 0.0;
    double m_readingPitch_rad = 0.0;
    double m_prevReadingYaw_rad = 0.0;
    double m_prevReadingPitch_rad = 0.0;
    double m_now_s = 0.0;
    int m_withinCycles = 0;
    bool m_settled = true;
    std::vector<HeadState> m_settledEvents;
};

const char *toString(BodyController::State state);

} // namespace hm::agent
