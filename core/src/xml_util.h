#pragma once

// Private helpers for hm_core's XML formats (not installed, not part of the API): exact
// locale-independent numbers, a strict attribute reader whose errors say file, line and element,
// tinyxml2 parse errors with their line. (The atomic file replace is hm/core/atomic_file.h.)

#include "hm/core/result.h"

#include <tinyxml2.h>

#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <optional>
#include <set>
#include <string>
#include <system_error>

namespace hm::xml {

// ---- numbers ------------------------------------------------------------------------------------

/// The shortest text that reads back to the same double (std::to_chars): exact round trip, and
/// independent of LC_NUMERIC (a Qt application sets it from the environment; "0,5" under a German
/// locale would otherwise be written).
inline std::string formatDouble(double value)
{
    char buffer[64];
    const auto result = std::to_chars(buffer, buffer + sizeof buffer, value);
    return std::string(buffer, result.ptr);
}

/// The whole text must be a finite number: "0,5", "1.5rad", " 1", "nan" and "inf" are refused.
inline bool parseDouble(const char *text, double &value)
{
    const char *end = text + std::strlen(text);
    const auto result = std::from_chars(text, end, value);
    return result.ec == std::errc() && result.ptr == end && std::isfinite(value);
}

inline bool parseInt(const char *text, int &value)
{
    const char *end = text + std::strlen(text);
    const auto result = std::from_chars(text, end, value);
    return result.ec == std::errc() && result.ptr == end;
}

// ---- errors -------------------------------------------------------------------------------------

/// "source:LINE: malformed XML: NAME (detail)" from a failed tinyxml2 parse.
inline Error malformedXmlError(const std::string &source, const tinyxml2::XMLDocument &doc)
{
    // ErrorStr() reads "Error=NAME ErrorID=N (0xN) Line number=L: detail"; keep only the detail.
    std::string detail = tinyxml2::XMLDocument::ErrorIDToName(doc.ErrorID());
    const std::string full = doc.ErrorStr() ? doc.ErrorStr() : "";
    const std::size_t colon = full.find(": ", full.find("Line number="));
    if (colon != std::string::npos)
        detail += " (" + full.substr(colon + 2) + ")";
    const std::string line = doc.ErrorLineNum() > 0 ? ":" + std::to_string(doc.ErrorLineNum()) : "";
    return makeError(source + line + ": malformed XML: " + detail);
}

inline std::string lineOf(const std::string &source, int line)
{
    return source + ":" + std::to_string(line) + ": ";
}

// ---- strict element reader ----------------------------------------------------------------------

/// Reads the attributes of one element and remembers which it consumed, so that finish() can
/// report a misspelt attribute ("fx" for "fx_px") instead of silently ignoring it. Every message
/// is "source:LINE: <element name='...'> what". Methods return an error or nothing, for HM_XML_TRY.
class ElementReader
{
public:
    ElementReader(const std::string &source, const tinyxml2::XMLElement *element)
        : m_source(source), m_element(element)
    {}

    const tinyxml2::XMLElement *element() const { return m_element; }
    int line() const { return m_element->GetLineNum(); }

    /// "<camera name='top'>": the element, with its identifying attribute when it has one.
    std::string describe() const
    {
        std::string text = std::string("<") + m_element->Name();
        if (const char *name = m_element->Attribute("name"))
            text += std::string(" name='") + name + "'";
        return text + ">";
    }

    Error error(const std::string &what) const { return errorAtLine(line(), what); }
    Error errorAtLine(int at_line, const std::string &what) const
    {
        return makeError(lineOf(m_source, at_line) + describe() + " " + what);
    }
    /// An error about one attribute's value, on the attribute's own line (tags may span lines).
    Error attributeError(const char *name, const std::string &what) const
    {
        const tinyxml2::XMLAttribute *attribute = m_element->FindAttribute(name);
        return errorAtLine(attribute ? attribute->GetLineNum() : line(), what);
    }

    bool has(const char *name) const { return m_element->Attribute(name) != nullptr; }

    const char *raw(const char *name)
    {
        m_used.insert(name);
        return m_element->Attribute(name);
    }

    std::optional<Error> text(const char *name, std::string &out)
    {
        const char *value = raw(name);
        if (!value)
            return missing(name);
        out = value;
        return std::nullopt;
    }

    std::optional<Error> nonEmptyText(const char *name, std::string &out)
    {
        if (std::optional<Error> error = text(name, out))
            return error;
        if (out.empty())
            return attributeError(name, std::string("has an empty attribute '") + name + "'");
        return std::nullopt;
    }

    std::optional<Error> number(const char *name, double &out)
    {
        const char *value = raw(name);
        if (!value)
            return missing(name);
        return numberFrom(name, value, out);
    }

    /// Leaves out unchanged when the attribute is absent.
    std::optional<Error> optionalNumber(const char *name, double &out)
    {
        const char *value = raw(name);
        return value ? numberFrom(name, value, out) : std::nullopt;
    }

    std::optional<Error> integer(const char *name, int &out)
    {
        const char *value = raw(name);
        if (!value)
            return missing(name);
        return integerFrom(name, value, out);
    }

    std::optional<Error> optionalInteger(const char *name, int &out)
    {
        const char *value = raw(name);
        return value ? integerFrom(name, value, out) : std::nullopt;
    }

    /// Unknown attributes are errors: a typo or a file of another format, never data to drop.
    std::optional<Error> finishAttributes() const
    {
        for (const tinyxml2::XMLAttribute *a = m_element->FirstAttribute(); a; a = a->Next())
            if (!m_used.count(a->Name()))
                return errorAtLine(a->GetLineNum(),
                                   std::string("has unknown attribute '") + a->Name() + "'");
        return std::nullopt;
    }

    /// Text inside an element-only element (<lens>12</lens>) would be data the reader ignores.
    std::optional<Error> noText() const
    {
        for (const tinyxml2::XMLNode *n = m_element->FirstChild(); n; n = n->NextSibling()) {
            const tinyxml2::XMLText *text = n->ToText();
            if (!text || !text->Value())
                continue;
            for (const char *c = text->Value(); *c; ++c)
                if (*c != ' ' && *c != '\t' && *c != '\n' && *c != '\r')
                    return errorAtLine(n->GetLineNum(), "holds unexpected text");
        }
        return std::nullopt;
    }

private:
    Error missing(const char *name) const
    {
        return error(std::string("is missing attribute '") + name + "'");
    }

    std::optional<Error> numberFrom(const char *name, const char *value, double &out) const
    {
        if (!parseDouble(value, out))
            return attributeError(name, std::string("attribute '") + name +
                                            "' is not a finite number: '" + value + "'");
        return std::nullopt;
    }

    std::optional<Error> integerFrom(const char *name, const char *value, int &out) const
    {
        if (!parseInt(value, out))
            return attributeError(name, std::string("attribute '") + name +
                                            "' is not an integer: '" + value + "'");
        return std::nullopt;
    }

    const std::string &m_source;
    const tinyxml2::XMLElement *m_element;
    std::set<std::string> m_used;
};

/// Returns the error of an expression yielding std::optional<Error> from the enclosing function.
#define HM_XML_TRY(expr)                                                                           \
    do {                                                                                           \
        if (std::optional<::hm::Error> hm_xml_try_error = (expr))                                  \
            return std::move(*hm_xml_try_error);                                                   \
    } while (false)


} // namespace hm::xml
