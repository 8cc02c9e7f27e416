// AgentServer in-process with a fake camera source and head driver, spoken to over a real TCP
// socket with the agent's own codec: Hello, images with the readings and camera height at the
// frame's time, streams at their rate, head commands and errors, ConfigStatus, one client at a
// time, and damaged input closing the connection.
#include "hm/agent/agent_server.h"
#include "hm/agent/lola_client.h"

#include <gtest/gtest.h>

#include <chrono>
#include <cstdlib>
#include <fstream>
#include <cmath>
#include <mutex>
#include <thread>

#include <arpa/inet.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

using namespace hm::agent;

namespace {

/// Frames at 50 Hz whose first luma byte is the frame's serial; timestamps now.
class FakeCameras : public CameraSource
{
public:
    std::vector<CameraInfo> cameras() const override { return {{Camera::Top, 64, 48}, {Camera::Bottom, 32, 24}}; }
    hm::Result<CapturedFrame> capture(Camera camera, int) override
    {
        std::this_thread::sleep_for(std::chrono::milliseconds(20));
        CapturedFrame f;
        f.width = camera == Camera::Top ? 64 : 32;
        f.height = camera == Camera::Top ? 48 : 24;
        f.timestamp_s = monotonicSeconds();
        f.sequence = ++serial[camera == Camera::Top ? 0 : 1];
        f.yuyv.assign(std::size_t(f.width * f.height * 2), 128);
        f.yuyv[0] = std::uint8_t(f.sequence);
        return f;
    }
    std::uint32_t serial[2] = {0, 0};
};

/// Head pitch = the time (s) mod 1, so a frame's reading tells which moment it was taken at.
class FakeHead : public HeadDriver
{
public:
    std::optional<ErrorMessage> commandHead(const HeadCommand &c) override
    {
        std::lock_guard lock(mutex);
        if (std::abs(c.pitch_rad) > 0.5)
            return ErrorMessage{ErrorMessage::OutOfRange, c.command_id, "out of range"};
        last = c;
        settled.push_back({c.command_id, true, c.yaw_rad, c.pitch_rad, c.yaw_rad, c.pitch_rad, monotonicSeconds()});
        return std::nullopt;
    }
    HeadState headState() override
    {
        std::lock_guard lock(mutex);
        return {last.command_id, true, last.yaw_rad, last.pitch_rad, last.yaw_rad, last.pitch_rad, monotonicSeconds()};
    }
    std::vector<HeadState> takeSettled() override
    {
        std::lock_guard lock(mutex);
        return std::exchange(settled, {});
    }
    bool positionsAt(double t, JointArray &q) override
    {
        q = JointArray{};
        q[HeadYaw] = 0.25;
        q[HeadPitch] = std::fmod(t, 1.0);
        return true;
    }
    std::mutex mutex;
    HeadCommand last;
    std::vector<HeadState> settled;
};

/// A blocking client with bounded waits.
class Client
{
public:
    explicit Client(std::uint16_t port)
    {
        fd = ::socket(AF_INET, SOCK_STREAM | SOCK_CLOEXEC, 0);
        sockaddr_in addr{};
        addr.sin_family = AF_INET;
        addr.sin_port = htons(port);
        addr.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
        connected = ::connect(fd, reinterpret_cast<sockaddr *>(&addr), sizeof addr) == 0;
    }
    ~Client() { ::close(fd); }
    void send(const Message &m)
    {
        const Bytes b = encodeMessageBytes(m);
        ASSERT_EQ(::send(fd, b.data(), b.size(), MSG_NOSIGNAL), ssize_t(b.size()));
    }
    void sendRaw(const Bytes &b) { ASSERT_EQ(::send(fd, b.data(), b.size(), MSG_NOSIGNAL), ssize_t(b.size())); }
    /// The next message, or none after timeout_ms (or when the server closed: closed is set).
    std::optional<Message> next(int timeout_ms = 2000)
    {
        const auto deadline = std::chrono::steady_clock::now() + std::chrono::milliseconds(timeout_ms);
        for (;;) {
            if (auto f = decoder.next()) {
                auto m = decodeMessage(*f);
                EXPECT_TRUE(m) << m.message();
                if (!m)
                    return std::nullopt;
                return *m;
            }
            const int left = int(std::chrono::duration_cast<std::chrono::milliseconds>(
                                     deadline - std::chrono::steady_clock::now()).count());
            if (left <= 0)
                return std::nullopt;
            pollfd p{fd, POLLIN, 0};
            if (::poll(&p, 1, left) <= 0)
                continue;
            std::uint8_t buffer[65536];
            const ssize_t n = ::recv(fd, buffer, sizeof buffer, 0);
            if (n <= 0) {
                closed = true;
                return std::nullopt;
            }
            decoder.feed(buffer, std::size_t(n));
        }
    }
    template <typename T>
    std::optional<T> nextOf(int timeout_ms = 2000)
    {
        const auto deadline = std::chrono::steady_clock::now() + std::chrono::milliseconds(timeout_ms);
        while (std::chrono::steady_clock::now() < deadline) {
            auto m = next(50);
            if (m && std::holds_alternative<T>(*m))
                return std::get<T>(*m);
            if (closed)
                break;
        }
        return std::nullopt;
    }
    int fd = -1;
    bool connected = false;
    bool closed = false;
    FrameDecoder decoder;
};

struct Fixture {
    FakeCameras cameras;
    FakeHead head;
    AgentServer server;
    explicit Fixture(ConfigFolder *config = nullptr, AgentServer::Options o = options())
        : server(cameras, head, config, o)
    {
        const auto started = server.start();
        EXPECT_TRUE(started) << started.message();
    }
    static AgentServer::Options options()
    {
        AgentServer::Options o;
        o.port = 0;
        o.robot_id = "nao-test";
        o.log = false;
        return o;
    }
};

} // namespace

