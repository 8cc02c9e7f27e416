#include "hm/core/colour_classes.h"

#include "hm/core/field_model.h"

#include "xml_util.h"

#include <tinyxml2.h>

#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <optional>
#include <set>
#include <string>

namespace hm {

namespace {

constexpr std::uintmax_t kMaxFileBytes = 1u << 20;

std::optional<ColourClass> parseDisplay(const std::string &name, const char *text)
{
    // "#rrggbb" only: one spelling, so a class file diff shows real changes.
    if (!text || std::string(text).size() != 7 || text[0] != '#')
        return std::nullopt;
    unsigned r = 0, g = 0, b = 0;
    char tail = 0;
    if (std::sscanf(text + 1, "%2x%2x%2x%c", &r, &g, &b, &tail) != 3)
        return std::nullopt;
    ColourClass c;
    c.name = name;
    c.display_r = std::uint8_t(r);
    c.display_g = std::uint8_t(g);
    c.display_b = std::uint8_t(b);
    return c;
}

/// Well-formed UTF-8 (no overlong forms, surrogates or code points past U+10FFFF) without
/// control characters: a name is shown in menus and one-line messages, a newline would split one.
std::optional<std::string> nameProblem(const std::string &name)
{
    const std::size_t n = name.size();
    for (std::size_t i = 0; i < n;) {
        const unsigned char c = static_cast<unsigned char>(name[i]);
        if (c < 0x20 || c == 0x7f)
            return "holds control character " + std::to_string(int(c));
        if (c < 0x80) {
            ++i;
            continue;
        }
        const int length = c >= 0xc2 && c <= 0xdf ? 2 : c >= 0xe0 && c <= 0xef ? 3
                                                     : c >= 0xf0 && c <= 0xf4 ? 4 : 0;
        if (length == 0 || i + std::size_t(length) > n)
            return std::string("is not valid UTF-8");
        std::uint32_t code = c & (0x7f >> length);
        for (int k = 1; k < length; ++k) {
            const unsigned char t = static_cast<unsigned char>(name[i + std::size_t(k)]);
            if ((t & 0xc0) != 0x80)
                return std::string("is not valid UTF-8");
            code = code << 6 | (t & 0x3f);
        }
        const std::uint32_t min = length == 2 ? 0x80 : length == 3 ? 0x800 : 0x10000;
        if (code < min || code > 0x10ffff || (code >= 0xd800 && code <= 0xdfff))
            return std::string("is not valid UTF-8");
        if (code >= 0x80 && code <= 0x9f)
            return "holds control character " + std::to_string(code);
        i += std::size_t(length);
    }
    return std::nullopt;
}

/// The name for a message: control characters and invalid bytes as \xNN, so that the message
/// stays one readable line.
std::string printable(const std::string &name)
{
    std::string out;
    for (const char c : name) {
        const unsigned char u = static_cast<unsigned char>(c);
        if (u < 0x20 || u >= 0x7f) {
            char hex[5];
            std::snprintf(hex, sizeof hex, "\\x%02x", u);
            out += hex;
        } else {
            out += c;
        }
    }
    return out;
}

} // namespace

Result<ColourClasses> ColourClasses::load(const std::string &path)
{
    // Read whole (a class file is a few hundred bytes; 1 MB is far beyond any) and checked before
    // tinyxml2 parses it: a "&#0;" would otherwise cut a name short at the NUL.
    std::error_code ec;
    if (!std::filesystem::is_regular_file(path, ec))
        return makeError(path + ": not a regular file");
    if (std::filesystem::file_size(path, ec) > kMaxFileBytes)
        return makeError(path + ": more than " + std::to_string(kMaxFileBytes) +
                         " bytes; not a colour class file");
    std::ifstream in(path, std::ios::binary);
    const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    if (!in.good() && !in.eof())
        return makeError(path + ": cannot read the class file");
    tinyxml2::XMLDocument doc;
    if (std::optional<Error> error = xml::parseXml(path, text, doc))
        return std::move(*error);
    const tinyxml2::XMLElement *root = doc.RootElement();
    if (!root || std::string(root->Name()) != "hmanager-colour-classes")
        return makeError(path + ": root element is not <hmanager-colour-classes>");
    const int version = root->IntAttribute("version", -1);
    if (version != kVersion)
        return makeError(path + ":" + std::to_string(root->GetLineNum()) + ": version " +
                         std::to_string(version) + " is not supported (this build reads " +
                         std::to_string(kVersion) + ")");
    std::vector<ColourClass> list;
    for (const tinyxml2::XMLElement *e = root->FirstChildElement(); e; e = e->NextSiblingElement()) {
        const std::string where = path + ":" + std::to_string(e->GetLineNum()) + ": ";
        if (std::string(e->Name()) != "class")
            return makeError(where + "unexpected element <" + e->Name() + ">");
        const char *name = e->Attribute("name");
        if (!name || !*name)
            return makeError(where + "<class> is missing attribute 'name'");
        if (const std::optional<std::string> problem = nameProblem(name))
            return makeError(where + "<class> name '" + printable(name) + "' " + *problem +
                             " (names are UTF-8 without control characters)");
        auto c = parseDisplay(name, e->Attribute("display"));
        if (!c)
            return makeError(where + "<class name='" + name +
                             "'> needs display=\"#rrggbb\"");
        list.push_back(*c);
    }
    auto classes = fromList(std::move(list));
    if (!classes)
        return makeError(path + ": " + classes.message());
    return classes;
}

Result<ColourClasses> ColourClasses::standard()
{
    return load(resourceDir() + "/colour-classes.xml");
}

Result<ColourClasses> ColourClasses::fromList(std::vector<ColourClass> classes)
{
    if (classes.empty() || classes.front().name != "unknown")
        return makeError("the first colour class must be 'unknown' (id 0, unassigned cells)");
    if (int(classes.size()) > kMaxClasses)
        return makeError(std::to_string(classes.size()) + " colour classes, at most " +
                         std::to_string(kMaxClasses) + " are allowed");
    std::set<std::string> seen;
    for (const ColourClass &c : classes) {
        if (c.name.empty() || c.name.size() > 255)
            return makeError("a colour class name must have 1 to 255 characters");
        if (const std::optional<std::string> problem = nameProblem(c.name))
            return makeError("colour class name '" + printable(c.name) + "' " + *problem +
                             " (names are UTF-8 without control characters)");
        if (!seen.insert(c.name).second)
            return makeError("colour class '" + c.name + "' is listed twice");
    }
    ColourClasses out;
    out.m_classes = std::move(classes);
    return out;
}

std::optional<ClassId> ColourClasses::find(const std::string &name) const
{
    for (std::size_t i = 0; i < m_classes.size(); ++i)
        if (m_classes[i].name == name)
            return ClassId(i);
    return std::nullopt;
}

Result<ClassId> ColourClasses::require(const std::string &name) const
{
    if (auto id = find(name))
        return *id;
    return makeError("no colour class named '" + name + "'");
}

bool ColourClasses::operator==(const ColourClasses &other) const
{
    if (m_classes.size() != other.m_classes.size())
        return false;
    for (std::size_t i = 0; i < m_classes.size(); ++i) {
        const ColourClass &a = m_classes[i], &b = other.m_classes[i];
        if (a.name != b.name || a.display_r != b.display_r || a.display_g != b.display_g ||
            a.display_b != b.display_b)
            return false;
    }
    return true;
}

} // namespace hm
