// The robot protocol's codec and messages: every message survives a round trip, and any damaged,
// truncated, oversized or random input ends in a decoder error — never a crash, never a frame
// that was not sent.
#include "hm/net/frame_codec.h"
#include "hm/net/messages.h"

#include <gtest/gtest.h>

#include <string>

#include <random>

using namespace hm::net;

namespace {

Image sampleImage()
{
    Image im;
    im.request_id = 7;
    im.sequence = 42;
    im.camera = hm::CameraId::Bottom;
    im.format = ImageFormat::Yuyv;
    im.width = 8;
    im.height = 4;
    im.timestamp_s = 1234.5;
    im.head = {0.25, -0.125};
    im.camera_height_mm = 471.5;
    im.data = QByteArray(8 * 4 * 2, '\x5a');
    return im;
}

std::vector<Message> allMessages()
{
    Hello hello{QStringLiteral("sim-07"), CapImages | CapHead, {{hm::CameraId::Top, 640, 480}, {hm::CameraId::Bottom, 640, 480}}};
    return {hello,
            ImageRequest{9, hm::CameraId::Top, ImageFormat::Jpeg},
            StreamStart{hm::CameraId::Bottom, ImageFormat::Yuyv, 30.0},
            StreamStop{hm::CameraId::Bottom},
            sampleImage(),
            HeadCommand{3, {0.5, 0.2}, 1.5},
            HeadStateRequest{},
            HeadState{3, true, {0.49, 0.21}, {0.5, 0.2}, 99.0},
            ConfigStatusRequest{},
            ConfigStatus{true, QString(64, QLatin1Char('a')), QStringLiteral("nao-21"), 4, QStringLiteral("x.xml:3: bad")},
            ErrorMessage{ErrorMessage::OutOfRange, 3, QStringLiteral("pitch out of range")},
            PlaceRobot{12, -1340.0, 40.0, 2.356}};
}

Message roundTrip(const Message &m)
{
    FrameDecoder d;
    d.feed(encodeMessageBytes(m));
    auto f = d.next();
    EXPECT_TRUE(f.has_value()) << d.error().toStdString();
    auto r = decodeMessage(*f);
    EXPECT_TRUE(r.ok()) << (r.ok() ? "" : r.message());
    return *r;
}

} // namespace

TEST(Protocol, EveryMessageSurvivesARoundTripWithItsFields)
{
    for (const Message &m : allMessages()) {
        const Message back = roundTrip(m);
        EXPECT_EQ(typeOf(back), typeOf(m));
        EXPECT_EQ(encodeMessageBytes(back), encodeMessageBytes(m)) << toString(typeOf(m)).toStdString();
    }
    const auto im = std::get<Image>(roundTrip(sampleImage()));
    EXPECT_EQ(im.camera, hm::CameraId::Bottom);
    EXPECT_EQ(im.width, 8);
    EXPECT_DOUBLE_EQ(im.head.pitch_rad, -0.125);
    EXPECT_DOUBLE_EQ(im.camera_height_mm, 471.5);
    EXPECT_EQ(im.data.size(), 64);
    const auto status = std::get<ConfigStatus>(roundTrip(allMessages()[9]));
    EXPECT_EQ(status.robot_id, QStringLiteral("nao-21"));
    EXPECT_EQ(status.generation, 4u);
}

TEST(Protocol, HeaderLayoutIsTheDocumentedOne)
{
    const QByteArray b = encodeMessageBytes(StreamStop{hm::CameraId::Bottom});
    ASSERT_EQ(b.size(), kHeaderSize + 1);
    EXPECT_EQ(b.left(4), QByteArray("HMRP"));
    EXPECT_EQ(b[4], char(1)); // version 1, little-endian
    EXPECT_EQ(b[5], char(0));
    EXPECT_EQ(b[6], char(MessageType::StreamStop));
    EXPECT_EQ(b[8], char(1)); // payload length 1
    EXPECT_EQ(b[16], char(1)); // camera 1 = bottom
    const char one = 1;
    const std::uint32_t crc = crc32(&one, 1);
    EXPECT_EQ(std::uint8_t(b[12]), crc & 0xff);
    EXPECT_EQ(crc32("123456789", 9), 0xCBF43926u); // the CRC-32/ISO-HDLC check value
}

