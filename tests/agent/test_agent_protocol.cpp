// The agent's Qt-free protocol codec against hm::net's (the reference): the same message encodes
// to the same bytes on both sides, each decodes what the other encodes, and both refuse the same
// damaged payloads and frames.
#include "hm/agent/protocol.h"
#include "hm/net/frame_codec.h"
#include "hm/net/messages.h"

#include <gtest/gtest.h>

#include <random>
#include <string>

namespace a = hm::agent;
namespace n = hm::net;

namespace {

QByteArray toQt(const a::Bytes &b) { return QByteArray(reinterpret_cast<const char *>(b.data()), int(b.size())); }
a::Bytes toAgent(const QByteArray &b) { return a::Bytes(b.begin(), b.end()); }

// 70 bytes whose cut at 64 falls inside a two-byte character: both encoders must cut before it.
const std::string kLongId = std::string(63, 'r') + "\xC3\xA9" + "12345";

a::Image agentImage()
{
    a::Image im;
    im.request_id = 7;
    im.sequence = 42;
    im.camera = a::Camera::Bottom;
    im.width = 8;
    im.height = 4;
    im.timestamp_s = 1234.5;
    im.head_yaw_rad = 0.25;
    im.head_pitch_rad = -0.125;
    im.camera_height_mm = 471.5;
    im.data = a::Bytes(8 * 4 * 2, 0x5a);
    return im;
}

n::Image qtImage()
{
    n::Image im;
    im.request_id = 7;
    im.sequence = 42;
    im.camera = hm::CameraId::Bottom;
    im.width = 8;
    im.height = 4;
    im.timestamp_s = 1234.5;
    im.head = {0.25, -0.125};
    im.camera_height_mm = 471.5;
    im.data = QByteArray(8 * 4 * 2, '\x5a');
    return im;
}

// The same messages, one of every type, on both sides.
std::vector<a::Message> agentMessages()
{
    a::Image jpeg = agentImage();
    return {a::Hello{kLongId, a::CapImages | a::CapHead, {{a::Camera::Top, 1280, 960}, {a::Camera::Bottom, 640, 480}}},
            a::ImageRequest{9, a::Camera::Top, a::ImageFormat::Jpeg},
            a::StreamStart{a::Camera::Bottom, a::ImageFormat::Yuyv, 30.0},
            a::StreamStop{a::Camera::Bottom},
            agentImage(),
            a::HeadCommand{3, 0.5, 0.2, 1.5},
            a::HeadStateRequest{},
            a::HeadState{3, true, 0.49, 0.21, 0.5, 0.2, 99.0},
            a::ConfigStatusRequest{},
            a::ConfigStatus{true, std::string(64, 'a'), "nao-21", 4, "x.xml:3: bad"},
            a::ErrorMessage{a::ErrorMessage::OutOfRange, 3, "pitch out of range"},
            a::PlaceRobot{12, -1340.0, 40.0, 2.356}};
}

std::vector<n::Message> qtMessages()
{
    return {n::Hello{QString::fromStdString(kLongId), n::CapImages | n::CapHead,
                     {{hm::CameraId::Top, 1280, 960}, {hm::CameraId::Bottom, 640, 480}}},
            n::ImageRequest{9, hm::CameraId::Top, n::ImageFormat::Jpeg},
            n::StreamStart{hm::CameraId::Bottom, n::ImageFormat::Yuyv, 30.0},
            n::StreamStop{hm::CameraId::Bottom},
            qtImage(),
            n::HeadCommand{3, {0.5, 0.2}, 1.5},
            n::HeadStateRequest{},
            n::HeadState{3, true, {0.49, 0.21}, {0.5, 0.2}, 99.0},
            n::ConfigStatusRequest{},
            n::ConfigStatus{true, QString(64, QLatin1Char('a')), QStringLiteral("nao-21"), 4, QStringLiteral("x.xml:3: bad")},
            n::ErrorMessage{n::ErrorMessage::OutOfRange, 3, QStringLiteral("pitch out of range")},
            n::PlaceRobot{12, -1340.0, 40.0, 2.356}};
}

std::optional<n::Frame> qtFrame(const a::Bytes &bytes, std::string *error = nullptr)
{
    n::FrameDecoder d;
    d.feed(toQt(bytes));
    auto f = d.next();
    if (error)
        *error = d.error().toStdString();
    return f;
}

std::optional<a::Frame> agentFrame(const QByteArray &bytes, std::string *error = nullptr)
{
    a::FrameDecoder d;
    const a::Bytes b = toAgent(bytes);
    d.feed(b);
    auto f = d.next();
    if (error)
        *error = d.error();
    return f;
}

} // namespace

