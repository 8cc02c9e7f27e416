#pragma once

#include "hm/agent/body_controller.h"
#include "hm/agent/lola_codec.h"

#include <atomic>
#include <cstdint>
#include <deque>
#include <mutex>
#include <string>
#include <thread>

namespace hm::agent {

/// LoLA's default socket on a Nao V6.
constexpr const char *kDefaultLolaSocket = "/tmp/robocup";

/// One connection to LoLA's Unix stream socket: read a sensor packet, answer with actuators.
class LolaClient
{
public:
    enum class Received { Packet, Malformed, Timeout, Closed };

    LolaClient() = default;
    ~LolaClient();
    LolaClient(const LolaClient &) = delete;
    LolaClient &operator=(const LolaClient &) = delete;

    Status connect(const std::string &path);
    void disconnect();
    bool isConnected() const { return m_fd >= 0; }

    /// Waits up to timeout_ms for the next packet. Malformed: the packet was refused (why in
    /// error()); the connection stays usable. Closed: LoLA went away.
    Received receive(LolaSensors &sensors, int timeout_ms);
    Status send(const LolaActuators &actuators);
    const std::string &error() const { return m_error; }

private:
    int m_fd = -1;
    LolaStreamReader m_reader;
    std::string m_error;
};

/// The agent's LoLA thread: connects (and reconnects, every reconnect_ms) to LoLA, and answers
/// every sensor packet with the BodyController's actuators. Other threads talk to the controller
/// through the methods below, under one mutex.
class LolaLoop
{
public:
    struct Options {
        std::string socket_path = kDefaultLolaSocket;
        int reconnect_ms = 100;
        BodyController::Options body;
    };

    LolaLoop(Posture stand, Posture sit, Options options);
    ~LolaLoop();

    void start();
    /// Ends the thread. The robot keeps the last command (standing), as LoLA holds it.
    void quit();

    std::optional<ErrorMessage> commandHead(const HeadCommand &command);
    HeadState headState() const;
    std::vector<HeadState> takeSettled();
    void stop();
    void standUp();
    BodyController::State state() const;
    /// The last measured joint angles (for camera heights) and whether any arrived yet.
    bool lastSensors(LolaSensors &sensors) const;
    /// The measured joint angles at a moment of the last few seconds (CLOCK_MONOTONIC seconds),
    /// interpolated between the LoLA cycles around it; clamped to the oldest or newest cycle
    /// outside them. False before the first packet.
    bool positionsAt(double timestamp_s, JointArray &position_rad) const;

    std::uint64_t cycles() const { return m_cycles; }
    std::uint64_t malformedPackets() const { return m_malformed; }
    std::uint64_t connections() const { return m_connections; }
    std::string lastError() const;

private:
    void run();

    Options m_options;
    mutable std::mutex m_mutex;
    BodyController m_body;
    LolaSensors m_sensors;
    bool m_haveSensors = false;
    struct Sample {
        double time_s;
        JointArray position_rad;
    };
    std::deque<Sample> m_history; ///< the last kHistoryCycles packets' positions
    static constexpr std::size_t kHistoryCycles = 256; ///< 3 s at 83 Hz
    std::string m_lastError;
    std::atomic<bool> m_running{false};
    std::atomic<std::uint64_t> m_cycles{0};
    std::atomic<std::uint64_t> m_malformed{0};
    std::atomic<std::uint64_t> m_connections{0};
    std::thread m_thread;
};

/// Seconds of CLOCK_MONOTONIC: the protocol's timestamp_s.
double monotonicSeconds();

} // namespace hm::agent
