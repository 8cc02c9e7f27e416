#include "hm/agent/protocol.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>
#include <iterator>

namespace hm::agent {

namespace {

constexpr std::uint8_t kMagic[4] = {'H', 'M', 'R', 'P'};

/// Byte-wise CRC-32 table (reflected 0xEDB88320). Slicing by 8 as in the desktop codec would be
/// faster; the agent checksums at most a few frames per second of its own, so plain suffices.
std::array<std::uint32_t, 256> makeCrcTable()
{
    std::array<std::uint32_t, 256> t{};
    for (std::uint32_t i = 0; i < 256; ++i) {
        std::uint32_t c = i;
        for (int k = 0; k < 8; ++k)
            c = (c & 1u) ? 0xEDB88320u ^ (c >> 1) : c >> 1;
        t[i] = c;
    }
    return t;
}

void putU16(std::uint8_t *p, std::uint16_t v)
{
    p[0] = std::uint8_t(v & 0xff);
    p[1] = std::uint8_t(v >> 8);
}

void putU32(std::uint8_t *p, std::uint32_t v)
{
    for (int i = 0; i < 4; ++i)
        p[i] = std::uint8_t((v >> (8 * i)) & 0xff);
}

std::uint16_t getU16(const std::uint8_t *p) { return std::uint16_t(p[0] | (p[1] << 8)); }

std::uint32_t getU32(const std::uint8_t *p)
{
    return std::uint32_t(p[0]) | std::uint32_t(p[1]) << 8 | std::uint32_t(p[2]) << 16 |
           std::uint32_t(p[3]) << 24;
}

// Little-endian writer appending to a buffer (which may already hold a frame header).
class Writer
{
public:
    explicit Writer(Bytes &out) : m_out(out) {}
    void u8(std::uint8_t v) { m_out.push_back(v); }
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
    /// u16 length + UTF-8, cut to max_bytes before a character's lead byte.
    void text(const std::string &s, std::size_t max_bytes)
    {
        std::size_t n = s.size();
        if (n > max_bytes) {
            n = max_bytes;
            while (n > 0 && (std::uint8_t(s[n]) & 0xC0) == 0x80)
                --n;
        }
        u16(std::uint16_t(n));
        m_out.insert(m_out.end(), s.begin(), s.begin() + std::ptrdiff_t(n));
    }
    void bytes(const Bytes &b) { m_out.insert(m_out.end(), b.begin(), b.end()); }

private:
    Bytes &m_out;
};

// Bounds-checked reader: every read checks what is left first; the first failure sticks and
// names the message and field.
class Reader
{
public:
    Reader(const Bytes &in, const char *message) : m_in(in), m_message(message) {}

