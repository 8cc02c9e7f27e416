#pragma once

#include "hm/core/nao_head.h"
#include "hm/core/result.h"
#include "hm/net/frame_codec.h"

#include <QByteArray>
#include <QString>

#include <cstdint>
#include <variant>
#include <vector>

namespace hm::net {

/// Message types of the robot protocol (docs/protocol.md). The numbers are wire values: never
/// renumber, only append.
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

enum class ImageFormat : std::uint8_t { Yuyv = 1, Jpeg = 2 };
QString toString(ImageFormat format);

/// Wire limits. Every length read from the wire is checked against one of these before use.
constexpr int kMaxRobotIdBytes = 64;
constexpr int kMaxTextBytes = 1024;   ///< error messages, paths
constexpr int kMaxDigestBytes = 64;   ///< sha256 in hex
constexpr int kMaxImageWidth = 1280;  ///< Nao V6 cameras deliver at most 1280x960
constexpr int kMaxImageHeight = 960;
constexpr int kMaxCameras = 2;
constexpr double kMaxStreamRateHz = 60.0;
/// At least one frame in 10 s: below it the timer's period in ms overflows (2.5e-7 Hz streamed
/// at 900 frames/s), and no client wants fewer.
constexpr double kMinStreamRateHz = 0.1;

/// Capability bits of Hello.
enum Capability : std::uint32_t {
    CapImages = 1u << 0,
    CapStream = 1u << 1,
    CapHead = 1u << 2,
    CapConfigStatus = 1u << 3,
    CapJpeg = 1u << 4,
    CapPlace = 1u << 5, ///< PlaceRobot: the robot can be put down elsewhere (a simulator)
};

struct CameraInfo {
    CameraId camera = CameraId::Top;
    int width = 0;
    int height = 0;
};

/// Server -> client, first frame on every connection.
struct Hello {
    QString robot_id;
    std::uint32_t capabilities = 0;
    std::vector<CameraInfo> cameras;
};

/// Client -> server: one image of one camera. request_id comes back in the Image.
struct ImageRequest {
    std::uint32_t request_id = 0;
    CameraId camera = CameraId::Top;
    ImageFormat format = ImageFormat::Yuyv;
};

/// Client -> server: stream a camera at a rate (replaces a running stream of that camera).
struct StreamStart {
    CameraId camera = CameraId::Top;
    ImageFormat format = ImageFormat::Yuyv;
    double rate_hz = 30.0; ///< [kMinStreamRateHz, kMaxStreamRateHz]
};

struct StreamStop {
    CameraId camera = CameraId::Top;
};

/// Server -> client: a camera frame and what the robot's sensors read when it was taken.
struct Image {
    std::uint32_t request_id = 0; ///< 0 for streamed frames
    std::uint32_t sequence = 0;   ///< per camera, counts every frame the robot sent
    CameraId camera = CameraId::Top;
    ImageFormat format = ImageFormat::Yuyv;
    int width = 0;
    int height = 0;
    double timestamp_s = 0.0;     ///< the robot's monotonic clock (CLOCK_MONOTONIC on the robot)
    HeadAngles head;              ///< sensor readings
    double camera_height_mm = 0.0; ///< nominal kinematics at the readings
    QByteArray data;              ///< YUYV: width*height*2 bytes; JPEG: the file
};

/// Client -> server: move the head to sensor readings (yaw, pitch).
struct HeadCommand {
    std::uint32_t command_id = 0;
    HeadAngles target;
    double max_speed_rad_s = 0.0; ///< 0: the servo's own limit
};

struct HeadStateRequest {};

/// Server -> client: the head's readings. Sent on request and when a command settles.
struct HeadState {
    std::uint32_t command_id = 0; ///< last command accepted (0: none yet)
    bool settled = true;          ///< the last command's target is reached and the head is still
    HeadAngles reading;
    HeadAngles target;
    double timestamp_s = 0.0;
};

struct ConfigStatusRequest {};

/// Server -> client: the configuration the robot runs on. Sent on request and on every (re)load.
struct ConfigStatus {
    bool loaded = false;    ///< a configuration is in use (digest names it)
    QString digest;         ///< sha256 hex of the loaded file's bytes
    QString robot_id;       ///< from the file, when it could be parsed
    std::uint32_t generation = 0; ///< counts successful loads
    QString error;          ///< why the last (re)load attempt failed, empty when it did not
};

/// Either side: something went wrong with a request. The connection stays open.
struct ErrorMessage {
    enum Code : std::uint16_t {
        BadRequest = 1,
        Unsupported = 2,
        OutOfRange = 3,
        Busy = 4,
        Internal = 5,
    };
    std::uint16_t code = BadRequest;
    std::uint32_t request_id = 0; ///< the request this is about, 0 when none
    QString message;
};

/// Client -> server: put the robot down at a placement where it believes it stands (nominal,
/// field frame). Only a robot with CapPlace does it: a simulator keeps its hidden put-down error
/// relative to the new spot, as a person putting a robot down would make one. Server -> client:
/// the same message with the same request_id once the robot stands there (an ErrorMessage with
/// that id when it cannot).
struct PlaceRobot {
    std::uint32_t request_id = 0;
    double x_mm = 0.0;
    double y_mm = 0.0;
    double heading_rad = 0.0;
};
constexpr double kMaxPlaceMm = 20000.0; ///< |x|, |y| of a PlaceRobot (a field with its border)

using Message = std::variant<Hello, ImageRequest, StreamStart, StreamStop, Image, HeadCommand,
                             HeadStateRequest, HeadState, ConfigStatusRequest, ConfigStatus,
                             ErrorMessage, PlaceRobot>;

MessageType typeOf(const Message &message);
QString toString(MessageType type);

/// Encodes a message into a frame (the payload layouts of docs/protocol.md). Strings longer than
/// their limit are truncated at a character boundary; the encoder never produces a frame the
/// decoder refuses.
Frame encodeMessage(const Message &message);
QByteArray encodeMessageBytes(const Message &message);

/// Decodes and validates a frame's payload. Errors say which message and field were wrong.
Result<Message> decodeMessage(const Frame &frame);

} // namespace hm::net
