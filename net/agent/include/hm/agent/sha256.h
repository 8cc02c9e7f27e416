#pragma once

// SHA-256 (FIPS 180-4) of our own, a hundred lines with the standard library only, so that the
// agent reports a configuration's digest as the protocol wants without linking a crypto library.
// tests/agent/test_agent_config.cpp checks it against core's on lengths around every block edge.

#include <array>
#include <cstddef>
#include <cstdint>
#include <string>

namespace hm::agent {

class Sha256
{
public:
    Sha256() { reset(); }
    void reset();
    void update(const void *data, std::size_t size);
    std::array<std::uint8_t, 32> finish();

private:
    void block(const std::uint8_t *p);

    std::array<std::uint32_t, 8> m_h{};
    std::array<std::uint8_t, 64> m_buffer{};
    std::size_t m_used = 0;
    std::uint64_t m_total = 0;
};

/// Lower-case hex digest of the bytes, as ConfigStatus and docs/config.md's sha256 attributes.
std::string sha256Hex(const void *data, std::size_t size);
inline std::string sha256Hex(const std::string &bytes) { return sha256Hex(bytes.data(), bytes.size()); }

} // namespace hm::agent
