#include "hm/agent/body_controller.h"

#include <algorithm>
#include <cmath>

namespace hm::agent {

namespace {

/// Moves value towards target by at most step; true when it got there.
bool stepTowards(double &value, double target, double step)
{
    const double d = target - value;
    if (std::abs(d) <= step) {
        value = target;
        return true;
    }
    value += d > 0 ? step : -step;
    return false;
}

double clampAbs(double v, double limit) { return std::clamp(v, -limit, limit); }

constexpr double kStill_rad = 2e-4;           ///< reading change per cycle of a joint at rest
constexpr double kMaxIntegralStep_rad = 0.001; ///< per cycle

} // namespace

const char *toString(BodyController::State state)
{
    switch (state) {
    case BodyController::State::WaitingForSensors: return "waiting-for-lola";
    case BodyController::State::TakingOver: return "taking-over";
    case BodyController::State::Standing: return "standing";
    case BodyController::State::SittingDown: return "sitting-down";
    case BodyController::State::Releasing: return "releasing";
    case BodyController::State::Off: return "off";
    }
    return "?";
}

BodyController::BodyController(Posture stand, Posture sit, Options options)
    : m_stand(std::move(stand)), m_sit(std::move(sit)), m_options(options)
{
    m_head.yaw_rad = m_stand.position_rad[HeadYaw];
    m_head.pitch_rad = m_stand.position_rad[HeadPitch];
}

bool BodyController::rampTowards(const Posture &target, bool head_too)
{
    bool reached = true;
    for (std::size_t j = 0; j < kJointCount; ++j) {
        if (!head_too && (j == HeadYaw || j == HeadPitch))
            continue;
        reached &= stepTowards(m_command.position_rad[j], target.position_rad[j], m_options.max_joint_step_rad);
        reached &= stepTowards(m_command.stiffness[j], target.stiffness[j], m_options.stiffness_step);
    }
    return reached;
}

void BodyController::headServo(const LolaSensors &sensors, double max_step_rad)
{
    double speed = m_options.head_max_speed_rad_s;
    if (m_head.max_speed_rad_s > 0.0)
        speed = std::min(speed, m_head.max_speed_rad_s);
    const double step = std::min(max_step_rad, speed * m_options.cycle_s);
    const bool atYaw = stepTowards(m_headSetYaw_rad, m_head.yaw_rad, step);
    const bool atPitch = stepTowards(m_headSetPitch_rad, m_head.pitch_rad, step);
    const double errYaw = m_head.yaw_rad - m_readingYaw_rad;
    const double errPitch = m_head.pitch_rad - m_readingPitch_rad;
    const bool still = std::abs(sensors.position_rad[HeadYaw] - m_prevReadingYaw_rad) < kStill_rad &&
                       std::abs(sensors.position_rad[HeadPitch] - m_prevReadingPitch_rad) < kStill_rad;
    if (atYaw && atPitch && still) {
        // Only once set point and joint stand still, so the term learns the steady error of a
        // loaded joint (gravity on the pitch) and never winds up while the joint still moves; in
        // small steps, so the command never jumps.
        const double dYaw = clampAbs(m_options.head_integral_gain * errYaw, kMaxIntegralStep_rad);
        const double dPitch = clampAbs(m_options.head_integral_gain * errPitch, kMaxIntegralStep_rad);
        m_headOffsetYaw_rad = clampAbs(m_headOffsetYaw_rad + dYaw, m_options.head_integral_limit_rad);
        m_headOffsetPitch_rad = clampAbs(m_headOffsetPitch_rad + dPitch, m_options.head_integral_limit_rad);
    }
    const HeadRange &r = m_options.head_range;
    m_command.position_rad[HeadYaw] = std::clamp(m_headSetYaw_rad + m_headOffsetYaw_rad, r.min_yaw_rad, r.max_yaw_rad);
    m_command.position_rad[HeadPitch] = std::clamp(m_headSetPitch_rad + m_headOffsetPitch_rad, r.min_pitch_rad, r.max_pitch_rad);
    const bool within = atYaw && atPitch && std::abs(errYaw) <= m_options.settle_tolerance_rad &&
                        std::abs(errPitch) <= m_options.settle_tolerance_rad;
    m_withinCycles = within ? m_withinCycles + 1 : 0;
    if (!m_settled && m_withinCycles >= m_options.settle_cycles) {
        m_settled = true;
        if (m_head.command_id != 0)
            m_settledEvents.push_back(headState());
    }
}

LolaActuators BodyController::cycle(const LolaSensors &sensors, double now_s)
{
    m_now_s = now_s;
    m_prevReadingYaw_rad = m_readingYaw_rad;
    m_prevReadingPitch_rad = m_readingPitch_rad;
    m_readingYaw_rad = sensors.position_rad[HeadYaw];
    m_readingPitch_rad = sensors.position_rad[HeadPitch];
    if (m_state == State::WaitingForSensors) {
        // Start from where the robot is, with the stiffness it has: the ramp begins without a jump.
        m_command.position_rad = sensors.position_rad;
        m_command.stiffness = sensors.stiffness;
        for (double &s : m_command.stiffness)
            s = std::clamp(s, 0.0, 1.0);
        m_headSetYaw_rad = sensors.position_rad[HeadYaw];
        m_headSetPitch_rad = sensors.position_rad[HeadPitch];
        m_headOffsetYaw_rad = m_headOffsetPitch_rad = 0.0;
        m_state = State::TakingOver;
    }
    switch (m_state) {
    case State::WaitingForSensors:
        break;
    case State::TakingOver: {
        const bool body = rampTowards(m_stand, false);
        bool headStiff = stepTowards(m_command.stiffness[HeadYaw], m_stand.stiffness[HeadYaw], m_options.stiffness_step);
        headStiff &= stepTowards(m_command.stiffness[HeadPitch], m_stand.stiffness[HeadPitch], m_options.stiffness_step);
        headServo(sensors, m_options.max_joint_step_rad);
        if (body && headStiff)
            m_state = State::Standing;
        break;
    }
    case State::Standing:
        rampTowards(m_stand, false); // holds: every joint is there already
        headServo(sensors, m_options.max_joint_step_rad * 100.0);
        break;
    case State::SittingDown:
        if (rampTowards(m_sit, true))
            m_state = State::Releasing;
        break;
    case State::Releasing: {
        bool zero = true;
        for (double &s : m_command.stiffness)
            zero &= stepTowards(s, 0.0, m_options.stiffness_step);
        if (zero)
            m_state = State::Off;
        break;
    }
    case State::Off:
        // Limp: follow the measured posture so that standing up again starts where the robot is.
        m_command.position_rad = sensors.position_rad;
        m_command.stiffness.fill(0.0);
        break;
    }
    m_last = m_command;
    return m_command;
}

std::optional<ErrorMessage> BodyController::commandHead(const HeadCommand &command)
{
    if (command.command_id == 0)
        return ErrorMessage{ErrorMessage::BadRequest, 0, "head command_id 0 is reserved"};
    const HeadRange &r = m_options.head_range;
    if (!(command.yaw_rad >= r.min_yaw_rad && command.yaw_rad <= r.max_yaw_rad &&
          command.pitch_rad >= r.min_pitch_rad && command.pitch_rad <= r.max_pitch_rad))
        return ErrorMessage{ErrorMessage::OutOfRange, command.command_id,
                            "head target outside the joint range (yaw ±2.0857, pitch -0.6720..0.5149 rad)"};
    if (m_state == State::SittingDown || m_state == State::Releasing || m_state == State::Off)
        return ErrorMessage{ErrorMessage::Busy, command.command_id,
                            std::string("the robot is ") + toString(m_state) + ", not standing"};
    m_head = command;
    m_settled = false;
    m_withinCycles = 0;
    return std::nullopt;
}

HeadState BodyController::headState() const
{
    HeadState s;
    s.command_id = m_head.command_id;
    s.settled = m_settled;
    s.reading_yaw_rad = m_readingYaw_rad;
    s.reading_pitch_rad = m_readingPitch_rad;
    s.target_yaw_rad = m_head.yaw_rad;
    s.target_pitch_rad = m_head.pitch_rad;
    s.timestamp_s = m_now_s;
    return s;
}

std::vector<HeadState> BodyController::takeSettled()
{
    std::vector<HeadState> events;
    events.swap(m_settledEvents);
    return events;
}

void BodyController::stop()
{
    if (m_state == State::TakingOver || m_state == State::Standing)
        m_state = State::SittingDown;
    else if (m_state == State::WaitingForSensors)
        m_state = State::Off;
}

void BodyController::standUp()
{
    if (m_state == State::Off || m_state == State::Releasing || m_state == State::SittingDown)
        m_state = State::WaitingForSensors;
}

void BodyController::lolaLost()
{
    if (m_state != State::Off)
        m_state = State::WaitingForSensors;
    m_last.reset();
}

} // namespace hm::agent
