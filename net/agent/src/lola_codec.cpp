#include "hm/agent/lola_codec.h"

#ifndef MSGPACK_NO_BOOST
#define MSGPACK_NO_BOOST 1
#endif
#include <msgpack.hpp>

#include <cmath>
#include <cstring>

namespace hm::agent {

namespace {

constexpr const char *kJointNames[kJointCount] = {
    "HeadYaw", "HeadPitch",
    "LShoulderPitch", "LShoulderRoll", "LElbowYaw", "LElbowRoll", "LWristYaw",
    "LHipYawPitch", "LHipRoll", "LHipPitch", "LKneePitch", "LAnklePitch", "LAnkleRoll",
    "RHipRoll", "RHipPitch", "RKneePitch", "RAnklePitch", "RAnkleRoll",
    "RShoulderPitch", "RShoulderRoll", "RElbowYaw", "RElbowRoll", "RWristYaw",
    "LHand", "RHand"};

/// Limits of one sensor packet: LoLA's largest array has 25 entries, its map about a dozen keys,
/// its strings (RobotConfig) a few dozen bytes, nesting two levels.
msgpack::unpack_limit lolaLimits() { return msgpack::unpack_limit(64, 32, 256, 256, 16, 4); }

/// A MessagePack float 32 (0xca, big-endian bits). msgpack-cxx's pack_float writes an integral
/// value (0.0, 1.0) as an integer, and LoLA takes floats: so the bytes are written here.
void packFloat32(msgpack::sbuffer &buffer, double v)
{
    const float f = float(v);
    std::uint32_t bits = 0;
    static_assert(sizeof bits == sizeof f);
    std::memcpy(&bits, &f, sizeof bits);
    const char bytes[5] = {char(0xca), char(bits >> 24), char((bits >> 16) & 0xff), char((bits >> 8) & 0xff),
                           char(bits & 0xff)};
    buffer.write(bytes, sizeof bytes);
}

void packJoints(msgpack::sbuffer &buffer, msgpack::packer<msgpack::sbuffer> &pk, const char *key,
                const JointArray &values)
{
    pk.pack(std::string(key));
    pk.pack_array(std::uint32_t(kJointCount));
    for (double v : values)
        packFloat32(buffer, v); // LoLA's values are single precision
}

Bytes packTwo(const JointArray &position, const JointArray &stiffness)
{
    msgpack::sbuffer buffer;
    msgpack::packer<msgpack::sbuffer> pk(&buffer);
    pk.pack_map(2);
    packJoints(buffer, pk, "Position", position);
    packJoints(buffer, pk, "Stiffness", stiffness);
    const auto *p = reinterpret_cast<const std::uint8_t *>(buffer.data());
    return Bytes(p, p + buffer.size());
}

std::optional<double> number(const msgpack::object &o)
{
    switch (o.type) {
    case msgpack::type::FLOAT32:
    case msgpack::type::FLOAT64:
        return std::isfinite(o.via.f64) ? std::optional<double>(o.via.f64) : std::nullopt;
    case msgpack::type::POSITIVE_INTEGER:
        return double(o.via.u64);
    case msgpack::type::NEGATIVE_INTEGER:
        return double(o.via.i64);
    default:
        return std::nullopt;
    }
}

Result<JointArray> jointArray(const msgpack::object &o, const std::string &key)
{
    if (o.type != msgpack::type::ARRAY || o.via.array.size != kJointCount)
        return makeError("LoLA '" + key + "' is not an array of " + std::to_string(kJointCount) + " values");
    JointArray values{};
    for (std::size_t i = 0; i < kJointCount; ++i) {
        const auto v = number(o.via.array.ptr[i]);
        if (!v)
            return makeError("LoLA '" + key + "' [" + std::to_string(i) + "] is not a finite number");
        values[i] = *v;
    }
    return values;
}

Result<LolaSensors> fromObject(const msgpack::object &o)
{
    if (o.type != msgpack::type::MAP)
        return makeError("LoLA packet is not a map");
    LolaSensors s;
    bool havePosition = false, haveStiffness = false;
    for (std::uint32_t i = 0; i < o.via.map.size; ++i) {
        const msgpack::object &key = o.via.map.ptr[i].key;
        if (key.type != msgpack::type::STR)
            return makeError("LoLA packet has a key that is not a string");
        const std::string name(key.via.str.ptr, key.via.str.size);
        if (name == "Position" || name == "Stiffness") {
            auto values = jointArray(o.via.map.ptr[i].val, name);
            if (!values)
                return values.error();
            (name == "Position" ? s.position_rad : s.stiffness) = *values;
            (name == "Position" ? havePosition : haveStiffness) = true;
        }
    }
    if (!havePosition || !haveStiffness)
        return makeError("LoLA packet lacks 'Position' or 'Stiffness'");
    return s;
}

} // namespace

const char *jointName(std::size_t joint) { return joint < kJointCount ? kJointNames[joint] : "?"; }

Bytes packActuators(const LolaActuators &a) { return packTwo(a.position_rad, a.stiffness); }
Bytes packSensors(const LolaSensors &s) { return packTwo(s.position_rad, s.stiffness); }

Result<LolaSensors> unpackJointMap(const std::uint8_t *data, std::size_t size)
{
    if (size > kMaxLolaPacketBytes)
        return makeError("LoLA packet of " + std::to_string(size) + " bytes exceeds " +
                         std::to_string(kMaxLolaPacketBytes));
    try {
        std::size_t offset = 0;
        msgpack::object_handle oh = msgpack::unpack(reinterpret_cast<const char *>(data), size, offset,
                                                    nullptr, nullptr, lolaLimits());
        if (offset != size)
            return makeError("LoLA packet has " + std::to_string(size - offset) + " bytes after its map");
        return fromObject(oh.get());
    } catch (const std::exception &e) {
        return makeError(std::string("LoLA packet is not MessagePack: ") + e.what());
    }
}

struct LolaStreamReader::Impl {
    std::unique_ptr<msgpack::unpacker> unpacker;
    std::optional<std::string> pendingError;