    bool ok() const { return m_error.empty(); }
    const std::string &error() const { return m_error; }
    void fail(const std::string &why)
    {
        if (m_error.empty())
            m_error = std::string(m_message) + ": " + why;
    }
    std::size_t left() const { return m_in.size() - m_pos; }
    bool need(std::size_t n, const char *field)
    {
        if (!ok())
            return false;
        if (left() < n) {
            fail(std::string("truncated at '") + field + "' (needs " + std::to_string(n) +
                 " bytes, " + std::to_string(left()) + " left)");
            return false;
        }
        return true;
    }
    std::uint8_t u8(const char *field) { return need(1, field) ? m_in[m_pos++] : 0; }
    std::uint16_t u16(const char *field)
    {
        if (!need(2, field))
            return 0;
        const std::uint16_t v = getU16(&m_in[m_pos]);
        m_pos += 2;
        return v;
    }
    std::uint32_t u32(const char *field)
    {
        if (!need(4, field))
            return 0;
        const std::uint32_t v = getU32(&m_in[m_pos]);
        m_pos += 4;
        return v;
    }
    /// A finite double: no field of the protocol carries NaN or an infinity.
    double f64(const char *field)
    {
        if (!need(8, field))
            return 0.0;
        std::uint64_t bits = 0;
        for (int i = 0; i < 8; ++i)
            bits |= std::uint64_t(m_in[m_pos + std::size_t(i)]) << (8 * i);
        m_pos += 8;
        double v = 0.0;
        std::memcpy(&v, &bits, sizeof v);
        if (!std::isfinite(v)) {
            fail(std::string("'") + field + "' is not a finite number");
            return 0.0;
        }
        return v;
    }
    std::string text(const char *field, std::size_t max_bytes)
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
        std::string s(m_in.begin() + std::ptrdiff_t(m_pos), m_in.begin() + std::ptrdiff_t(m_pos + n));
        m_pos += n;
        return s;
    }
    Bytes bytes(std::uint32_t n, const char *field)
    {
        if (!ok())
            return {};
        if (left() < n) {
            fail(std::string("truncated in '") + field + "'");
            return {};
        }
        Bytes b(m_in.begin() + std::ptrdiff_t(m_pos), m_in.begin() + std::ptrdiff_t(m_pos + n));
        m_pos += n;
        return b;
    }
    Camera camera(const char *field)
    {
        const std::uint8_t c = u8(field);
        if (ok() && c > 1)
            fail(std::string("'") + field + "' is " + std::to_string(c) + ", not 0 (top) or 1 (bottom)");
        return c == 1 ? Camera::Bottom : Camera::Top;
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
    /// Trailing bytes mean a layout we do not know: refused rather than guessed at.
    void end()
    {
        if (ok() && left() != 0)
            fail(std::to_string(left()) + " unexpected bytes after the last field");
    }

private:
    const Bytes &m_in;
    const char *m_message;
    std::size_t m_pos = 0;
    std::string m_error;
};

void encode(Writer &w, const Hello &m)
{
    w.text(m.robot_id, kMaxRobotIdBytes);
    w.u32(m.capabilities);
    const std::size_t n = std::min(m.cameras.size(), kMaxCameras);
    w.u8(std::uint8_t(n));
    for (std::size_t i = 0; i < n; ++i) {
        w.u8(std::uint8_t(m.cameras[i].camera));
        w.u16(std::uint16_t(m.cameras[i].width));
        w.u16(std::uint16_t(m.cameras[i].height));
    }
}
void encode(Writer &w, const ImageRequest &m)
{
    w.u32(m.request_id);
    w.u8(std::uint8_t(m.camera));
    w.u8(std::uint8_t(m.format));
}
void encode(Writer &w, const StreamStart &m)
{
    w.u8(std::uint8_t(m.camera));
    w.u8(std::uint8_t(m.format));
    w.f64(m.rate_hz);
}
void encode(Writer &w, const StreamStop &m) { w.u8(std::uint8_t(m.camera)); }
void encode(Writer &w, const Image &m)
{
    w.u32(m.request_id);
    w.u32(m.sequence);
    w.u8(std::uint8_t(m.camera));
    w.u8(std::uint8_t(m.format));
    w.u16(std::uint16_t(m.width));
    w.u16(std::uint16_t(m.height));
    w.f64(m.timestamp_s);
    w.f64(m.head_yaw_rad);
    w.f64(m.head_pitch_rad);
    w.f64(m.camera_height_mm);
    w.u32(std::uint32_t(m.data.size()));
    w.bytes(m.data);
}
void encode(Writer &w, const HeadCommand &m)
{
    w.u32(m.command_id);
    w.f64(m.yaw_rad);
    w.f64(m.pitch_rad);
    w.f64(m.max_speed_rad_s);
}
void encode(Writer &, const HeadStateRequest &) {}
void encode(Writer &w, const HeadState &m)
{
    w.u32(m.command_id);
    w.u8(m.settled ? 1 : 0);
    w.f64(m.reading_yaw_rad);
    w.f64(m.reading_pitch_rad);
    w.f64(m.target_yaw_rad);
    w.f64(m.target_pitch_rad);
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
    const std::size_t n = r.u8("camera_count");
    if (r.ok() && n > kMaxCameras)
        r.fail("camera_count " + std::to_string(n) + " exceeds " + std::to_string(kMaxCameras));
    for (std::size_t i = 0; r.ok() && i < n; ++i) {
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
    m.head_yaw_rad = r.f64("head_yaw_rad");
    m.head_pitch_rad = r.f64("head_pitch_rad");
    m.camera_height_mm = r.f64("camera_height_mm");
    const std::uint32_t n = r.u32("data_length");
    if (!r.ok())
        return makeError(r.error());
    const std::uint32_t yuyvBytes = std::uint32_t(m.width) * std::uint32_t(m.height) * 2u;
    if (m.width < 2 || m.height < 1 || m.width > kMaxImageWidth || m.height > kMaxImageHeight)
        r.fail("size " + std::to_string(m.width) + "x" + std::to_string(m.height) + " outside 2x1.." +
               std::to_string(kMaxImageWidth) + "x" + std::to_string(kMaxImageHeight));
    else if (m.format == ImageFormat::Yuyv && m.width % 2 != 0)
        r.fail("YUYV width " + std::to_string(m.width) + " is odd");
    else if (m.format == ImageFormat::Yuyv && n != yuyvBytes)
        r.fail("YUYV data of " + std::to_string(n) + " bytes, " + std::to_string(m.width) + "x" +
               std::to_string(m.height) + " needs " + std::to_string(yuyvBytes));
    else if (m.format == ImageFormat::Jpeg && n == 0)
        r.fail("empty JPEG");
    m.data = r.bytes(n, "data"); // n is bounded by the payload, itself bounded by the frame limit
    return done(r, m);
}

Result<Message> decodeHeadCommand(Reader &r)
{
    HeadCommand m;
    m.command_id = r.u32("command_id");
    m.yaw_rad = r.f64("yaw_rad");
    m.pitch_rad = r.f64("pitch_rad");
    m.max_speed_rad_s = r.f64("max_speed_rad_s");
    if (r.ok() && (std::abs(m.yaw_rad) > kMaxHeadWireAngleRad || std::abs(m.pitch_rad) > kMaxHeadWireAngleRad))
        r.fail("angles beyond ±4 rad are not head angles");
    if (r.ok() && (m.max_speed_rad_s < 0.0 || m.max_speed_rad_s > kMaxHeadSpeedRadS))
        r.fail("max_speed_rad_s " + std::to_string(m.max_speed_rad_s) + " outside 0..100");
    return done(r, m);
}

} // namespace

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

const char *toString(MessageType type)
{
    switch (type) {
    case MessageType::Hello: return "hello";
    case MessageType::ImageRequest: return "image-request";
    case MessageType::StreamStart: return "stream-start";
    case MessageType::StreamStop: return "stream-stop";
    case MessageType::Image: return "image";
    case MessageType::HeadCommand: return "head-command";
    case MessageType::HeadStateRequest: return "head-state-request";
    case MessageType::HeadState: return "head-state";
    case MessageType::ConfigStatusRequest: return "config-status-request";
    case MessageType::ConfigStatus: return "config-status";
    case MessageType::Error: return "error";
    case MessageType::PlaceRobot: return "place-robot";
    }
    return "unknown";
}

std::uint32_t crc32(const std::uint8_t *data, std::size_t size)
{
    static const auto table = makeCrcTable();
    std::uint32_t c = 0xFFFFFFFFu;
    for (std::size_t i = 0; i < size; ++i)
        c = table[(c ^ data[i]) & 0xff] ^ (c >> 8);
    return c ^ 0xFFFFFFFFu;
}

namespace {

void writeHeader(std::uint8_t *p, std::uint16_t type, const std::uint8_t *payload, std::size_t size)
{
    std::memcpy(p, kMagic, 4);
    putU16(p + 4, kProtocolVersion);
    putU16(p + 6, type);
    putU32(p + 8, std::uint32_t(size));
    putU32(p + 12, crc32(payload, size));
}

} // namespace

Bytes encodeFrame(const Frame &frame)
{
    Bytes out(kHeaderSize);
    out.insert(out.end(), frame.payload.begin(), frame.payload.end());
    writeHeader(out.data(), frame.type, out.data() + kHeaderSize, frame.payload.size());
    return out;
}

Frame encodeMessage(const Message &message)
{
    Frame f;
    f.type = std::uint16_t(typeOf(message));
    Writer w(f.payload);
    std::visit([&w](const auto &m) { encode(w, m); }, message);
    return f;
}

Bytes encodeMessageBytes(const Message &message)
{
    Bytes out(kHeaderSize);
    if (const auto *image = std::get_if<Image>(&message))
        out.reserve(kHeaderSize + 64 + image->data.size());
    Writer w(out);
    std::visit([&w](const auto &m) { encode(w, m); }, message);
    writeHeader(out.data(), std::uint16_t(typeOf(message)), out.data() + kHeaderSize, out.size() - kHeaderSize);
    return out;
}

Result<Message> decodeMessage(const Frame &frame)
{
    const auto type = MessageType(frame.type);
    Reader r(frame.payload, toString(type));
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
            r.fail("rate_hz " + std::to_string(m.rate_hz) + " outside [0.1, 60]");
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
        m.reading_yaw_rad = r.f64("reading_yaw_rad");
        m.reading_pitch_rad = r.f64("reading_pitch_rad");
        m.target_yaw_rad = r.f64("target_yaw_rad");
        m.target_pitch_rad = r.f64("target_pitch_rad");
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
                   " mm lies beyond 20000 mm");
        if (r.ok() && !(std::abs(m.heading_rad) <= kMaxPlaceHeadingRad))
            r.fail("heading_rad " + std::to_string(m.heading_rad) + " outside ±8 rad");
        return done(r, m);
    }
    }
    return makeError("unknown message type " + std::to_string(frame.type));
}

