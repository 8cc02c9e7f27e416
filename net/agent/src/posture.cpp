#include "hm/agent/posture.h"

#include <array>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <iterator>
#include <optional>

namespace hm::agent {

namespace {

constexpr std::size_t kMaxPostureBytes = 64 * 1024;

/// Value of attr="..." inside one element's text, if present.
std::optional<std::string> attribute(const std::string &element, const std::string &attr)
{
    std::size_t at = 0;
    while ((at = element.find(attr + "=\"", at)) != std::string::npos) {
        // Whole attribute names only: "position_rad" must not match inside "xposition_rad".
        if (at > 0 && element[at - 1] != ' ' && element[at - 1] != '\t' && element[at - 1] != '\n') {
            at += attr.size();
            continue;
        }
        const std::size_t begin = at + attr.size() + 2;
        const std::size_t end = element.find('"', begin);
        if (end == std::string::npos)
            return std::nullopt;
        return element.substr(begin, end - begin);
    }
    return std::nullopt;
}

std::optional<double> parseNumber(const std::string &s)
{
    if (s.empty())
        return std::nullopt;
    char *end = nullptr;
    const double v = std::strtod(s.c_str(), &end);
    if (end != s.c_str() + s.size() || !std::isfinite(v))
        return std::nullopt;
    return v;
}

} // namespace

Result<Posture> parsePosture(const std::string &xml)
{
    if (xml.size() > kMaxPostureBytes)
        return makeError("posture file exceeds " + std::to_string(kMaxPostureBytes) + " bytes");
    if (xml.find("<posture") == std::string::npos)
        return makeError("no <posture> element");
    Posture p;
    std::array<bool, kJointCount> seen{};
    std::size_t at = 0;
    while ((at = xml.find("<joint", at)) != std::string::npos) {
        const std::size_t end = xml.find('>', at);
        if (end == std::string::npos)
            return makeError("unterminated <joint> element");
        const std::string element = xml.substr(at, end - at);
        at = end;
        const auto name = attribute(element, "name");
        const auto position = attribute(element, "position_rad");
        const auto stiffness = attribute(element, "stiffness");
        if (!name || !position || !stiffness)
            return makeError("a <joint> lacks name, position_rad or stiffness");
        std::size_t joint = 0;
        while (joint < kJointCount && *name != jointName(joint))
            ++joint;
        if (joint == kJointCount)
            return makeError("unknown joint '" + *name + "'");
        if (seen[joint])
            return makeError("joint '" + *name + "' given twice");
        const auto pos = parseNumber(*position);
        const auto stiff = parseNumber(*stiffness);
        if (!pos || std::abs(*pos) > 3.2)
            return makeError("joint '" + *name + "': position_rad '" + *position + "' is not an angle");
        if (!stiff || *stiff < 0.0 || *stiff > 1.0)
            return makeError("joint '" + *name + "': stiffness '" + *stiffness + "' outside 0..1");
        seen[joint] = true;
        p.position_rad[joint] = *pos;
        p.stiffness[joint] = *stiff;
    }
    for (std::size_t j = 0; j < kJointCount; ++j)
        if (!seen[j])
            return makeError(std::string("joint '") + jointName(j) + "' is missing");
    return p;
}

Result<Posture> loadPosture(const std::string &path)
{
    std::ifstream in(path, std::ios::binary);
    if (!in)
        return makeError("cannot open posture file " + path);
    std::string xml;
    xml.resize(kMaxPostureBytes + 1);
    in.read(xml.data(), std::streamsize(xml.size()));
    xml.resize(std::size_t(in.gcount()));
    auto p = parsePosture(xml);
    if (!p)
        return makeError(path + ": " + p.message());
    return p;
}

} // namespace hm::agent
