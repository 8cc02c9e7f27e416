#include "hm/agent/config_folder.h"

#include "hm/agent/sha256.h"
#include "xml_scan.h"

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <fstream>

#include <sys/stat.h>
#include <unistd.h>

namespace hm::agent {

namespace {

/// At most limit + 1 bytes of the file (one more tells that it is too large), or why not.
bool readFile(const std::string &path, std::size_t limit, std::string &bytes, std::string &error)
{
    std::ifstream in(path, std::ios::binary);
    if (!in) {
        error = "cannot read " + path + ": " + std::strerror(errno);
        return false;
    }
    bytes.resize(limit + 1);
    in.read(bytes.data(), std::streamsize(bytes.size()));
    bytes.resize(std::size_t(in.gcount()));
    if (bytes.size() > limit) {
        error = path + " is larger than the limit of " + std::to_string(limit) + " bytes";
        return false;
    }
    return true;
}

/// A `path` of docs/config.md's file references: relative, '/'-separated, no '..'.
bool safeRelative(const std::string &path)
{
    if (path.empty() || path.front() == '/' || path.find('\\') != std::string::npos ||
        path.find('\0') != std::string::npos)
        return false;
    std::size_t start = 0;
    while (start <= path.size()) {
        const std::size_t end = std::min(path.find('/', start), path.size());
        const std::string part = path.substr(start, end - start);
        if (part.empty() || part == "..")
            return false;
        start = end + 1;
    }
    return true;
}

std::string parentDir(const std::string &path)
{
    const auto slash = path.rfind('/');
    return slash == std::string::npos ? std::string(".") : path.substr(0, slash);
}

} // namespace

ConfigFolder::ConfigFolder(Options options) : m_options(std::move(options)) {}

std::string ConfigFolder::path() const { return m_options.dir + "/" + m_options.name; }

std::string ConfigFolder::lutPath() const
{
    return m_options.lut_out.empty() ? m_options.dir + "/active/lut.bin" : m_options.lut_out;
}

bool ConfigFolder::check()
{
    const std::string file = path();
    struct stat st {};
    std::string error;
    if (::stat(file.c_str(), &st) != 0) {
        error = file + " does not exist";
        m_statValid = false;
    } else {
        const std::int64_t mtime = std::int64_t(st.st_mtim.tv_sec) * 1000000000 + st.st_mtim.tv_nsec;
        // A push replaces the file by rename: a new inode even when size and mtime look alike.
        if (m_statValid && st.st_size == m_size && mtime == m_mtime_ns && st.st_ino == m_inode)
            return false;
        m_statValid = true;
        m_size = st.st_size;
        m_mtime_ns = mtime;
        m_inode = st.st_ino;
    }
    std::string bytes;
    if (error.empty() && !readFile(file, kMaxConfigBytes, bytes, error))
        m_statValid = false; // look again next time
    const std::string digest = error.empty() ? sha256Hex(bytes) : std::string();
    const std::string seen = error.empty() ? digest : error;
    if (seen == m_lastSeen)
        return false; // touched but the same bytes
    m_lastSeen = seen;

    std::string robotId;
    bool lutFailed = false;
    if (error.empty()) {
        // Only what the agent needs is read: the root element, its robot, and the <lut>
        // reference; the full schema is hmanager's business before it pushes.
        std::string why;
        auto elements = xml::scan(bytes, &why);
        const xml::Element *root = nullptr;
        const xml::Element *lut = nullptr;
        if (elements) {
            for (const auto &e : *elements) {
                if (!root)
                    root = &e;
                else if (e.name == "lut" && !lut)
                    lut = &e;
            }
        }
        if (!xml::looksLikeXml(bytes) || !elements) {
            error = file + ": not an XML file" + (why.empty() ? std::string() : " (" + why + ")");
        } else if (!root || root->name != "hmanager-config") {
            error = file + ": the root element is not <hmanager-config>";
        } else {
            auto robot = root->attributes.find("robot");
            if (robot != root->attributes.end())
                robotId = robot->second.substr(0, kMaxRobotIdBytes);
            if (lut) {
                auto p = lut->attributes.find("path");
                auto sha = lut->attributes.find("sha256");
                if (p == lut->attributes.end() || sha == lut->attributes.end())
                    error = file + ": <lut> needs path and sha256";
                else if ((error = installLut(p->second, sha->second)), !error.empty())
                    lutFailed = true;
            }
        }
    }
    if (lutFailed) {
        // The table may still be on its way (pushed after the configuration): look again.
        m_statValid = false;
        m_lastSeen.clear();
    }
    if (error.empty()) {
        m_status.loaded = true;
        m_status.digest = digest;
        m_status.robot_id = robotId;
        ++m_status.generation;
        m_status.error.clear();
        return true;
    }
    error = error.substr(0, kMaxTextBytes); // the previous configuration stays in use
    const bool changed = error != m_status.error;
    m_status.error = error;
    return changed;
}

std::string ConfigFolder::installLut(const std::string &relative, const std::string &sha256)
{
    if (!safeRelative(relative))
        return "<lut path=\"" + relative + "\"> is not a relative path inside " + m_options.dir;
    const std::string source = m_options.dir + "/" + relative;
    std::string bytes, error;
    if (!readFile(source, kMaxLutBytes, bytes, error))
        return "colour table: " + error;
    if (sha256Hex(bytes) != sha256)
        return "colour table " + source + " does not match the configuration's sha256 (a push in progress?)";
    // Written beside its destination and renamed over it, so vision code never reads half a table.
    const std::string out = lutPath();
    ::mkdir(parentDir(out).c_str(), 0755);
    const std::string temporary = out + ".tmp";
    {
        std::ofstream f(temporary, std::ios::binary | std::ios::trunc);
        f.write(bytes.data(), std::streamsize(bytes.size()));
        if (!f.flush())
            return "cannot write " + temporary;
    }
    if (std::rename(temporary.c_str(), out.c_str()) != 0) {
        const std::string why = std::strerror(errno);
        std::remove(temporary.c_str());
        return "cannot replace " + out + ": " + why;
    }
    return {};
}

} // namespace hm::agent
