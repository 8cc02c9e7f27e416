#pragma once

// LoLA's MessagePack layout, both directions. LoLA (the Nao V6's low-level interface) sends one
// map per 12 ms cycle with the sensor values ("Position", "Stiffness", ... arrays indexed as
// joints.h) and takes one map of actuator values back. MessagePack goes through msgpack-cxx
// (header-only) with tight unpack limits, so that a damaged packet costs bounded memory.

#include "hm/agent/joints.h"
#include "hm/agent/protocol.h"
#include "hm/core/result.h"

#include <memory>
#include <optional>
#include <string>

namespace hm::agent {

/// What the agent reads from a sensor packet. Keys it does not use are skipped.
struct LolaSensors {
    JointArray position_rad{};
    JointArray stiffness{};
};

/// What the agent sends every cycle: a target position and a stiffness (0..1) per joint.
struct LolaActuators {
    JointArray position_rad{};
    JointArray stiffness{};
};

/// Largest packet LoLA sends (about 900 bytes); a stream holding more unparsed bytes than this
/// bound is dropped rather than buffered on.
constexpr std::size_t kMaxLolaPacketBytes = 16 * 1024;

/// MessagePack map of actuator values, as LoLA takes it.
Bytes packActuators(const LolaActuators &actuators);
/// Same layout for sensor values (the fake LoLA peer of the tests speaks it).
Bytes packSensors(const LolaSensors &sensors);
/// Reads a sensor map (or an actuator map: the same two arrays) from one MessagePack object's
/// bytes; refuses anything but a map with 25 finite numbers under "Position" and "Stiffness".
Result<LolaSensors> unpackJointMap(const std::uint8_t *data, std::size_t size);

/// Incremental reader of LoLA's byte stream: one complete MessagePack object per packet. A
/// malformed object is reported and skipped; unparseable bytes drop the buffered rest (the next
/// packet starts afresh), so one bad packet never stops the cycle.
class LolaStreamReader
{
public:
    LolaStreamReader();
    ~LolaStreamReader();
    LolaStreamReader(LolaStreamReader &&) noexcept;
    LolaStreamReader &operator=(LolaStreamReader &&) noexcept;

    void feed(const std::uint8_t *data, std::size_t size);
    /// The next packet: its joint values, or why it was refused; empty when more bytes are needed.
    std::optional<Result<LolaSensors>> next();

private:
    struct Impl;
    std::unique_ptr<Impl> m_impl;
};

} // namespace hm::agent
