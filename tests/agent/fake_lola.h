#pragma once

// A fake LoLA for the tests: a Unix stream socket in a temporary folder that sends a sensor
// packet every 12 ms in LoLA's MessagePack layout (all of LoLA's keys, not only those the agent
// reads), takes actuator maps back, and moves each joint with first-order dynamics towards its
// commanded position while its stiffness is above zero. It reads the commands with msgpack-cxx
// directly, not with the agent's codec, so that a bug there cannot hide itself.

#include "hm/agent/joints.h"

#ifndef MSGPACK_NO_BOOST
#define MSGPACK_NO_BOOST 1
#endif
#include <msgpack.hpp>

#include <atomic>
#include <chrono>
#include <cmath>
#include <cstring>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include <poll.h>
#include <sys/socket.h>
#include <sys/un.h>
#include <unistd.h>

namespace hm::agent::test {

class FakeLola
{
public:
    struct Command {
        JointArray position_rad{};
        JointArray stiffness{};
    };
    struct Options {
        double cycle_s = 0.012;
        double time_constant_s = 0.03; ///< of every joint's first-order response
    };

    FakeLola(std::string path, JointArray initial_rad) : FakeLola(std::move(path), initial_rad, Options()) {}
    FakeLola(std::string path, JointArray initial_rad, Options options)
        : m_path(std::move(path)), m_options(options)
    {
        m_position = initial_rad;
        m_stiffness.fill(0.0);
        m_listen = ::socket(AF_UNIX, SOCK_STREAM | SOCK_CLOEXEC, 0);
        sockaddr_un addr{};
        addr.sun_family = AF_UNIX;
        std::strncpy(addr.sun_path, m_path.c_str(), sizeof addr.sun_path - 1);
        ::unlink(m_path.c_str());
        m_ok = m_listen >= 0 && ::bind(m_listen, reinterpret_cast<sockaddr *>(&addr), sizeof addr) == 0 &&
               ::listen(m_listen, 1) == 0;
        m_thread = std::thread([this] { run(); });
    }

    ~FakeLola()
    {
        m_running = false;
        m_thread.join();
        if (m_client >= 0)
            ::close(m_client);
        ::close(m_listen);
        ::unlink(m_path.c_str());
    }

    bool ok() const { return m_ok; }

    /// Every command received, in order.
    std::vector<Command> commands() const
    {
        std::lock_guard lock(m_mutex);
        return m_commands;
    }
    std::size_t commandCount() const
    {
        std::lock_guard lock(m_mutex);
        return m_commands.size();
    }
    JointArray positions() const
    {
        std::lock_guard lock(m_mutex);
        return m_position;
    }
    JointArray stiffness() const
    {
        std::lock_guard lock(m_mutex);
        return m_stiffness;
    }
    /// Sends these bytes instead of the next sensor packet.
    void inject(std::vector<std::uint8_t> bytes)
    {
        std::lock_guard lock(m_mutex);
        m_injected.push_back(std::move(bytes));
    }
    /// Closes the agent's connection (as a LoLA restart would).
    void dropConnection() { m_drop = true; }
    int connectionsAccepted() const { return m_accepted; }

private:
    void packArray(msgpack::packer<msgpack::sbuffer> &pk, const char *key, const double *v, std::size_t n)
    {
        pk.pack(std::string(key));
        pk.pack_array(std::uint32_t(n));
        for (std::size_t i = 0; i < n; ++i) {
            // Float 32 always, as LoLA sends (msgpack-cxx's pack_float turns 0.0 into an integer).
            const float f = float(v[i]);
            std::uint32_t bits = 0;
            std::memcpy(&bits, &f, sizeof bits);
            const char bytes[5] = {char(0xca), char(bits >> 24), char((bits >> 16) & 0xff),
                                   char((bits >> 8) & 0xff), char(bits & 0xff)};
            m_buffer->write(bytes, sizeof bytes);
        }
    }

    std::vector<std::uint8_t> sensorPacket()
    {
        // LoLA's keys; the values the agent does not read are plausible constants.
        const double zeros[25] = {};
        const double battery[4] = {0.9, 0.0, 0.0, 30.0};
        const double gravity[3] = {0.0, 0.0, -9.81};
        msgpack::sbuffer buffer;
        msgpack::packer<msgpack::sbuffer> pk(&buffer);
        m_buffer = &buffer;
        pk.pack_map(13);
        pk.pack(std::string("RobotConfig"));
        pk.pack_array(4);
        for (const char *s : {"P0000073A07S8C700011", "6.0.0", "P0000074A05S93M00061", "6.0.0"})
            pk.pack(std::string(s));
        packArray(pk, "Accelerometer", gravity, 3);
        packArray(pk, "Angles", zeros, 2);
        packArray(pk, "Battery", battery, 4);
        packArray(pk, "Current", zeros, kJointCount);
        packArray(pk, "FSR", zeros, 8);
        packArray(pk, "Gyroscope", zeros, 3);
        packArray(pk, "Position", m_position.data(), kJointCount);
        packArray(pk, "Sonar", zeros, 2);
        packArray(pk, "Stiffness", m_stiffness.data(), kJointCount);
        packArray(pk, "Temperature", zeros, kJointCount);
        packArray(pk, "Touch", zeros, 14);
        pk.pack(std::string("Status"));
        pk.pack_array(std::uint32_t(kJointCount));
        for (std::size_t i = 0; i < kJointCount; ++i)
            pk.pack(0);
        const auto *p = reinterpret_cast<const std::uint8_t *>(buffer.data());
        return std::vector<std::uint8_t>(p, p + buffer.size());
    }