    void reset()
    {
        unpacker = std::make_unique<msgpack::unpacker>(nullptr, // copy every string: nothing refers into the buffer
                                                       nullptr, MSGPACK_UNPACKER_INIT_BUFFER_SIZE,
                                                       lolaLimits());
    }
};

LolaStreamReader::LolaStreamReader() : m_impl(std::make_unique<Impl>()) { m_impl->reset(); }
LolaStreamReader::~LolaStreamReader() = default;
LolaStreamReader::LolaStreamReader(LolaStreamReader &&) noexcept = default;
LolaStreamReader &LolaStreamReader::operator=(LolaStreamReader &&) noexcept = default;

void LolaStreamReader::feed(const std::uint8_t *data, std::size_t size)
{
    if (m_impl->unpacker->nonparsed_size() + size > kMaxLolaPacketBytes) {
        // No packet is this long: what is buffered is no packet's beginning.
        m_impl->pendingError = "LoLA stream holds " + std::to_string(m_impl->unpacker->nonparsed_size() + size) +
                               " bytes without a complete packet; dropped";
        m_impl->reset();
        if (size > kMaxLolaPacketBytes)
            return;
    }
    m_impl->unpacker->reserve_buffer(size);
    std::memcpy(m_impl->unpacker->buffer(), data, size);
    m_impl->unpacker->buffer_consumed(size);
}

std::optional<Result<LolaSensors>> LolaStreamReader::next()
{
    if (m_impl->pendingError) {
        Error e{*m_impl->pendingError};
        m_impl->pendingError.reset();
        return Result<LolaSensors>(e);
    }
    try {
        msgpack::object_handle oh;
        if (!m_impl->unpacker->next(oh))
            return std::nullopt;
        return fromObject(oh.get());
    } catch (const std::exception &e) {
        m_impl->reset(); // the unpacker's state is undefined after a parse error
        return Result<LolaSensors>(makeError(std::string("LoLA packet is not MessagePack: ") + e.what()));
    }
}

} // namespace hm::agent
