#include "hm/net/frame_codec.h"

#include <array>
#include <cstring>

namespace hm::net {

namespace {

constexpr char kMagic[4] = {'H', 'M', 'R', 'P'};

/// CRC-32 (IEEE 802.3, reflected 0xEDB88320) tables for slicing by 8: table[0] is the classic
/// byte table, table[k][i] the CRC of byte i followed by k zero bytes. Eight bytes per step makes
/// the checksum of a 614 KB YUYV frame several times cheaper than byte by byte.
using CrcTables = std::array<std::array<std::uint32_t, 256>, 8>;

CrcTables makeCrcTables()
{
    CrcTables t{};
    for (std::uint32_t i = 0; i < 256; ++i) {
        std::uint32_t c = i;
        for (int k = 0; k < 8; ++k)
            c = (c & 1u) ? 0xEDB88320u ^ (c >> 1) : c >> 1;
        t[0][i] = c;
    }
    for (std::uint32_t i = 0; i < 256; ++i)
        for (std::size_t k = 1; k < 8; ++k)
            t[k][i] = (t[k - 1][i] >> 8) ^ t[0][t[k - 1][i] & 0xff];
    return t;
}

void putU16(char *p, std::uint16_t v)
{
    p[0] = char(v & 0xff);
    p[1] = char(v >> 8);
}

void putU32(char *p, std::uint32_t v)
{
    for (int i = 0; i < 4; ++i)
        p[i] = char((v >> (8 * i)) & 0xff);
}

std::uint16_t getU16(const char *p)
{
    return std::uint16_t(std::uint8_t(p[0]) | (std::uint8_t(p[1]) << 8));
}

std::uint32_t getU32(const char *p)
{
    std::uint32_t v = 0;
    for (int i = 0; i < 4; ++i)
        v |= std::uint32_t(std::uint8_t(p[i])) << (8 * i);
    return v;
}

} // namespace

std::uint32_t crc32(const char *data, std::size_t size)
{
    static const CrcTables t = makeCrcTables();
    const auto *p = reinterpret_cast<const unsigned char *>(data);
    std::uint32_t c = 0xFFFFFFFFu;
    while (size >= 8) {
        // Little-endian assembly of the next eight bytes, independent of the host's byte order.
        const std::uint32_t lo = c ^ (std::uint32_t(p[0]) | std::uint32_t(p[1]) << 8 |
                                      std::uint32_t(p[2]) << 16 | std::uint32_t(p[3]) << 24);
        const std::uint32_t hi = std::uint32_t(p[4]) | std::uint32_t(p[5]) << 8 |
                                 std::uint32_t(p[6]) << 16 | std::uint32_t(p[7]) << 24;
        c = t[7][lo & 0xff] ^ t[6][(lo >> 8) & 0xff] ^ t[5][(lo >> 16) & 0xff] ^ t[4][lo >> 24] ^
            t[3][hi & 0xff] ^ t[2][(hi >> 8) & 0xff] ^ t[1][(hi >> 16) & 0xff] ^ t[0][hi >> 24];
        p += 8;
        size -= 8;
    }
    while (size-- > 0)
        c = t[0][(c ^ *p++) & 0xff] ^ (c >> 8);
    return c ^ 0xFFFFFFFFu;
}

QByteArray encodeFrame(const Frame &frame)
{
    QByteArray out(kHeaderSize + frame.payload.size(), Qt::Uninitialized);
    char *p = out.data();
    std::memcpy(p, kMagic, 4);
    putU16(p + 4, kProtocolVersion);
    putU16(p + 6, frame.type);
    putU32(p + 8, std::uint32_t(frame.payload.size()));
    putU32(p + 12, crc32(frame.payload.constData(), std::size_t(frame.payload.size())));
    std::memcpy(p + kHeaderSize, frame.payload.constData(), std::size_t(frame.payload.size()));
    return out;
}

void FrameDecoder::feed(const QByteArray &bytes)
{
    if (!failed())
        m_buffer.append(bytes);
}

std::optional<Frame> FrameDecoder::next()
{
    if (failed() || m_buffer.size() < kHeaderSize)
        return std::nullopt;
    const char *p = m_buffer.constData();
    if (std::memcmp(p, kMagic, 4) != 0) {
        m_error = QStringLiteral("bad magic: not an hmanager robot protocol stream");
        return std::nullopt;
    }
    const std::uint16_t version = getU16(p + 4);
    if (version != kProtocolVersion) {
        m_error = QStringLiteral("protocol version %1, this side speaks %2").arg(version).arg(kProtocolVersion);
        return std::nullopt;
    }
    const std::uint32_t length = getU32(p + 8);
    if (length > m_max) {
        // Checked before buffering the payload: a hostile length cannot make us allocate.
        m_error = QStringLiteral("frame payload of %1 bytes exceeds the limit of %2").arg(length).arg(m_max);
        return std::nullopt;
    }
    if (std::uint32_t(m_buffer.size() - kHeaderSize) < length)
        return std::nullopt;
    Frame f;
    f.type = getU16(p + 6);
    f.payload = m_buffer.mid(kHeaderSize, int(length));
    if (crc32(f.payload.constData(), length) != getU32(p + 12)) {
        m_error = QStringLiteral("checksum mismatch in a frame of type %1").arg(f.type);
        return std::nullopt;
    }
    m_buffer.remove(0, kHeaderSize + int(length));
    return f;
}

} // namespace hm::net