TEST(AgentServer, HelloNamesTheRobotItsCapabilitiesAndCameras)
{
    Fixture f;
    Client c(f.server.port());
    ASSERT_TRUE(c.connected);
    auto hello = c.nextOf<Hello>();
    ASSERT_TRUE(hello);
    EXPECT_EQ(hello->robot_id, "nao-test");
    EXPECT_EQ(hello->capabilities, std::uint32_t(CapImages | CapStream | CapHead));
    ASSERT_EQ(hello->cameras.size(), 2u);
    EXPECT_EQ(hello->cameras[0].width, 64);
    EXPECT_EQ(hello->cameras[1].camera, Camera::Bottom);
    c.send(ConfigStatusRequest{});
    auto error = c.nextOf<ErrorMessage>();
    ASSERT_TRUE(error);
    EXPECT_EQ(error->code, ErrorMessage::Unsupported);
    c.send(PlaceRobot{9, 0, 0, 0});
    error = c.nextOf<ErrorMessage>();
    ASSERT_TRUE(error);
    EXPECT_EQ(error->request_id, 9u);
}

TEST(AgentServer, AnImageIsAFreshFrameWithTheReadingsAndCameraHeightOfItsMoment)
{
    Fixture f;
    Client c(f.server.port());
    ASSERT_TRUE(c.nextOf<Hello>());
    const double asked_s = monotonicSeconds();
    c.send(ImageRequest{77, Camera::Bottom, ImageFormat::Yuyv});
    auto image = c.nextOf<Image>();
    ASSERT_TRUE(image);
    EXPECT_EQ(image->request_id, 77u);
    EXPECT_EQ(image->camera, Camera::Bottom);
    EXPECT_EQ(image->width, 32);
    EXPECT_EQ(image->data.size(), 32u * 24u * 2u);
    EXPECT_GE(image->timestamp_s, asked_s);
    EXPECT_DOUBLE_EQ(image->head_yaw_rad, 0.25);
    EXPECT_NEAR(image->head_pitch_rad, std::fmod(image->timestamp_s, 1.0), 1e-9);
    JointArray q{};
    q[HeadYaw] = image->head_yaw_rad;
    q[HeadPitch] = image->head_pitch_rad;
    EXPECT_NEAR(image->camera_height_mm, cameraHeightMm(NaoLinks{}, Camera::Bottom, q), 1e-9);
    c.send(ImageRequest{78, Camera::Top, ImageFormat::Jpeg});
    auto error = c.nextOf<ErrorMessage>();
    ASSERT_TRUE(error);
    EXPECT_EQ(error->code, ErrorMessage::Unsupported);
    EXPECT_EQ(error->request_id, 78u);
}

