#pragma once

#include <QByteArray>
#include <QString>

#include <cstdint>
#include <optional>

namespace hm::net {

/// One frame of the robot protocol (docs/protocol.md): a 16-byte header, little-endian,
///   magic "HMRP" | version u16 | type u16 | payload length u32 | CRC-32 of the payload u32
/// followed by the payload. The codec is the only place that knows this layout; client and server
/// both use it.
struct Frame {
    std::uint16_t type = 0;
    QByteArray payload;
};

constexpr std::uint16_t kProtocolVersion = 1;
constexpr int kHeaderSize = 16;
/// Hard limit on a payload: a 1280x960 YUYV image with its metadata fits with room to spare.
/// Anything larger is refused before a byte of it is buffered.
constexpr std::uint32_t kMaxPayloadBytes = 4u * 1024u * 1024u;

std::uint32_t crc32(const char *data, std::size_t size);

QByteArray encodeFrame(const Frame &frame);

/// Incremental decoder for a byte stream. Feed it what the socket delivered; take frames out.
/// After an error the stream is unusable (the connection must be closed) and error() says why.
class FrameDecoder
{
public:
    explicit FrameDecoder(std::uint32_t max_payload = kMaxPayloadBytes) : m_max(max_payload) {}

    void feed(const QByteArray &bytes);
    /// Next complete frame, if any. Empty when more bytes are needed or after an error.
    std::optional<Frame> next();

    bool failed() const { return !m_error.isEmpty(); }
    const QString &error() const { return m_error; }
    /// Bytes received but not yet returned as frames.
    int buffered() const { return m_buffer.size(); }

private:
    QByteArray m_buffer;
    QString m_error;
    std::uint32_t m_max;
};

} // namespace hm::net