TEST(AgentProtocol, EveryMessageEncodesToTheSameBytesAsTheDesktopCodec)
{
    const auto am = agentMessages();
    const auto qm = qtMessages();
    ASSERT_EQ(am.size(), std::variant_size_v<a::Message>);
    ASSERT_EQ(qm.size(), am.size());
    for (std::size_t i = 0; i < am.size(); ++i) {
        EXPECT_EQ(int(a::typeOf(am[i])), int(n::typeOf(qm[i])));
        EXPECT_EQ(toQt(a::encodeMessageBytes(am[i])), n::encodeMessageBytes(qm[i])) << a::toString(a::typeOf(am[i]));
        EXPECT_EQ(a::encodeMessageBytes(am[i]), a::encodeFrame(a::encodeMessage(am[i])));
    }
}

TEST(AgentProtocol, DesktopDecodesWhatTheAgentEncodes)
{
    for (const a::Message &m : agentMessages()) {
        const a::Bytes bytes = a::encodeMessageBytes(m);
        std::string why;
        auto frame = qtFrame(bytes, &why);
        ASSERT_TRUE(frame) << why;
        auto decoded = n::decodeMessage(*frame);
        ASSERT_TRUE(decoded.ok()) << decoded.message();
        EXPECT_EQ(n::encodeMessageBytes(*decoded), toQt(bytes)) << a::toString(a::typeOf(m));
    }
}

TEST(AgentProtocol, AgentDecodesWhatTheDesktopEncodes)
{
    for (const n::Message &m : qtMessages()) {
        const QByteArray bytes = n::encodeMessageBytes(m);
        std::string why;
        auto frame = agentFrame(bytes, &why);
        ASSERT_TRUE(frame) << why;
        auto decoded = a::decodeMessage(*frame);
        ASSERT_TRUE(decoded.ok()) << decoded.message();
        EXPECT_EQ(toQt(a::encodeMessageBytes(*decoded)), bytes) << n::toString(n::typeOf(m)).toStdString();
    }
}

TEST(AgentProtocol, BothRefuseTheSameDamagedPayloads)
{
    // Every truncation, one extra byte, and many random byte changes of every message: the two
    // decoders agree on accept or refuse, and an accepted payload re-encodes to itself.
    std::mt19937 rng(29);
    int refused = 0, accepted = 0;
    for (const a::Message &m : agentMessages()) {
        const a::Frame good = a::encodeMessage(m);
        std::vector<a::Bytes> variants;
        for (std::size_t cut = 0; cut < good.payload.size(); ++cut)
            variants.emplace_back(good.payload.begin(), good.payload.begin() + std::ptrdiff_t(cut));
        variants.push_back(good.payload);
        variants.back().push_back(0);
        for (int k = 0; k < 300 && !good.payload.empty(); ++k) {
            a::Bytes v = good.payload;
            const int changes = 1 + int(rng() % 3);
            for (int c = 0; c < changes; ++c)
                v[rng() % v.size()] = std::uint8_t(rng());
            variants.push_back(v);
        }
        for (const a::Bytes &payload : variants) {
            const auto agent = a::decodeMessage(a::Frame{good.type, payload});
            const auto qt = n::decodeMessage(n::Frame{good.type, toQt(payload)});
            ASSERT_EQ(agent.ok(), qt.ok()) << a::toString(a::typeOf(m)) << ": agent '"
                                           << (agent.ok() ? "" : agent.message()) << "' desktop '"
                                           << (qt.ok() ? "" : qt.message()) << "'";
            if (!agent.ok()) {
                ++refused;
                continue;
            }
            ++accepted;
            EXPECT_EQ(a::encodeMessage(*agent).payload, payload);
        }
    }
    EXPECT_GT(refused, 100);
    EXPECT_GT(accepted, 10);
}