TEST(AgentServer, StreamsKeepTheirRateUntilStopped)
{
    Fixture f;
    Client c(f.server.port());
    ASSERT_TRUE(c.nextOf<Hello>());
    c.send(StreamStart{Camera::Top, ImageFormat::Yuyv, 10.0});
    c.send(StreamStart{Camera::Bottom, ImageFormat::Yuyv, 20.0});
    int top = 0, bottom = 0;
    double lastTop_s = 0.0;
    std::uint32_t lastSequence = 0;
    const auto until = std::chrono::steady_clock::now() + std::chrono::milliseconds(1000);
    while (std::chrono::steady_clock::now() < until) {
        auto m = c.next(100);
        if (!m || !std::holds_alternative<Image>(*m))
            continue;
        const Image &i = std::get<Image>(*m);
        EXPECT_EQ(i.request_id, 0u);
        if (i.camera == Camera::Top) {
            ++top;
            EXPECT_GT(i.timestamp_s, lastTop_s);
            EXPECT_GT(i.sequence, lastSequence);
            lastTop_s = i.timestamp_s;
            lastSequence = i.sequence;
        } else {
            ++bottom;
        }
    }
    EXPECT_GE(top, 8);
    EXPECT_LE(top, 12);
    EXPECT_GE(bottom, 16);
    EXPECT_LE(bottom, 22);
    c.send(StreamStop{Camera::Top});
    c.send(StreamStop{Camera::Bottom});
    while (c.next(150)) {
    }
    EXPECT_FALSE(c.nextOf<Image>(300)) << "no frame after StreamStop";
}

TEST(AgentServer, HeadCommandsSettleOrAreRefusedAsTheSimulatorDoes)
{
    Fixture f;
    Client c(f.server.port());
    ASSERT_TRUE(c.nextOf<Hello>());
    c.send(HeadCommand{5, 0.1, 0.2, 0.0});
    auto settled = c.nextOf<HeadState>();
    ASSERT_TRUE(settled);
    EXPECT_EQ(settled->command_id, 5u);
    EXPECT_TRUE(settled->settled);
    EXPECT_DOUBLE_EQ(settled->target_pitch_rad, 0.2);
    c.send(HeadCommand{6, 0.0, 0.9, 0.0});
    auto error = c.nextOf<ErrorMessage>();
    ASSERT_TRUE(error);
    EXPECT_EQ(error->code, ErrorMessage::OutOfRange);
    EXPECT_EQ(error->request_id, 6u);
    c.send(HeadStateRequest{});
    auto state = c.nextOf<HeadState>();
    ASSERT_TRUE(state);
    EXPECT_EQ(state->command_id, 5u);
}

TEST(AgentServer, ASecondClientIsRefusedPolitelyAndTheFirstKeepsItsPlace)
{
    Fixture f;
    Client first(f.server.port());
    ASSERT_TRUE(first.nextOf<Hello>());
    Client second(f.server.port());
    auto busy = second.nextOf<ErrorMessage>();
    ASSERT_TRUE(busy);
    EXPECT_EQ(busy->code, ErrorMessage::Busy);
    second.next(500);
    EXPECT_TRUE(second.closed);
    first.send(HeadStateRequest{});
    EXPECT_TRUE(first.nextOf<HeadState>());
    EXPECT_EQ(f.server.connectionsRefused(), 1u);
    // Once the first leaves, the next one gets in.
    ::shutdown(first.fd, SHUT_RDWR);
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
    Client third(f.server.port());
    EXPECT_TRUE(third.nextOf<Hello>());
}

