#include "hm/net/messages.h"

#include <cmath>
#include <cstring>
#include <string>
#include <type_traits>

namespace hm::net {

namespace {

// Little-endian writer. Doubles are IEEE 754 binary64, sent as their bit pattern.
class Writer
{
public:
    void u8(std::uint8_t v) { m_out.append(char(v)); }
    void u16(std::uint16_t v)
    {
        u8(std::uint8_t(v & 0xff));
        u8(std::uint8_t(v >> 8));
    }
    void u32(std::uint32_t v)
    {
        for (int i = 0; i < 4; ++i)
            u8(std::uint8_t((v >> (8 * i)) & 0xff));
    }
    void f64(double v)
    {
        std::uint64_t bits = 0;
        static_assert(sizeof bits == sizeof v);
        std::memcpy(&bits, &v, sizeof bits);
        for (int i = 0; i < 8; ++i)
            u8(std::uint8_t((bits >> (8 * i)) & 0xff));
    }
    /// u16 length + UTF-8, truncated to max_bytes without splitting a character.
    void text(const QString &s, int max_bytes)
    {
        QByteArray utf8 = s.toUtf8();
        if (utf8.size() > max_bytes) {
            int n = max_bytes;
            while (n > 0 && (std::uint8_t(utf8[n]) & 0xC0) == 0x80)
                --n; // utf8[n] is a continuation byte: cut before its lead byte
            utf8.truncate(n);
        }
        u16(std::uint16_t(utf8.size()));
        m_out.append(utf8);
    }
    void bytes(const QByteArray &b) { m_out.append(b); }
    QByteArray take() { return std::move(m_out); }

private:
    QByteArray m_out;
};

// Bounds-checked reader: every read checks the remaining length first; the first failure sticks
// and names the field.
class Reader
{
public:
    Reader(const QByteArray &in, const char *message) : m_in(in), m_message(message) {}

    bool ok() const { return m_error.empty(); }
    const std::string &error() const { return m_error; }
    void fail(const std::string &why)
    {
        if (m_error.empty())
            m_error = std::string(m_message) + ": " + why;
    }

