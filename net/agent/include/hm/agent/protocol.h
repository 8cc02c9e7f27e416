#pragma once

// The robot protocol (docs/protocol.md) for the agent: frames and messages with the standard
// library only, so that hm-agent links neither Qt nor OpenCV. Same layouts, limits and refusals
// as hm::net's codec; tests/agent/test_agent_protocol.cpp cross-checks the two.

#include "hm/core/result.h"

#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <variant>
#include <vector>

namespace hm::agent {

using Bytes = std::vector<std::uint8_t>;

enum class MessageType : std::uint16_t {
    Hello = 1,
    ImageRequest = 2,
    StreamStart = 3,
    StreamStop = 4,
    Image = 5,
    HeadCommand = 6,
    HeadStateRequest = 7,
    HeadState = 8,
    ConfigStatusRequest = 9,
    ConfigStatus = 10,
    Error = 11,
    PlaceRobot = 12,
};

enum class Camera : std::uint8_t { Top = 0, Bottom = 1 };
enum class ImageFormat : std::uint8_t { Yuyv = 1, Jpeg = 2 };

/// Wire limits (docs/protocol.md); every length read from the wire is checked against one.
constexpr std::uint16_t kProtocolVersion = 1;
constexpr std::size_t kHeaderSize = 16;
constexpr std::uint32_t kMaxPayloadBytes = 4u * 1024u * 1024u;
constexpr std::size_t kMaxRobotIdBytes = 64;
constexpr std::size_t kMaxTextBytes = 1024;
constexpr std::size_t kMaxDigestBytes = 64;
constexpr int kMaxImageWidth = 1280;
constexpr int kMaxImageHeight = 960;
constexpr std::size_t kMaxCameras = 2;
constexpr double kMaxStreamRateHz = 60.0;
/// At least one frame in 10 s (as hm::net: a slower stream has no use and its period overflows).
constexpr double kMinStreamRateHz = 0.1;
constexpr double kMaxHeadWireAngleRad = 4.0;
constexpr double kMaxHeadSpeedRadS = 100.0;
constexpr double kMaxPlaceMm = 20000.0;
constexpr double kMaxPlaceHeadingRad = 8.0;

enum Capability : std::uint32_t {
    CapImages = 1u << 0,
    CapStream = 1u << 1,
    CapHead = 1u << 2,
    CapConfigStatus = 1u << 3,
    CapJpeg = 1u << 4,
    CapPlace = 1u << 5,
};

struct CameraInfo {
    Camera camera = Camera::Top;
    int width = 0;
    int height = 0;
};

struct Hello {
    std::string robot_id;
    std::uint32_t capabilities = 0;
    std::vector<CameraInfo> cameras;
};

struct ImageRequest {
    std::uint32_t request_id = 0;
    Camera camera = Camera::Top;
    ImageFormat format = ImageFormat::Yuyv;
};

struct StreamStart {
    Camera camera = Camera::Top;
    ImageFormat format = ImageFormat::Yuyv;
    double rate_hz = 30.0;
};

struct StreamStop {
    Camera camera = Camera::Top;
};

struct Image {
    std::uint32_t request_id = 0;
    std::uint32_t sequence = 0;
    Camera camera = Camera::Top;
    ImageFormat format = ImageFormat::Yuyv;
    int width = 0;
    int height = 0;
    double timestamp_s = 0.0;
    double head_yaw_rad = 0.0;
    double head_pitch_rad = 0.0;
    double camera_height_mm = 0.0;
    Bytes data;
};

struct HeadCommand {
    std::uint32_t command_id = 0;
    double yaw_rad = 0.0;
    double pitch_rad = 0.0;
    double max_speed_rad_s = 0.0; ///< 0: the servo's own limit
};

struct HeadStateRequest {};

struct HeadState {
    std::uint32_t command_id = 0;
    bool settled = true;
    double reading_yaw_rad = 0.0;
    double reading_pitch_rad = 0.0;
    double target_yaw_rad = 0.0;
    double target_pitch_rad = 0.0;
    double timestamp_s = 0.0;
};

struct ConfigStatusRequest {};

struct ConfigStatus {
    bool loaded = false;
    std::string digest;
    std::string robot_id;
    std::uint32_t generation = 0;
    std::string error;
};

struct ErrorMessage {
    enum Code : std::uint16_t { BadRequest = 1, Unsupported = 2, OutOfRange = 3, Busy = 4, Internal = 5 };
    std::uint16_t code = BadRequest;
    std::uint32_t request_id = 0;
    std::string message;
};

struct PlaceRobot {
    std::uint32_t request_id = 0;
    double x_mm = 0.0;
    double y_mm = 0.0;
    double heading_rad = 0.0;
};

using Message = std::variant<Hello, ImageRequest, StreamStart, StreamStop, Image, HeadCommand,
                             HeadStateRequest, HeadState, ConfigStatusRequest, ConfigStatus,
                             ErrorMessage, PlaceRobot>;

MessageType typeOf(const Message &message);
const char *toString(MessageType type);

struct Frame {
    std::uint16_t type = 0;
    Bytes payload;
};

/// CRC-32 (ISO-HDLC, as zlib) of the payload, as the frame header carries it.
std::uint32_t crc32(const std::uint8_t *data, std::size_t size);

/// Header + payload of a frame.
Bytes encodeFrame(const Frame &frame);
/// The payload layout of the message's type. Text longer than its limit is cut at a character
/// boundary: the encoder never produces a payload the decoder refuses.
Frame encodeMessage(const Message &message);
/// Frame bytes of a message in one buffer (no second copy of an image's pixels).
Bytes encodeMessageBytes(const Message &message);

/// Decodes and validates a payload; errors name the message and field.
Result<Message> decodeMessage(const Frame &frame);

/// Incremental frame decoder for a byte stream. Magic, version and the length limit are checked
/// as soon as the 16 header bytes are there, before any payload is buffered; after an error the
/// stream is unusable and error() says why.
class FrameDecoder
{
public:
    explicit FrameDecoder(std::uint32_t max_payload = kMaxPayloadBytes) : m_max(max_payload) {}

    void feed(const std::uint8_t *data, std::size_t size);
    void feed(const Bytes &bytes) { feed(bytes.data(), bytes.size()); }
    std::optional<Frame> next();

    bool failed() const { return !m_error.empty(); }
    const std::string &error() const { return m_error; }
    std::size_t buffered() const { return m_buffer.size() - m_start; }

private:
    bool checkHeader();

    Bytes m_buffer;
    std::size_t m_start = 0; ///< bytes before it were returned already
    std::string m_error;
    std::uint32_t m_max;
};

} // namespace hm::agent