TEST(AgentServer, DamagedInputOrARobotOnlyMessageClosesTheConnection)
{
    Fixture f;
    {
        Client c(f.server.port());
        ASSERT_TRUE(c.nextOf<Hello>());
        Bytes b = encodeMessageBytes(HeadStateRequest{});
        b[0] = 'X'; // bad magic
        c.sendRaw(b);
        c.next(1000);
        EXPECT_TRUE(c.closed);
    }
    {
        Client c(f.server.port());
        ASSERT_TRUE(c.nextOf<Hello>());
        // A header announcing more than the 4 MiB limit: refused before any payload is buffered.
        Frame frame{std::uint16_t(MessageType::ImageRequest), Bytes(6, 0)};
        Bytes b = encodeFrame(frame);
        b[8] = 0xff, b[9] = 0xff, b[10] = 0xff, b[11] = 0x7f;
        c.sendRaw(Bytes(b.begin(), b.begin() + kHeaderSize));
        c.next(1000);
        EXPECT_TRUE(c.closed);
    }
    {
        Client c(f.server.port());
        ASSERT_TRUE(c.nextOf<Hello>());
        c.send(HeadState{});
        c.next(1000);
        EXPECT_TRUE(c.closed);
    }
    Client c(f.server.port());
    EXPECT_TRUE(c.nextOf<Hello>()) << "the server goes on";
}

TEST(AgentServer, ConfigStatusAfterHelloOnRequestAndOnEveryReload)
{
    char name[] = "/tmp/hm-agent-server-XXXXXX";
    const std::string dir = ::mkdtemp(name);
    ConfigFolder config({dir, "config.xml", {}});
    auto o = Fixture::options();
    o.config_poll_ms = 50;
    Fixture f(&config, o);
    Client c(f.server.port());
    auto hello = c.nextOf<Hello>();
    ASSERT_TRUE(hello);
    EXPECT_TRUE(hello->capabilities & CapConfigStatus);
    auto status = c.nextOf<ConfigStatus>();
    ASSERT_TRUE(status);
    EXPECT_FALSE(status->loaded);
    {
        std::ofstream(dir + "/config.xml.part") << "<hmanager-config version=\"4\" robot=\"nao-9\"/>\n";
        std::rename((dir + "/config.xml.part").c_str(), (dir + "/config.xml").c_str());
    }
    status = c.nextOf<ConfigStatus>();
    ASSERT_TRUE(status);
    ASSERT_TRUE(status->loaded) << status->error;
    EXPECT_EQ(status->generation, 1u);
    EXPECT_EQ(status->robot_id, "nao-9");
    EXPECT_EQ(status->digest.size(), 64u);
    c.send(ConfigStatusRequest{});
    auto again = c.nextOf<ConfigStatus>();
    ASSERT_TRUE(again);
    EXPECT_EQ(again->digest, status->digest);
    [[maybe_unused]] int rc = std::system(("rm -rf '" + dir + "'").c_str());
}

TEST(AgentServer, RequestsBeyondTheBoundsAreRefusedWithTheirIds)
{
    Fixture f;
    Client c(f.server.port());
    ASSERT_TRUE(c.nextOf<Hello>());
    c.send(HeadCommand{0, 0.0, 0.1, 0.0});
    auto error = c.nextOf<ErrorMessage>();
    ASSERT_TRUE(error);
    EXPECT_EQ(error->code, ErrorMessage::BadRequest);
    EXPECT_EQ(f.head.last.command_id, 0u) << "the head is left alone";
    // More than 8 requests of one camera waiting: the rest are refused as busy.
    for (std::uint32_t id = 1; id <= 12; ++id)
        c.send(ImageRequest{id, Camera::Top, ImageFormat::Yuyv});
    int images = 0, busy = 0;
    const auto until = std::chrono::steady_clock::now() + std::chrono::milliseconds(2000);
    while (images + busy < 12 && std::chrono::steady_clock::now() < until) {
        auto m = c.next(100);
        if (m && std::holds_alternative<Image>(*m))
            ++images;
        else if (m && std::holds_alternative<ErrorMessage>(*m)) {
            EXPECT_EQ(std::get<ErrorMessage>(*m).code, ErrorMessage::Busy);
            ++busy;
        }
    }
    EXPECT_EQ(images + busy, 12);
    EXPECT_GE(images, 8);
}
