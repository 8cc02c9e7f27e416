#include "hm/core/colour_classes.h"

#include "hm/core/field_model.h"

#include <tinyxml2.h>

#include <cstdio>
#include <set>

namespace hm {

namespace {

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

} // namespace

Result<ColourClasses> ColourClasses::load(const std::string &path)
{
    tinyxml2::XMLDocument doc;
    if (doc.LoadFile(path.c_str()) != tinyxml2::XML_SUCCESS)
        return makeError(path + ":" + std::to_string(doc.ErrorLineNum()) + ": " +
                         (doc.ErrorStr() ? doc.ErrorStr() : "cannot read the class file"));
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
