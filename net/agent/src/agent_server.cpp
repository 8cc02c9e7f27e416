#include "hm/agent/agent_server.h"

#include "hm/agent/lola_client.h"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>

#include <arpa/inet.h>
#include <netinet/in.h>
#include <netinet/tcp.h>
#include <poll.h>
#include <sys/eventfd.h>
#include <sys/ioctl.h>
#include <sys/socket.h>
#include <unistd.h>

namespace hm::agent {

namespace {

std::size_t indexOf(Camera camera) { return camera == Camera::Top ? 0 : 1; }
Camera cameraAt(std::size_t index) { return index == 0 ? Camera::Top : Camera::Bottom; }
const char *nameOf(Camera camera) { return camera == Camera::Top ? "top" : "bottom"; }

constexpr int kLoopTickMs = 5;         ///< head settles and stream deadlines are looked at so often
constexpr int kCaptureTimeoutMs = 200; ///< one capture() call; the thread checks for stop between
constexpr int kCaptureRetryMs = 200;   ///< after a camera failed
constexpr std::size_t kReadChunk = 64 * 1024;
constexpr std::size_t kMaxPendingRequests = 8; ///< per camera; more get Error 4, as hm::net's server

std::string peerName(const sockaddr_in &addr)
{
    char text[INET_ADDRSTRLEN] = "?";
    ::inet_ntop(AF_INET, &addr.sin_addr, text, sizeof text);
    return std::string(text) + ":" + std::to_string(ntohs(addr.sin_port));
}

void wake(int fd)
{
    const std::uint64_t one = 1;
    [[maybe_unused]] const auto written = ::write(fd, &one, sizeof one);
}

} // namespace

// ---- V4l2CameraSource, LolaHeadDriver ---------------------------------------------------------

V4l2CameraSource::V4l2CameraSource(std::array<SysCalls, 2> sys, std::array<V4l2Camera::Options, 2> options)
{
    for (std::size_t i = 0; i < 2; ++i)
        m_cameras[i] = std::make_unique<V4l2Camera>(sys[i], options[i]);
}

std::vector<CameraInfo> V4l2CameraSource::cameras() const
{
    std::vector<CameraInfo> info;
    for (std::size_t i = 0; i < 2; ++i)
        info.push_back({cameraAt(i), m_cameras[i]->options().width, m_cameras[i]->options().height});
    return info;
}

Result<CapturedFrame> V4l2CameraSource::capture(Camera camera, int timeout_ms)
{
    V4l2Camera &c = *m_cameras[indexOf(camera)];
    if (!c.isOpen()) {
        if (Status s = c.open(); !s)
            return makeError(s.message());
    }
    if (!c.isStreaming()) {
        if (Status s = c.start(); !s) {
            c.close();
            return makeError(s.message());
        }
    }
    return c.capture(timeout_ms);
}

std::optional<ErrorMessage> LolaHeadDriver::commandHead(const HeadCommand &command)
{
    return m_loop.commandHead(command);
}
HeadState LolaHeadDriver::headState() { return m_loop.headState(); }
std::vector<HeadState> LolaHeadDriver::takeSettled() { return m_loop.takeSettled(); }
bool LolaHeadDriver::positionsAt(double timestamp_s, JointArray &position_rad)
{
    return m_loop.positionsAt(timestamp_s, position_rad);
}

// ---- AgentServer ------------------------------------------------------------------------------

/// One camera's capture thread and the newest frame it delivered.
struct AgentServer::CameraSlot {
    std::thread thread;
    std::mutex mutex;
    std::condition_variable wanted_changed;
    bool wanted = false;                         ///< someone needs frames (a stream, a request)
    std::shared_ptr<const CapturedFrame> latest; ///< newest frame
    std::uint64_t serial = 0;                    ///< counts frames delivered
    std::string error;                           ///< the last capture failure, empty after a frame
};

struct AgentServer::Connection {
    int fd = -1;
    std::string peer;
    FrameDecoder decoder;
    std::deque<Bytes> out; ///< frames waiting to be written
    std::size_t out_offset = 0;
    std::size_t out_bytes = 0;
    struct Pending {
        std::uint32_t request_id;
        double requested_s;
    };
    std::array<std::vector<Pending>, 2> pending;
    struct Stream {
        bool active = false;
        double period_s = 1.0 / 30.0;
        double next_due_s = 0.0;
        std::uint64_t last_serial = 0;
    };
    std::array<Stream, 2> streams;
};

AgentServer::AgentServer(CameraSource &cameras, HeadDriver &head, ConfigFolder *config, Options options)
    : m_cameras(cameras), m_head(head), m_config(config), m_options(std::move(options)),
      m_cameraInfo(cameras.cameras())
{
    if (m_cameraInfo.size() > kMaxCameras)
        m_cameraInfo.resize(kMaxCameras);
    for (auto &s : m_slots)
        s = std::make_unique<CameraSlot>();
}

AgentServer::~AgentServer() { stop(); }

Hello AgentServer::hello() const
{
    Hello h;
    h.robot_id = m_options.robot_id;
    if (h.robot_id.empty()) {
        char name[256] = {};
        if (::gethostname(name, sizeof name - 1) == 0)
            h.robot_id = name;
    }
    h.robot_id = h.robot_id.substr(0, kMaxRobotIdBytes);
    h.capabilities = CapImages | CapStream | CapHead | (m_config ? CapConfigStatus : 0u);
    h.cameras = m_cameraInfo;
    return h;
}

Status AgentServer::start()
{
    if (m_running)
        return makeError("the server runs already");
    sockaddr_in addr{};
    addr.sin_family = AF_INET;
    addr.sin_port = htons(m_options.port);
    if (::inet_pton(AF_INET, m_options.bind_address.c_str(), &addr.sin_addr) != 1)
        return makeError("not an IPv4 address to bind: " + m_options.bind_address);
    m_listen = ::socket(AF_INET, SOCK_STREAM | SOCK_NONBLOCK | SOCK_CLOEXEC, 0);
    if (m_listen < 0)
        return makeError(std::string("socket: ") + std::strerror(errno));
    const int yes = 1;
    ::setsockopt(m_listen, SOL_SOCKET, SO_REUSEADDR, &yes, sizeof yes);
    if (::bind(m_listen, reinterpret_cast<sockaddr *>(&addr), sizeof addr) != 0 ||
        ::listen(m_listen, 4) != 0) {
        const std::string why = std::strerror(errno);
        ::close(m_listen);
        m_listen = -1;
        return makeError("cannot listen on " + m_options.bind_address + ":" +
                         std::to_string(m_options.port) + ": " + why);
    }
    socklen_t length = sizeof addr;
    ::getsockname(m_listen, reinterpret_cast<sockaddr *>(&addr), &length);
    m_port = ntohs(addr.sin_port);
    m_wake = ::eventfd(0, EFD_NONBLOCK | EFD_CLOEXEC);
    if (m_wake < 0) {
        ::close(m_listen);
        m_listen = -1;
        return makeError(std::string("eventfd: ") + std::strerror(errno));
    }
    if (m_config)
        m_config->check(); // the first client already gets the configuration's status
    m_running = true;
    for (std::size_t i = 0; i < m_cameraInfo.size(); ++i) {
        const std::size_t slot = indexOf(m_cameraInfo[i].camera);
        m_slots[slot]->thread = std::thread([this, slot] { captureLoop(slot); });
    }
    m_loop = std::thread([this] { run(); });
    return {};
}

void AgentServer::stop()
{
    if (!m_running.exchange(false))
        return;
    wake(m_wake);
    m_loop.join();
    for (auto &s : m_slots) {
        {
            std::lock_guard lock(s->mutex);
            s->wanted_changed.notify_all();
        }
        if (s->thread.joinable())
            s->thread.join();
    }
    if (m_client)
        closeClient("the agent stops");
    ::close(m_listen);
    ::close(m_wake);
    m_listen = m_wake = -1;
}

void AgentServer::log(const std::string &line) const
{
    if (m_options.log)
        std::fprintf(stderr, "hm-agent: %s\n", line.c_str());
}

void AgentServer::captureLoop(std::size_t index)
{
    CameraSlot &slot = *m_slots[index];
    const Camera camera = cameraAt(index);
    while (m_running) {
        {
            // Frames nobody asked for are not copied out of the driver.
            std::unique_lock lock(slot.mutex);
            slot.wanted_changed.wait_for(lock, std::chrono::milliseconds(100),
                                         [&] { return slot.wanted || !m_running; });
            if (!slot.wanted)
                continue;
        }
        auto frame = m_cameras.capture(camera, kCaptureTimeoutMs);
        std::unique_lock lock(slot.mutex);
        if (!frame) {
            slot.error = frame.message();
            lock.unlock();
            std::this_thread::sleep_for(std::chrono::milliseconds(kCaptureRetryMs));
            continue;
        }
        slot.latest = std::make_shared<const CapturedFrame>(std::move(*frame));
        ++slot.serial;
        slot.error.clear();
        lock.unlock();
        wake(m_wake);
    }
}

void AgentServer::run()
{
    double nextConfigCheck_s = monotonicSeconds() + m_options.config_poll_ms / 1000.0;
    while (m_running) {
        pollfd fds[3] = {};
        fds[0] = {m_listen, POLLIN, 0};
        fds[1] = {m_wake, POLLIN, 0};
        nfds_t count = 2;
        if (m_client) {
            fds[2] = {m_client->fd, short(POLLIN | (m_client->out.empty() ? 0 : POLLOUT)), 0};
            count = 3;
        }
        if (::poll(fds, count, kLoopTickMs) < 0 && errno != EINTR) {
            log(std::string("poll: ") + std::strerror(errno));
            std::this_thread::sleep_for(std::chrono::milliseconds(kLoopTickMs));
        }
        if (!m_running)
            break;
        if (fds[1].revents & POLLIN) {
            std::uint64_t value = 0;
            [[maybe_unused]] const auto read = ::read(m_wake, &value, sizeof value);
        }
        if (fds[0].revents & POLLIN)
            accept();
        if (m_client && count == 3) {
            if (fds[2].revents & (POLLERR | POLLHUP | POLLNVAL) && !(fds[2].revents & POLLIN))
                closeClient("connection lost");
            else {
                if (fds[2].revents & POLLIN)
                    readClient();
                if (m_client && (fds[2].revents & POLLOUT))
                    writeClient();
            }
        }
        const double now_s = monotonicSeconds();
        for (const HeadState &settled : m_head.takeSettled())
            send(settled); // taken with or without a client: a later one must not get old news
        if (m_config && now_s >= nextConfigCheck_s) {
            nextConfigCheck_s = now_s + m_options.config_poll_ms / 1000.0;
            if (m_config->check()) {
                const ConfigStatus &s = m_config->status();
                log("configuration " + (s.error.empty() ? "loaded, generation " + std::to_string(s.generation) +
                                                              ", sha256 " + s.digest
                                                        : "not loaded: " + s.error));
                send(s);
            }
        }
        serveFrames(now_s);
        if (m_client && !m_client->out.empty())
            writeClient(); // a frame just queued need not wait for the next poll
    }
}

void AgentServer::accept()
{
    for (;;) {
        sockaddr_in addr{};
        socklen_t length = sizeof addr;
        const int fd = ::accept4(m_listen, reinterpret_cast<sockaddr *>(&addr), &length,
                                 SOCK_NONBLOCK | SOCK_CLOEXEC);
        if (fd < 0)
            return;
        const std::string peer = peerName(addr);
        if (m_client) {
            ++m_refused;
            log("refusing " + peer + ": " + m_client->peer + " is connected");
            const Bytes busy = encodeMessageBytes(ErrorMessage{
                ErrorMessage::Busy, 0, "the robot serves another client (" + m_client->peer + ")"});
            [[maybe_unused]] const auto sent = ::send(fd, busy.data(), busy.size(), MSG_NOSIGNAL | MSG_DONTWAIT);
            ::close(fd);
            continue;
        }
        const int yes = 1;
        ::setsockopt(fd, IPPROTO_TCP, TCP_NODELAY, &yes, sizeof yes);
        // A client that vanished (a robot carried out of Wi-Fi range) frees the place in ~11 s.
        const int idle_s = 5, interval_s = 2, probes = 3, user_timeout_ms = 10000;
        ::setsockopt(fd, SOL_SOCKET, SO_KEEPALIVE, &yes, sizeof yes);
        ::setsockopt(fd, IPPROTO_TCP, TCP_KEEPIDLE, &idle_s, sizeof idle_s);
        ::setsockopt(fd, IPPROTO_TCP, TCP_KEEPINTVL, &interval_s, sizeof interval_s);
        ::setsockopt(fd, IPPROTO_TCP, TCP_KEEPCNT, &probes, sizeof probes);
        ::setsockopt(fd, IPPROTO_TCP, TCP_USER_TIMEOUT, &user_timeout_ms, sizeof user_timeout_ms);
        m_client = std::make_unique<Connection>();
        m_client->fd = fd;
        m_client->peer = peer;
        ++m_accepted;
        log("connection from " + peer);
        send(hello());
        if (m_config)
            send(m_config->status());
    }
}

void AgentServer::readClient()
{
    std::uint8_t buffer[kReadChunk];
    const ssize_t n = ::recv(m_client->fd, buffer, sizeof buffer, 0);
    if (n == 0) {
        closeClient("peer disconnected");
        return;
    }
    if (n < 0) {
        if (errno != EAGAIN && errno != EWOULDBLOCK && errno != EINTR)
            closeClient(std::string("read: ") + std::strerror(errno));
        return;
    }
    m_client->decoder.feed(buffer, std::size_t(n));
    while (m_client) {
        auto frame = m_client->decoder.next();
        if (!frame)
            break;
        auto message = decodeMessage(*frame);
        if (!message) {
            closeClient(message.message());
            return;
        }
        handle(*message);
    }
    if (m_client && m_client->decoder.failed())
        closeClient(m_client->decoder.error());
}

void AgentServer::writeClient()
{
    Connection &c = *m_client;
    while (!c.out.empty()) {
        const Bytes &front = c.out.front();
        const ssize_t n = ::send(c.fd, front.data() + c.out_offset, front.size() - c.out_offset,
                                 MSG_NOSIGNAL | MSG_DONTWAIT);
        if (n < 0) {
            if (errno != EAGAIN && errno != EWOULDBLOCK && errno != EINTR)
                closeClient(std::string("write: ") + std::strerror(errno));
            return;
        }
        c.out_offset += std::size_t(n);
        c.out_bytes -= std::size_t(n);
        if (c.out_offset == front.size()) {
            c.out.pop_front();
            c.out_offset = 0;
        }
    }
}

void AgentServer::send(const Message &message)
{
    if (!m_client)
        return;
    Bytes bytes = encodeMessageBytes(message);
    m_client->out_bytes += bytes.size();
    m_client->out.push_back(std::move(bytes));
}

void AgentServer::closeClient(const std::string &reason)
{
    if (!m_client)
        return;
    log("closing connection from " + m_client->peer + ": " + reason);
    ::close(m_client->fd);
    m_client.reset();
    // Nobody needs frames now; the head keeps its target and the robot keeps standing.
    for (auto &s : m_slots) {
        std::lock_guard lock(s->mutex);
        s->wanted = false;
    }
}

void AgentServer::handle(const Message &m)
{
    auto served = [this](Camera camera) {
        return std::any_of(m_cameraInfo.begin(), m_cameraInfo.end(),
                           [camera](const CameraInfo &i) { return i.camera == camera; });
    };
    if (auto *req = std::get_if<ImageRequest>(&m)) {
        if (req->format != ImageFormat::Yuyv)
            send(ErrorMessage{ErrorMessage::Unsupported, req->request_id, "this robot sends YUYV only"});
        else if (!served(req->camera))
            send(ErrorMessage{ErrorMessage::Unsupported, req->request_id,
                              std::string("no ") + nameOf(req->camera) + " camera"});
        else if (m_client->out_bytes > m_options.max_queued_bytes ||
                 m_client->pending[indexOf(req->camera)].size() >= kMaxPendingRequests)
            send(ErrorMessage{ErrorMessage::Busy, req->request_id, "too many image requests waiting"});
        else
            m_client->pending[indexOf(req->camera)].push_back({req->request_id, monotonicSeconds()});
    } else if (auto *start = std::get_if<StreamStart>(&m)) {
        if (start->format != ImageFormat::Yuyv || !served(start->camera)) {
            send(ErrorMessage{ErrorMessage::Unsupported, 0,
                              start->format != ImageFormat::Yuyv ? "this robot streams YUYV only"
                                                                 : std::string("no ") + nameOf(start->camera) + " camera"});
            return;
        }
        auto &s = m_client->streams[indexOf(start->camera)];
        s.active = true;
        s.period_s = 1.0 / start->rate_hz; // the codec bounds the rate to [0.1, 60]
        s.next_due_s = monotonicSeconds(); // the first frame now, not one period later
    } else if (auto *stop = std::get_if<StreamStop>(&m)) {
        m_client->streams[indexOf(stop->camera)].active = false;
    } else if (auto *cmd = std::get_if<HeadCommand>(&m)) {
        if (cmd->command_id == 0) // 0 is HeadState's "no command yet": refused, the head left alone
            send(ErrorMessage{ErrorMessage::BadRequest, 0, "a head command needs a command_id other than 0"});
        else if (auto error = m_head.commandHead(*cmd))
            send(*error);
    } else if (std::holds_alternative<HeadStateRequest>(m)) {
        send(m_head.headState());
    } else if (std::holds_alternative<ConfigStatusRequest>(m)) {
        if (m_config)
            send(m_config->status());
        else
            send(ErrorMessage{ErrorMessage::Unsupported, 0, "this robot runs without a configuration directory"});
    } else if (auto *place = std::get_if<PlaceRobot>(&m)) {
        send(ErrorMessage{ErrorMessage::Unsupported, place->request_id,
                          "a real robot is put down by a person, not over the link"});
    } else {
        // Hello, Image, HeadState, ConfigStatus and Error only travel robot -> client.
        closeClient(std::string("unexpected ") + toString(typeOf(m)) + " message from a client");
    }
}

std::optional<Image> AgentServer::makeImage(const CapturedFrame &frame, Camera camera, std::uint32_t request_id)
{
    JointArray joints{};
    if (!m_head.positionsAt(frame.timestamp_s, joints))
        return std::nullopt;
    Image image;
    image.request_id = request_id;
    image.sequence = ++m_sequence[indexOf(camera)];
    image.camera = camera;
    image.format = ImageFormat::Yuyv;
    image.width = frame.width;
    image.height = frame.height;
    image.timestamp_s = frame.timestamp_s;
    image.head_yaw_rad = joints[HeadYaw];
    image.head_pitch_rad = joints[HeadPitch];
    image.camera_height_mm = cameraHeightMm(m_options.links, camera, joints);
    image.data = frame.yuyv;
    return image;
}

void AgentServer::serveFrames(double now_s)
{
    for (std::size_t i = 0; i < m_slots.size(); ++i) {
        CameraSlot &slot = *m_slots[i];
        const Camera camera = cameraAt(i);
        std::shared_ptr<const CapturedFrame> latest;
        std::uint64_t serial = 0;
        std::string error;
        const bool wanted = m_client && (m_client->streams[i].active || !m_client->pending[i].empty());
        {
            std::lock_guard lock(slot.mutex);
            if (slot.wanted != wanted) {
                slot.wanted = wanted;
                slot.wanted_changed.notify_all();
            }
            latest = slot.latest;
            serial = slot.serial;
            error = slot.error;
        }
        if (!m_client)
            continue;
        // Requests: the first frame taken after the request arrived (never an older picture).
        auto &pending = m_client->pending[i];
        for (auto it = pending.begin(); it != pending.end();) {
            if (latest && latest->timestamp_s >= it->requested_s) {
                if (auto image = makeImage(*latest, camera, it->request_id))
                    send(*image);
                else
                    send(ErrorMessage{ErrorMessage::Busy, it->request_id, "no joint readings from LoLA yet"});
                it = pending.erase(it);
            } else if (now_s - it->requested_s > m_options.image_timeout_ms / 1000.0) {
                send(ErrorMessage{ErrorMessage::Internal, it->request_id,
                                  std::string("no frame from the ") + nameOf(camera) + " camera" +
                                      (error.empty() ? std::string() : ": " + error)});
                it = pending.erase(it);
            } else {
                ++it;
            }
        }
        auto &s = m_client->streams[i];
        if (!s.active || now_s < s.next_due_s || !latest || serial == s.last_serial)
            continue;
        // Keep the rate without bursts after a stall: a stream that fell behind starts afresh.
        s.next_due_s = now_s - s.next_due_s > s.period_s ? now_s + s.period_s : s.next_due_s + s.period_s;
        s.last_serial = serial;
        if (m_client->out_bytes > m_options.max_queued_bytes) {
            ++m_dropped; // the peer is behind: skip this frame rather than queue without bound
            continue;
        }
        if (auto image = makeImage(*latest, camera, 0))
            send(*image);
    }
}

} // namespace hm::agent