void FrameDecoder::feed(const std::uint8_t *data, std::size_t size)
{
    if (failed())
        return;
    // Drop what was returned already before growing: the buffer holds at most one frame plus
    // what arrived behind it.
    if (m_start > 0 && m_start >= m_buffer.size() / 2) {
        m_buffer.erase(m_buffer.begin(), m_buffer.begin() + std::ptrdiff_t(m_start));
        m_start = 0;
    }
    m_buffer.insert(m_buffer.end(), data, data + size);
    checkHeader();
}

bool FrameDecoder::checkHeader()
{
    if (failed())
        return false;
    if (buffered() < kHeaderSize)
        return true;
    const std::uint8_t *p = m_buffer.data() + m_start;
    if (std::memcmp(p, kMagic, 4) != 0) {
        m_error = "bad magic: not an hmanager robot protocol stream";
        return false;
    }
    const std::uint16_t version = getU16(p + 4);
    if (version != kProtocolVersion) {
        m_error = "protocol version " + std::to_string(version) + ", this side speaks " +
                  std::to_string(kProtocolVersion);
        return false;
    }
    const std::uint32_t length = getU32(p + 8);
    if (length > m_max) {
        m_error = "frame payload of " + std::to_string(length) + " bytes exceeds the limit of " +
                  std::to_string(m_max);
        return false;
    }
    return true;
}

std::optional<Frame> FrameDecoder::next()
{
    if (!checkHeader() || buffered() < kHeaderSize)
        return std::nullopt;
    const std::uint8_t *p = m_buffer.data() + m_start;
    const std::uint32_t length = getU32(p + 8);
    if (buffered() - kHeaderSize < length)
        return std::nullopt;
    Frame f;
    f.type = getU16(p + 6);
    f.payload.assign(p + kHeaderSize, p + kHeaderSize + length);
    if (crc32(f.payload.data(), length) != getU32(p + 12)) {
        m_error = "checksum mismatch in a frame of type " + std::to_string(f.type);
        return std::nullopt;
    }
    m_start += kHeaderSize + length;
    if (m_start == m_buffer.size()) {
        m_buffer.clear();
        m_start = 0;
    }
    return f;
}

} // namespace hm::agent