    static bool readJoints(const msgpack::object &o, JointArray &out)
    {
        if (o.type != msgpack::type::ARRAY || o.via.array.size != kJointCount)
            return false;
        for (std::size_t i = 0; i < kJointCount; ++i) {
            const auto &v = o.via.array.ptr[i];
            if (v.type != msgpack::type::FLOAT32 && v.type != msgpack::type::FLOAT64)
                return false;
            out[i] = v.via.f64;
        }
        return true;
    }

    void takeCommands()
    {
        std::uint8_t buffer[8192];
        for (;;) {
            const ssize_t n = ::recv(m_client, buffer, sizeof buffer, MSG_DONTWAIT);
            if (n <= 0)
                return;
            m_unpacker.reserve_buffer(std::size_t(n));
            std::memcpy(m_unpacker.buffer(), buffer, std::size_t(n));
            m_unpacker.buffer_consumed(std::size_t(n));
            msgpack::object_handle oh;
            while (m_unpacker.next(oh)) {
                const msgpack::object &o = oh.get();
                if (o.type != msgpack::type::MAP)
                    continue;
                Command c = m_current;
                for (std::uint32_t i = 0; i < o.via.map.size; ++i) {
                    const auto &kv = o.via.map.ptr[i];
                    if (kv.key.type != msgpack::type::STR)
                        continue;
                    const std::string key(kv.key.via.str.ptr, kv.key.via.str.size);
                    if (key == "Position")
                        readJoints(kv.val, c.position_rad);
                    else if (key == "Stiffness")
                        readJoints(kv.val, c.stiffness);
                }
                std::lock_guard lock(m_mutex);
                m_current = c;
                m_haveCommand = true;
                m_commands.push_back(c);
            }
        }
    }

    void run()
    {
        auto next = std::chrono::steady_clock::now();
        while (m_running) {
            if (m_client < 0) {
                pollfd p{m_listen, POLLIN, 0};
                if (::poll(&p, 1, 10) == 1) {
                    m_client = ::accept4(m_listen, nullptr, nullptr, SOCK_CLOEXEC);
                    m_unpacker = msgpack::unpacker();
                    ++m_accepted;
                }
                next = std::chrono::steady_clock::now();
                continue;
            }
            next += std::chrono::microseconds(int(m_options.cycle_s * 1e6));
            std::this_thread::sleep_until(next);
            takeCommands();
            if (m_drop.exchange(false)) {
                ::close(m_client);
                m_client = -1;
                continue;
            }
            std::vector<std::uint8_t> packet;
            {
                std::lock_guard lock(m_mutex);
                // First-order joints: each moves towards its commanded position while stiff.
                const double alpha = 1.0 - std::exp(-m_options.cycle_s / m_options.time_constant_s);
                if (m_haveCommand) {
                    for (std::size_t j = 0; j < kJointCount; ++j) {
                        m_stiffness[j] = m_current.stiffness[j];
                        if (m_current.stiffness[j] > 0.0)
                            m_position[j] += alpha * (m_current.position_rad[j] - m_position[j]);
                    }
                }
                if (!m_injected.empty()) {
                    packet = std::move(m_injected.front());
                    m_injected.erase(m_injected.begin());
                }
            }
            if (packet.empty())
                packet = sensorPacket();
            ::send(m_client, packet.data(), packet.size(), MSG_NOSIGNAL);
        }
    }

    std::string m_path;
    Options m_options;
    msgpack::sbuffer *m_buffer = nullptr; ///< the packet being packed
    int m_listen = -1;
    int m_client = -1;
    bool m_ok = false;
    std::atomic<bool> m_running{true};
    std::atomic<bool> m_drop{false};
    std::atomic<int> m_accepted{0};
    mutable std::mutex m_mutex;
    JointArray m_position{};
    JointArray m_stiffness{};
    Command m_current;
    bool m_haveCommand = false;
    std::vector<Command> m_commands;
    std::vector<std::vector<std::uint8_t>> m_injected;
    msgpack::unpacker m_unpacker;
    std::thread m_thread;
};

} // namespace hm::agent::test
