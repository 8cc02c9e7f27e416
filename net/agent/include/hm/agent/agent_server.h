#pragma once

// The robot protocol served over TCP by hm-agent: one client at a time, plain POSIX sockets and
// poll(2) in one event-loop thread, and one capture thread per camera. Cameras, head and
// configuration sit behind the interfaces below, so that tests run the whole server in-process
// with fakes (tests/agent/test_agent_server.cpp, test_agent_e2e.cpp).

#include "hm/agent/config_folder.h"
#include "hm/agent/kinematics.h"
#include "hm/agent/protocol.h"
#include "hm/agent/v4l2_camera.h"
#include "hm/core/result.h"

#include <array>
#include <atomic>
#include <condition_variable>
#include <cstdint>
#include <deque>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <vector>

namespace hm::agent {

class LolaLoop;

/// The robot's cameras. capture() is called from one thread per camera, never concurrently for
/// one camera.
class CameraSource
{
public:
    virtual ~CameraSource() = default;
    /// The cameras served and their sizes (Hello).
    virtual std::vector<CameraInfo> cameras() const = 0;
    /// Waits up to timeout_ms for the camera's next frame; timestamps are CLOCK_MONOTONIC.
    virtual Result<CapturedFrame> capture(Camera camera, int timeout_ms) = 0;
};

/// The head (and the joint readings the camera heights come from).
class HeadDriver
{
public:
    virtual ~HeadDriver() = default;
    virtual std::optional<ErrorMessage> commandHead(const HeadCommand &command) = 0;
    virtual HeadState headState() = 0;
    /// HeadStates of commands that settled since the last call.
    virtual std::vector<HeadState> takeSettled() = 0;
    /// Measured joint angles at a CLOCK_MONOTONIC moment; false while none are known.
    virtual bool positionsAt(double timestamp_s, JointArray &position_rad) = 0;
};

/// Both cameras through V4L2; a camera is opened on first use and again after it failed.
class V4l2CameraSource : public CameraSource
{
public:
    /// options[0] the top camera, options[1] the bottom one.
    V4l2CameraSource(SysCalls sys, std::array<V4l2Camera::Options, 2> options)
        : V4l2CameraSource(std::array<SysCalls, 2>{sys, sys}, std::move(options)) {}
    /// A system-call table per camera (tests: one fake device each).
    V4l2CameraSource(std::array<SysCalls, 2> sys, std::array<V4l2Camera::Options, 2> options);

    std::vector<CameraInfo> cameras() const override;
    Result<CapturedFrame> capture(Camera camera, int timeout_ms) override;

private:
    std::array<std::unique_ptr<V4l2Camera>, 2> m_cameras;
};

/// The head through the LoLA thread.
class LolaHeadDriver : public HeadDriver
{
public:
    explicit LolaHeadDriver(LolaLoop &loop) : m_loop(loop) {}

    std::optional<ErrorMessage> commandHead(const HeadCommand &command) override;
    HeadState headState() override;
    std::vector<HeadState> takeSettled() override;
    bool positionsAt(double timestamp_s, JointArray &position_rad) override;

private:
    LolaLoop &m_loop;
};

/// Serves docs/protocol.md to one client at a time. A second client gets Error 4 (busy) and is
/// closed: the head and LoLA have one owner, and RobotClient's reconnection would make two
/// clients that replaced each other take turns for ever. TCP keep-alive (dead after about 11 s)
/// frees the place of a client that vanished without closing.
///
/// An ImageRequest is answered with the first frame taken after it arrived; streams send the
/// newest frame not yet sent, at most at their rate, dropping due frames while more than
/// max_queued_bytes wait to be written. Every Image carries the head readings and camera height
/// of the joints measured at the frame's timestamp.
class AgentServer
{
public:
    struct Options {
        std::string bind_address = "127.0.0.1";
        std::uint16_t port = 5710;      ///< 0: any free port (tests)
        std::string robot_id;           ///< empty: the host name
        NaoLinks links;
        int config_poll_ms = 1000;      ///< how often the configuration file is looked at
        std::size_t max_queued_bytes = 8u * 1024u * 1024u;
        int image_timeout_ms = 3000;    ///< an ImageRequest no frame answered gets Error 5
        bool log = true;                ///< connection events on stderr
    };

    /// config may be null: no configuration module (ConfigStatusRequest gets Error 2).
    AgentServer(CameraSource &cameras, HeadDriver &head, ConfigFolder *config, Options options);
    ~AgentServer();
    AgentServer(const AgentServer &) = delete;
    AgentServer &operator=(const AgentServer &) = delete;

    /// Binds, listens and starts the threads.
    Status start();
    void stop();
    /// The port listened on (the chosen one when Options::port is 0).
    std::uint16_t port() const { return m_port; }

    Hello hello() const;
    std::uint64_t connectionsAccepted() const { return m_accepted; }
    std::uint64_t connectionsRefused() const { return m_refused; }
    std::uint64_t framesDropped() const { return m_dropped; }

private:
    struct CameraSlot;
    struct Connection;

    void run();
    void captureLoop(std::size_t index);
    void accept();
    void readClient();
    void writeClient();
    void handle(const Message &message);
    void serveFrames(double now_s);
    void closeClient(const std::string &reason);
    void send(const Message &message);
    std::optional<Image> makeImage(const CapturedFrame &frame, Camera camera, std::uint32_t request_id);
    void log(const std::string &line) const;

    CameraSource &m_cameras;
    HeadDriver &m_head;
    ConfigFolder *m_config;
    Options m_options;
    std::vector<CameraInfo> m_cameraInfo;

    int m_listen = -1;
    int m_wake = -1; ///< eventfd: a frame arrived, or stop
    std::uint16_t m_port = 0;
    std::atomic<bool> m_running{false};
    std::thread m_loop;
    std::array<std::unique_ptr<CameraSlot>, 2> m_slots;
    std::unique_ptr<Connection> m_client;
    std::array<std::uint32_t, 2> m_sequence{};
    std::atomic<std::uint64_t> m_accepted{0};
    std::atomic<std::uint64_t> m_refused{0};
    std::atomic<std::uint64_t> m_dropped{0};
};

} // namespace hm::agent