TEST(Protocol, Crc32EqualsTheBitwiseDefinitionAtEveryLengthAndAlignment)
{
    // The definition, one bit at a time, against the table-sliced implementation.
    auto reference = [](const char *data, std::size_t n) {
        std::uint32_t c = 0xFFFFFFFFu;
        for (std::size_t i = 0; i < n; ++i) {
            c ^= std::uint8_t(data[i]);
            for (int k = 0; k < 8; ++k)
                c = (c & 1u) ? 0xEDB88320u ^ (c >> 1) : c >> 1;
        }
        return c ^ 0xFFFFFFFFu;
    };
    std::string bytes(4099, '\0');
    std::uint32_t x = 12345;
    for (char &b : bytes) {
        x = x * 1664525u + 1013904223u;
        b = char(x >> 24);
    }
    for (std::size_t offset = 0; offset < 8; ++offset)
        for (std::size_t n : {std::size_t(0), std::size_t(1), std::size_t(7), std::size_t(8),
                              std::size_t(9), std::size_t(15), std::size_t(16), std::size_t(63),
                              std::size_t(4000)})
            EXPECT_EQ(crc32(bytes.data() + offset, n), reference(bytes.data() + offset, n))
                << "offset " << offset << " length " << n;
}

TEST(Protocol, FramesSplitAtEveryByteBoundaryReassemble)
{
    const QByteArray stream = encodeMessageBytes(sampleImage()) + encodeMessageBytes(HeadStateRequest{});
    for (int cut = 0; cut <= stream.size(); ++cut) {
        FrameDecoder d;
        d.feed(stream.left(cut));
        int frames = 0;
        while (d.next())
            ++frames;
        d.feed(stream.mid(cut));
        while (d.next())
            ++frames;
        ASSERT_FALSE(d.failed()) << "cut at " << cut;
        ASSERT_EQ(frames, 2) << "cut at " << cut;
    }
}

TEST(Protocol, EveryTruncatedPayloadIsRefusedByTheMessageDecoder)
{
    for (const Message &m : allMessages()) {
        const Frame f = encodeMessage(m);
        for (int n = 0; n < f.payload.size(); ++n) {
            auto r = decodeMessage(Frame{f.type, f.payload.left(n)});
            EXPECT_FALSE(r.ok()) << toString(typeOf(m)).toStdString() << " truncated to " << n;
        }
        auto longer = decodeMessage(Frame{f.type, f.payload + QByteArray(1, '\0')});
        EXPECT_FALSE(longer.ok()) << "trailing byte after " << toString(typeOf(m)).toStdString();
    }
}

TEST(Protocol, OversizedLengthIsRefusedBeforeThePayloadArrives)
{
    QByteArray header = encodeMessageBytes(HeadStateRequest{});
    header[8] = char(0xff);
    header[9] = char(0xff);
    header[10] = char(0xff);
    header[11] = char(0x7f);
    FrameDecoder d;
    d.feed(header);
    EXPECT_FALSE(d.next().has_value());
    ASSERT_TRUE(d.failed());
    EXPECT_NE(d.error().indexOf(QStringLiteral("exceeds")), -1) << d.error().toStdString();
    d.feed(QByteArray(1000, 'x'));
    EXPECT_LE(d.buffered(), kHeaderSize); // nothing more is buffered after the error
}

TEST(Protocol, BadChecksumBadMagicAndBadVersionAreRefused)
{
    QByteArray good = encodeMessageBytes(sampleImage());
    auto refused = [](const QByteArray &b, const char *what) {
        FrameDecoder d;
        d.feed(b);
        EXPECT_FALSE(d.next().has_value()) << what;
        EXPECT_TRUE(d.failed()) << what;
        return d.error().toStdString();
    };
    QByteArray flipped = good;
    flipped[kHeaderSize + 40] = char(flipped[kHeaderSize + 40] ^ 0x01);
    EXPECT_NE(refused(flipped, "payload bit flip").find("checksum"), std::string::npos);
    QByteArray magic = good;
    magic[0] = 'X';
    EXPECT_NE(refused(magic, "magic").find("magic"), std::string::npos);
    QByteArray version = good;
    version[4] = 2;
    EXPECT_NE(refused(version, "version").find("version"), std::string::npos);
}

