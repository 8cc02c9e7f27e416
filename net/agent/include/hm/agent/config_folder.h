#pragma once

// The robot's configuration module: DIR/config.xml as `push` deploys it, reloaded when it
// changes, and the colour table it names copied to a fixed path for the team's own vision code.

#include "hm/agent/protocol.h"

#include <cstdint>
#include <string>
#include <sys/types.h>

namespace hm::agent {

class ConfigFolder
{
public:
    static constexpr std::size_t kMaxConfigBytes = 16u * 1024u * 1024u;
    static constexpr std::size_t kMaxLutBytes = 64u * 1024u * 1024u;

    struct Options {
        std::string dir;                  ///< where `push` puts the configuration
        std::string name = "config.xml";
        /// Where the colour table of the loaded configuration is copied; empty: DIR/active/lut.bin.
        std::string lut_out;
    };

    explicit ConfigFolder(Options options);

    /// Looks at the file (cheap when its size, mtime and inode did not change) and loads it when
    /// its bytes changed. True when the status changed: a load, or a failed attempt.
    bool check();
    const ConfigStatus &status() const { return m_status; }
    std::string path() const;
    std::string lutPath() const;

private:
    /// Copies DIR/<lut path> to lutPath() after checking its digest; empty on success.
    std::string installLut(const std::string &relative, const std::string &sha256);

    Options m_options;
    ConfigStatus m_status;
    std::string m_lastSeen; ///< digest (or error) of the bytes last looked at
    bool m_statValid = false;
    off_t m_size = -1;
    std::int64_t m_mtime_ns = -1;
    ino_t m_inode = 0;
};

} // namespace hm::agent