    bool need(int n, const char *field)
    {
        if (!ok())
            return false;
        if (m_in.size() - m_pos < n) {
            fail(std::string("truncated at '") + field + "' (needs " + std::to_string(n) +
                 " bytes, " + std::to_string(m_in.size() - m_pos) + " left)");
            return false;
        }
        return true;
    }
    std::uint8_t u8(const char *field)
    {
        if (!need(1, field))
            return 0;
        return std::uint8_t(m_in[m_pos++]);
    }
    std::uint16_t u16(const char *field)
    {
        if (!need(2, field))
            return 0;
        const auto v = std::uint16_t(std::uint8_t(m_in[m_pos]) | (std::uint8_t(m_in[m_pos + 1]) << 8));
        m_pos += 2;
        return v;
    }
    std::uint32_t u32(const char *field)
    {
        if (!need(4, field))
            return 0;
        std::uint32_t v = 0;
        for (int i = 0; i < 4; ++i)
            v |= std::uint32_t(std::uint8_t(m_in[m_pos + i])) << (8 * i);
        m_pos += 4;
        return v;
    }
    /// A finite double (NaN and infinities are refused: no field of the protocol carries them).
    double f64(const char *field)
    {
        if (!need(8, field))
            return 0.0;
        std::uint64_t bits = 0;
        for (int i = 0; i < 8; ++i)
            bits |= std::uint64_t(std::uint8_t(m_in[m_pos + i])) << (8 * i);
        m_pos += 8;
        double v = 0.0;
        std::memcpy(&v, &bits, sizeof v);
        if (!std::isfinite(v)) {
            fail(std::string("'") + field + "' is not a finite number");
            return 0.0;
        }
        return v;
    }
    QString text(const char *field, int max_bytes)
    {
        const std::uint16_t n = u16(field);
        if (!ok())
            return {};
        if (n > max_bytes) {
            fail(std::string("'") + field + "' of " + std::to_string(n) + " bytes exceeds " +
                 std::to_string(max_bytes));
            return {};
        }
        if (!need(n, field))
            return {};
        const QByteArray utf8 = m_in.mid(m_pos, n);
        m_pos += n;
        return QString::fromUtf8(utf8);
    }
    QByteArray bytes(std::uint32_t n, const char *field)
    {
        if (!ok())
            return {};
        if (std::uint32_t(m_in.size() - m_pos) < n) {
            fail(std::string("truncated in '") + field + "'");
            return {};
        }
        QByteArray b = m_in.mid(m_pos, int(n));
        m_pos += int(n);
        return b;
    }
    CameraId camera(const char *field)
    {
        const std::uint8_t c = u8(field);
        if (ok() && c > 1)
            fail(std::string("'") + field + "' is " + std::to_string(c) + ", not 0 (top) or 1 (bottom)");
        return c == 1 ? CameraId::Bottom : CameraId::Top;
    }
    ImageFormat format(const char *field)
    {
        const std::uint8_t f = u8(field);
        if (ok() && f != std::uint8_t(ImageFormat::Yuyv) && f != std::uint8_t(ImageFormat::Jpeg))
            fail(std::string("'") + field + "' is " + std::to_string(f) + ", not 1 (YUYV) or 2 (JPEG)");
        return ImageFormat(f);
    }
    bool flag(const char *field)
    {
        const std::uint8_t b = u8(field);
        if (ok() && b > 1)
            fail(std::string("'") + field + "' is " + std::to_string(b) + ", not 0 or 1");
        return b == 1;
    }
    /// Trailing bytes mean the peer speaks a layout we do not know: refuse rather than guess.
    void end()
    {
        if (ok() && m_pos != m_in.size())
            fail(std::to_string(m_in.size() - m_pos) + " unexpected bytes after the last field");
    }

private:
    const QByteArray &m_in;
    const char *m_message;
    int m_pos = 0;
    std::string m_error;
};

std::uint8_t wire(CameraId c) { return c == CameraId::Bottom ? 1 : 0; }

void encode(Writer &w, const Hello &m)
{
    w.text(m.robot_id, kMaxRobotIdBytes);
    w.u32(m.capabilities);
    const auto n = std::min<std::size_t>(m.cameras.size(), kMaxCameras);
    w.u8(std::uint8_t(n));
    for (std::size_t i = 0; i < n; ++i) {
        w.u8(wire(m.cameras[i].camera));
        w.u16(std::uint16_t(m.cameras[i].width));
        w.u16(std::uint16_t(m.cameras[i].height));
    }
}
void encode(Writer &w, const ImageRequest &m)
{
    w.u32(m.request_id);
    w.u8(wire(m.camera));
    w.u8(std::uint8_t(m.format));
}
void encode(Writer &w, const StreamStart &m)
{
    w.u8(wire(m.camera));
    w.u8(std::uint8_t(m.format));
    w.f64(m.rate_hz);
}
void encode(Writer &w, const StreamStop &m) { w.u8(wire(m.camera)); }
void encode(Writer &w, const Image &m)
{
    w.u32(m.request_id);
    w.u32(m.sequence);
    w.u8(wire(m.camera));
    w.u8(std::uint8_t(m.format));
    w.u16(std::uint16_t(m.width));
    w.u16(std::uint16_t(m.height));
    w.f64(m.timestamp_s);
    w.f64(m.head.yaw_rad);
    w.f64(m.head.pitch_rad);
    w.f64(m.camera_height_mm);
    w.u32(std::uint32_t(m.data.size()));
    w.bytes(m.data);
}
void encode(Writer &w, const HeadCommand &m)
{
    w.u32(m.command_id);
    w.f64(m.target.yaw_rad);
    w.f64(m.target.pitch_rad);
    w.f64(m.max_speed_rad_s);
}
void encode(Writer &, const HeadStateRequest &) {}
void encode(Writer &w, const HeadState &m)
{
    w.u32(m.command_id);
    w.u8(m.settled ? 1 : 0);
    w.f64(m.reading.yaw_rad);
    w.f64(m.reading.pitch_rad);
    w.f64(m.target.yaw_rad);
    w.f64(m.target.pitch_rad);
    w.f64(m.timestamp_s);
}
void encode(Writer &, const ConfigStatusRequest &) {}
void encode(Writer &w, const ConfigStatus &m)
{
    w.u8(m.loaded ? 1 : 0);
    w.text(m.digest, kMaxDigestBytes);
    w.text(m.robot_id, kMaxRobotIdBytes);
    w.u32(m.generation);
    w.text(m.error, kMaxTextBytes);
}
void encode(Writer &w, const ErrorMessage &m)
{
    w.u16(m.code);
    w.u32(m.request_id);
    w.text(m.message, kMaxTextBytes);
}
void encode(Writer &w, const PlaceRobot &m)
{
    w.u32(m.request_id);
    w.f64(m.x_mm);
    w.f64(m.y_mm);
    w.f64(m.heading_rad);
}

Result<Message> done(Reader &r, Message m)
{
    r.end();
    if (!r.ok())
        return makeError(r.error());
    return m;
}

Result<Message> decodeHello(Reader &r)
{
    Hello m;
    m.robot_id = r.text("robot_id", kMaxRobotIdBytes);
    m.capabilities = r.u32("capabilities");
    const int n = r.u8("camera_count");
    if (r.ok() && n > kMaxCameras)
        r.fail("camera_count " + std::to_string(n) + " exceeds " + std::to_string(kMaxCameras));
    for (int i = 0; r.ok() && i < n; ++i) {
        CameraInfo c;
        c.camera = r.camera("camera");
        c.width = r.u16("width");
        c.height = r.u16("height");
        if (r.ok() && (c.width > kMaxImageWidth || c.height > kMaxImageHeight))
            r.fail("camera size " + std::to_string(c.width) + "x" + std::to_string(c.height) +
                   " exceeds " + std::to_string(kMaxImageWidth) + "x" + std::to_string(kMaxImageHeight));
        m.cameras.push_back(c);
    }
    return done(r, m);
}

Result<Message> decodeImage(Reader &r)
{
    Image m;
    m.request_id = r.u32("request_id");
    m.sequence = r.u32("sequence");
    m.camera = r.camera("camera");
    m.format = r.format("format");
    m.width = r.u16("width");
    m.height = r.u16("height");
    m.timestamp_s = r.f64("timestamp_s");
    m.head.yaw_rad = r.f64("head_yaw_rad");
    m.head.pitch_rad = r.f64("head_pitch_rad");
    m.camera_height_mm = r.f64("camera_height_mm");
    const std::uint32_t n = r.u32("data_length");
    if (!r.ok())
        return makeError(r.error());
    if (m.width < 2 || m.height < 1 || m.width > kMaxImageWidth || m.height > kMaxImageHeight)
        r.fail("size " + std::to_string(m.width) + "x" + std::to_string(m.height) + " outside 2x1.." +
               std::to_string(kMaxImageWidth) + "x" + std::to_string(kMaxImageHeight));
    else if (m.format == ImageFormat::Yuyv && (m.width % 2 != 0))
        r.fail("YUYV width " + std::to_string(m.width) + " is odd");
    else if (m.format == ImageFormat::Yuyv && n != std::uint32_t(m.width) * std::uint32_t(m.height) * 2u)
        r.fail("YUYV data of " + std::to_string(n) + " bytes, " + std::to_string(m.width) + "x" +
               std::to_string(m.height) + " needs " + std::to_string(m.width * m.height * 2));
    else if (m.format == ImageFormat::Jpeg && n == 0)
        r.fail("empty JPEG");
    m.data = r.bytes(n, "data");
    return done(r, m);
}

Result<Message> decodeHeadCommand(Reader &r)
{
    HeadCommand m;
    m.command_id = r.u32("command_id");
    m.target.yaw_rad = r.f64("yaw_rad");
    m.target.pitch_rad = r.f64("pitch_rad");
    m.max_speed_rad_s = r.f64("max_speed_rad_s");
    if (r.ok() && (std::abs(m.target.yaw_rad) > 4.0 || std::abs(m.target.pitch_rad) > 4.0))
        r.fail("angles beyond ±4 rad are not head angles");
    if (r.ok() && (m.max_speed_rad_s < 0.0 || m.max_speed_rad_s > 100.0))
        r.fail("max_speed_rad_s " + std::to_string(m.max_speed_rad_s) + " outside 0..100");
    return done(r, m);
}

} // namespace

QString toString(ImageFormat format)
{
    return format == ImageFormat::Jpeg ? QStringLiteral("jpeg") : QStringLiteral("yuyv");
}

MessageType typeOf(const Message &message)
{
    static constexpr MessageType kTypes[] = {
        MessageType::Hello,      MessageType::ImageRequest,     MessageType::StreamStart,
        MessageType::StreamStop, MessageType::Image,            MessageType::HeadCommand,
        MessageType::HeadStateRequest, MessageType::HeadState,  MessageType::ConfigStatusRequest,
        MessageType::ConfigStatus, MessageType::Error, MessageType::PlaceRobot};
    static_assert(std::size(kTypes) == std::variant_size_v<Message>);
    return kTypes[message.index()];
}

QString toString(MessageType type)
{
    switch (type) {
    case MessageType::Hello: return QStringLiteral("hello");
    case MessageType::ImageRequest: return QStringLiteral("image-request");
    case MessageType::StreamStart: return QStringLiteral("stream-start");
    case MessageType::StreamStop: return QStringLiteral("stream-stop");
    case MessageType::Image: return QStringLiteral("image");
    case MessageType::HeadCommand: return QStringLiteral("head-command");
    case MessageType::HeadStateRequest: return QStringLiteral("head-state-request");
    case MessageType::HeadState: return QStringLiteral("head-state");
    case MessageType::ConfigStatusRequest: return QStringLiteral("config-status-request");
    case MessageType::ConfigStatus: return QStringLiteral("config-status");
    case MessageType::Error: return QStringLiteral("error");
    case MessageType::PlaceRobot: return QStringLiteral("place-robot");
    }
    return QStringLiteral("type %1").arg(int(type));
}

Frame encodeMessage(const Message &message)
{
    Writer w;
    std::visit([&w](const auto &m) { encode(w, m); }, message);
    return Frame{std::uint16_t(typeOf(message)), w.take()};
}

QByteArray encodeMessageBytes(const Message &message)
{
    return encodeFrame(encodeMessage(message));
}

Result<Message> decodeMessage(const Frame &frame)
{
    const auto type = MessageType(frame.type);
    const QByteArray name = toString(type).toUtf8();
    Reader r(frame.payload, name.constData());
    switch (type) {
    case MessageType::Hello:
        return decodeHello(r);
    case MessageType::ImageRequest: {
        ImageRequest m;
        m.request_id = r.u32("request_id");
        m.camera = r.camera("camera");
        m.format = r.format("format");
        return done(r, m);
    }
    case MessageType::StreamStart: {
        StreamStart m;
        m.camera = r.camera("camera");
        m.format = r.format("format");
        m.rate_hz = r.f64("rate_hz");
        if (r.ok() && !(m.rate_hz >= kMinStreamRateHz && m.rate_hz <= kMaxStreamRateHz))
            r.fail("rate_hz " + std::to_string(m.rate_hz) + " outside [0.1, " +
                   std::to_string(int(kMaxStreamRateHz)) + "]");
        return done(r, m);
    }
    case MessageType::StreamStop: {
        StreamStop m;
        m.camera = r.camera("camera");
        return done(r, m);
    }
    case MessageType::Image:
        return decodeImage(r);
    case MessageType::HeadCommand:
        return decodeHeadCommand(r);
    case MessageType::HeadStateRequest:
        return done(r, HeadStateRequest{});
    case MessageType::HeadState: {
        HeadState m;
        m.command_id = r.u32("command_id");
        m.settled = r.flag("settled");
        m.reading.yaw_rad = r.f64("reading_yaw_rad");
        m.reading.pitch_rad = r.f64("reading_pitch_rad");
        m.target.yaw_rad = r.f64("target_yaw_rad");
        m.target.pitch_rad = r.f64("target_pitch_rad");
        m.timestamp_s = r.f64("timestamp_s");
        return done(r, m);
    }
    case MessageType::ConfigStatusRequest:
        return done(r, ConfigStatusRequest{});
    case MessageType::ConfigStatus: {
        ConfigStatus m;
        m.loaded = r.flag("loaded");
        m.digest = r.text("digest", kMaxDigestBytes);
        m.robot_id = r.text("robot_id", kMaxRobotIdBytes);
        m.generation = r.u32("generation");
        m.error = r.text("error", kMaxTextBytes);
        return done(r, m);
    }
    case MessageType::Error: {
        ErrorMessage m;
        m.code = r.u16("code");
        m.request_id = r.u32("request_id");
        m.message = r.text("message", kMaxTextBytes);
        return done(r, m);
    }
    case MessageType::PlaceRobot: {
        PlaceRobot m;
        m.request_id = r.u32("request_id");
        m.x_mm = r.f64("x_mm");
        m.y_mm = r.f64("y_mm");
        m.heading_rad = r.f64("heading_rad");
        if (r.ok() && !(std::abs(m.x_mm) <= kMaxPlaceMm && std::abs(m.y_mm) <= kMaxPlaceMm))
            r.fail("position " + std::to_string(m.x_mm) + ", " + std::to_string(m.y_mm) +
                   " mm lies beyond " + std::to_string(int(kMaxPlaceMm)) + " mm");
        if (r.ok() && !(std::abs(m.heading_rad) <= 8.0))
            r.fail("heading_rad " + std::to_string(m.heading_rad) + " outside ±8 rad");
        return done(r, m);
    }
    }
    return makeError("unknown message type " + std::to_string(frame.type));
}

} // namespace hm::net
