#include "hm/agent/lola_client.h"

#include <algorithm>
#include <iterator>

#include <cerrno>
#include <chrono>
#include <cstring>
#include <ctime>

#include <poll.h>
#include <sys/socket.h>
#include <sys/un.h>
#include <unistd.h>

namespace hm::agent {

double monotonicSeconds()
{
    timespec ts{};
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return double(ts.tv_sec) + 1e-9 * double(ts.tv_nsec);
}

LolaClient::~LolaClient() { disconnect(); }

Status LolaClient::connect(const std::string &path)
{
    disconnect();
    sockaddr_un addr{};
    addr.sun_family = AF_UNIX;
    if (path.empty() || path.size() >= sizeof addr.sun_path)
        return makeError("LoLA socket path '" + path + "' is empty or longer than " +
                         std::to_string(sizeof addr.sun_path - 1) + " bytes");
    std::memcpy(addr.sun_path, path.c_str(), path.size());
    const int fd = ::socket(AF_UNIX, SOCK_STREAM | SOCK_CLOEXEC, 0);
    if (fd < 0)
        return makeError(std::string("socket: ") + std::strerror(errno));
    if (::connect(fd, reinterpret_cast<const sockaddr *>(&addr), sizeof addr) != 0) {
        const int e = errno;
        ::close(fd);
        return makeError("cannot connect to LoLA at " + path + ": " + std::strerror(e));
    }
    m_fd = fd;
    m_reader = LolaStreamReader();
    return {};
}

void LolaClient::disconnect()
{
    if (m_fd >= 0)
        ::close(m_fd);
    m_fd = -1;
}

LolaClient::Received LolaClient::receive(LolaSensors &sensors, int timeout_ms)
{
    if (m_fd < 0)
        return Received::Closed;
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::milliseconds(timeout_ms);
    for (;;) {
        if (auto packet = m_reader.next()) {
            if (!*packet) {
                m_error = packet->message();
                return Received::Malformed;
            }
            sensors = **packet;
            return Received::Packet;
        }
        const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(deadline - std::chrono::steady_clock::now());
        if (left.count() <= 0)
            return Received::Timeout;
        pollfd p{m_fd, POLLIN, 0};
        const int n = ::poll(&p, 1, int(left.count()));
        if (n < 0 && errno == EINTR)
            continue;
        if (n == 0)
            return Received::Timeout;
        std::uint8_t buffer[4096];
        const ssize_t got = n < 0 ? -1 : ::recv(m_fd, buffer, sizeof buffer, 0);
        if (got < 0 && errno == EINTR)
            continue;
        if (got <= 0) {
            m_error = got == 0 ? "LoLA closed the connection" : std::string("recv: ") + std::strerror(errno);
            disconnect();
            return Received::Closed;
        }
        m_reader.feed(buffer, std::size_t(got));
    }
}

Status LolaClient::send(const LolaActuators &actuators)
{
    if (m_fd < 0)
        return makeError("not connected to LoLA");
    const Bytes packet = packActuators(actuators);
    std::size_t sent = 0;
    while (sent < packet.size()) {
        const ssize_t n = ::send(m_fd, packet.data() + sent, packet.size() - sent, MSG_NOSIGNAL);
        if (n < 0 && errno == EINTR)
            continue;
        if (n <= 0) {
            const std::string why = std::string("send to LoLA: ") + std::strerror(errno);
            disconnect();
            return makeError(why);
        }
        sent += std::size_t(n);
    }
    return {};
}

LolaLoop::LolaLoop(Posture stand, Posture sit, Options options)
    : m_options(std::move(options)), m_body(std::move(stand), std::move(sit), m_options.body)
{
}

LolaLoop::~LolaLoop() { quit(); }

void LolaLoop::start()
{
    if (m_running.exchange(true))
        return;
    m_thread = std::thread([this] { run(); });
}

void LolaLoop::quit()
{
    m_running = false;
    if (m_thread.joinable())
        m_thread.join();
}

void LolaLoop::run()
{
    LolaClient client;
    while (m_running) {
        if (!client.isConnected()) {
            if (Status s = client.connect(m_options.socket_path); !s) {
                {
                    std::lock_guard lock(m_mutex);
                    m_lastError = s.message();
                }
                std::this_thread::sleep_for(std::chrono::milliseconds(m_options.reconnect_ms));
                continue;
            }
            ++m_connections;
        }
        LolaSensors sensors;
        const auto got = client.receive(sensors, 100);
        if (got == LolaClient::Received::Timeout)
            continue;
        if (got == LolaClient::Received::Closed) {
            std::lock_guard lock(m_mutex);
            m_lastError = client.error();
            m_body.lolaLost();
            m_history.clear(); // no readings of a body LoLA no longer reports
            continue;
        }
        std::optional<LolaActuators> answer;
        {
            std::lock_guard lock(m_mutex);
            if (got == LolaClient::Received::Packet) {
                const double now_s = monotonicSeconds();
                answer = m_body.cycle(sensors, now_s);
                m_sensors = sensors;
                m_haveSensors = true;
                m_history.push_back({now_s, sensors.position_rad});
                if (m_history.size() > kHistoryCycles)
                    m_history.pop_front();
            } else {
                // A packet we could not read: answer with the last command so that LoLA's cycle
                // goes on and the robot holds still.
                m_lastError = client.error();
                answer = m_body.lastActuators();
            }
        }
        if (got == LolaClient::Received::Packet)
            ++m_cycles;
        else
            ++m_malformed;
        if (answer) {
            if (Status s = client.send(*answer); !s) {
                std::lock_guard lock(m_mutex);
                m_lastError = s.message();
                m_body.lolaLost();
            }
        }
    }
}

std::optional<ErrorMessage> LolaLoop::commandHead(const HeadCommand &command)
{
    std::lock_guard lock(m_mutex);
    return m_body.commandHead(command);
}

HeadState LolaLoop::headState() const
{
    std::lock_guard lock(m_mutex);
    return m_body.headState();
}

std::vector<HeadState> LolaLoop::takeSettled()
{
    std::lock_guard lock(m_mutex);
    return m_body.takeSettled();
}

void LolaLoop::stop()
{
    std::lock_guard lock(m_mutex);
    m_body.stop();
}

void LolaLoop::standUp()
{
    std::lock_guard lock(m_mutex);
    m_body.standUp();
}

BodyController::State LolaLoop::state() const
{
    std::lock_guard lock(m_mutex);
    return m_body.state();
}

bool LolaLoop::lastSensors(LolaSensors &sensors) const
{
    std::lock_guard lock(m_mutex);
    sensors = m_sensors;
    return m_haveSensors;
}

bool LolaLoop::positionsAt(double timestamp_s, JointArray &position_rad) const
{
    std::lock_guard lock(m_mutex);
    if (m_history.empty())
        return false;
    if (timestamp_s <= m_history.front().time_s) {
        position_rad = m_history.front().position_rad;
        return true;
    }
    if (timestamp_s >= m_history.back().time_s) {
        position_rad = m_history.back().position_rad;
        return true;
    }
    auto after = std::lower_bound(m_history.begin(), m_history.end(), timestamp_s,
                                  [](const Sample &s, double t) { return s.time_s < t; });
    auto before = std::prev(after);
    const double span = after->time_s - before->time_s;
    const double f = span > 0.0 ? (timestamp_s - before->time_s) / span : 1.0;
    for (std::size_t i = 0; i < kJointCount; ++i)
        position_rad[i] = before->position_rad[i] + f * (after->position_rad[i] - before->position_rad[i]);
    return true;
}

std::string LolaLoop::lastError() const
{
    std::lock_guard lock(m_mutex);
    return m_lastError;
}

} // namespace hm::agent