TEST(AgentProtocol, UnknownTypesAndNonFiniteNumbersAreRefusedByBoth)
{
    for (std::uint16_t type : {std::uint16_t(0), std::uint16_t(13), std::uint16_t(0xffff)}) {
        EXPECT_FALSE(a::decodeMessage(a::Frame{type, {}}).ok());
        EXPECT_FALSE(n::decodeMessage(n::Frame{type, {}}).ok());
    }
    a::Frame nan = a::encodeMessage(a::HeadCommand{1, 0.0, 0.0, 0.0});
    for (int i = 0; i < 8; ++i)
        nan.payload[4 + std::size_t(i)] = i == 7 ? 0x7f : (i == 6 ? 0xf8 : 0);
    EXPECT_FALSE(a::decodeMessage(nan).ok());
    EXPECT_FALSE(n::decodeMessage(n::Frame{nan.type, toQt(nan.payload)}).ok());
}

TEST(AgentProtocol, FramesAreCheckedLikeTheDesktopDoes)
{
    const a::Bytes good = a::encodeMessageBytes(a::HeadCommand{5, 0.1, 0.2, 0.0});
    struct Case {
        const char *name;
        std::size_t offset;
        std::uint8_t value;
    };
    const Case cases[] = {{"magic", 0, 'X'}, {"version", 4, 2}, {"length", 11, 0x7f}, {"checksum", 12, 0}, {"payload", 20, 0x55}};
    for (const Case &c : cases) {
        a::Bytes bad = good;
        bad[c.offset] ^= c.value == 0 ? 0xff : c.value;
        std::string agentWhy, qtWhy;
        a::FrameDecoder ad;
        ad.feed(bad);
        EXPECT_FALSE(ad.next()) << c.name;
        EXPECT_TRUE(ad.failed()) << c.name;
        EXPECT_FALSE(qtFrame(bad, &qtWhy)) << c.name;
        EXPECT_FALSE(qtWhy.empty()) << c.name;
    }
    // An oversized length is refused from the header alone, before any payload arrived.
    a::Bytes header(good.begin(), good.begin() + 16);
    header[8] = 0x01;
    header[9] = 0x00;
    header[10] = 0x40;
    header[11] = 0x00; // 4 MiB + 1
    a::FrameDecoder ad;
    ad.feed(header);
    EXPECT_TRUE(ad.failed());
    EXPECT_NE(ad.error().find("exceeds"), std::string::npos);
    EXPECT_FALSE(qtFrame(header));
}

TEST(AgentProtocol, StreamDecoderReassemblesFramesFedByteByByte)
{
    a::Bytes stream;
    for (const a::Message &m : agentMessages()) {
        const a::Bytes b = a::encodeMessageBytes(m);
        stream.insert(stream.end(), b.begin(), b.end());
    }
    a::FrameDecoder d;
    std::size_t frames = 0;
    for (std::uint8_t byte : stream) {
        d.feed(&byte, 1);
        while (auto f = d.next()) {
            ASSERT_TRUE(a::decodeMessage(*f).ok());
            ++frames;
        }
    }
    EXPECT_FALSE(d.failed()) << d.error();
    EXPECT_EQ(frames, agentMessages().size());
    EXPECT_EQ(d.buffered(), 0u);
}