TEST(Protocol, InvalidFieldValuesAreRefusedWithTheFieldNamed)
{
    Image wrongSize = sampleImage();
    wrongSize.data.chop(2);
    auto r = decodeMessage(encodeMessage(wrongSize));
    ASSERT_FALSE(r.ok());
    EXPECT_NE(r.message().find("YUYV data"), std::string::npos) << r.message();

    Image huge = sampleImage();
    huge.width = 4096;
    EXPECT_FALSE(decodeMessage(encodeMessage(huge)).ok());

    Image nan = sampleImage();
    nan.head.pitch_rad = std::numeric_limits<double>::quiet_NaN();
    r = decodeMessage(encodeMessage(nan));
    ASSERT_FALSE(r.ok());
    EXPECT_NE(r.message().find("head_pitch_rad"), std::string::npos) << r.message();

    Frame badCamera = encodeMessage(ImageRequest{1, hm::CameraId::Top, ImageFormat::Yuyv});
    badCamera.payload[4] = 7;
    EXPECT_FALSE(decodeMessage(badCamera).ok());

    EXPECT_FALSE(decodeMessage(encodeMessage(StreamStart{hm::CameraId::Top, ImageFormat::Yuyv, 1000.0})).ok());
    EXPECT_FALSE(decodeMessage(encodeMessage(StreamStart{hm::CameraId::Top, ImageFormat::Yuyv, 0.0})).ok());
    EXPECT_FALSE(decodeMessage(Frame{999, {}}).ok());

    r = decodeMessage(encodeMessage(PlaceRobot{1, 1e9, 0.0, 0.0}));
    ASSERT_FALSE(r.ok());
    EXPECT_NE(r.message().find("place-robot"), std::string::npos) << r.message();
    EXPECT_FALSE(decodeMessage(encodeMessage(PlaceRobot{1, 0.0, 0.0, 100.0})).ok());
    EXPECT_FALSE(decodeMessage(encodeMessage(PlaceRobot{1, 0.0, std::numeric_limits<double>::infinity(), 0.0})).ok());
}

// 2.5e-7 Hz overflowed the stream timer's period (900 frames/s).
TEST(Protocol, StreamRatesBelowTheMinimumAreRefused)
{
    for (double rate : {2.5e-7, 1e-300, 0.0999})
        EXPECT_FALSE(decodeMessage(encodeMessage(StreamStart{hm::CameraId::Top, ImageFormat::Yuyv, rate})).ok())
            << rate;
    auto slow = decodeMessage(encodeMessage(StreamStart{hm::CameraId::Top, ImageFormat::Yuyv, 2.5e-7}));
    ASSERT_FALSE(slow.ok());
    EXPECT_NE(slow.message().find("outside [0.1, 60]"), std::string::npos) << slow.message();
    EXPECT_TRUE(decodeMessage(encodeMessage(StreamStart{hm::CameraId::Top, ImageFormat::Yuyv, kMinStreamRateHz})).ok());
    EXPECT_TRUE(decodeMessage(encodeMessage(StreamStart{hm::CameraId::Top, ImageFormat::Yuyv, kMaxStreamRateHz})).ok());
}

TEST(Protocol, OverlongStringsAreCutAtACharacterBoundaryAndStillDecode)
{
    ErrorMessage e;
    e.message = QString(2000, QChar(0x00e9)); // two UTF-8 bytes each
    const auto back = std::get<ErrorMessage>(roundTrip(e));
    EXPECT_LE(back.message.toUtf8().size(), kMaxTextBytes);
    EXPECT_EQ(back.message, QString(kMaxTextBytes / 2, QChar(0x00e9)));
}

TEST(Protocol, RandomBytesNeverCrashNorInventBytes)
{
    std::mt19937 rng(12345);
    for (int trial = 0; trial < 3000; ++trial) {
        QByteArray b(int(rng() % 200), Qt::Uninitialized);
        for (char &c : b)
            c = char(rng());
        if (trial % 3 == 0 && b.size() >= 8)
            b.replace(0, 6, QByteArray("HMRP\x01\x00", 6)); // get past magic and version
        FrameDecoder d(1024);
        d.feed(b);
        int consumed = 0;
        while (auto f = d.next()) {
            consumed += kHeaderSize + f->payload.size();
            (void)decodeMessage(*f); // may fail, must not crash
        }
        EXPECT_LE(consumed + d.buffered(), b.size());
    }
}

TEST(Protocol, MutatedPayloadsWithValidChecksumsDecodeOrFailCleanly)
{
    std::mt19937 rng(777);
    const auto messages = allMessages();
    int refused = 0;
    for (int trial = 0; trial < 20000; ++trial) {
        Frame f = encodeMessage(messages[rng() % messages.size()]);
        const int edits = 1 + int(rng() % 4);
        for (int k = 0; k < edits && !f.payload.isEmpty(); ++k)
            f.payload[int(rng() % unsigned(f.payload.size()))] = char(rng());
        if (rng() % 4 == 0)
            f.payload.truncate(int(rng() % unsigned(f.payload.size() + 1)));
        // Through the full path: encode with a correct checksum, decode frame, decode message.
        FrameDecoder d;
        d.feed(encodeFrame(f));
        auto got = d.next();
        ASSERT_TRUE(got.has_value());
        if (!decodeMessage(*got).ok())
            ++refused;
    }
    EXPECT_GT(refused, 0);
}
