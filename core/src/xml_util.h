#pragma once

// Private helpers for hm_core's XML formats (not installed, not part of the API): exact
// locale-independent numbers, a strict attribute reader whose errors say file, line and element,
// tinyxml2 parse errors with their line. (The atomic file replace is hm/core/atomic_file.h.)

#include "hm/core/result.h"

#include <tinyxml2.h>

#include <algorithm>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstdlib>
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

// ---- bounded, linear parsing --------------------------------------------------------------------

/// At most this many attributes on one element: the widest element of our formats has 26 (a
/// <distortion>); tinyxml2 checks each new attribute against all before it, so its parse is
/// quadratic in their count (200,000 on one element took 84 s). Checked before tinyxml2 parses.
constexpr int kMaxAttributesPerElement = 100;

/// A character XML 1.0 does not allow, even as a reference: a NUL (&#0;) would cut a file name
/// short where tinyxml2 hands out C strings, and the other controls have no place in our files.
inline bool isForbiddenXmlChar(unsigned long c)
{
    return (c < 0x20 && c != '\t' && c != '\n' && c != '\r') || (c >= 0xD800 && c <= 0xDFFF) ||
           c == 0xFFFE || c == 0xFFFF || c > 0x10FFFF;
}

/// One linear pass over the text before tinyxml2 sees it: refuses more than
/// kMaxAttributesPerElement attributes on an element, and control characters, literal or as
/// character references, outside comments and CDATA. "source:LINE: what" on failure.
inline std::optional<Error> checkXmlText(const std::string &source, const std::string &text)
{
    const std::size_t n = text.size();
    int line = 1;
    auto fail = [&](const std::string &what) { return makeError(lineOf(source, line) + what); };
    // Skips to just past `end`, counting lines; false when the text ends first.
    auto skipPast = [&](std::size_t &i, const char *end) {
        const std::size_t at = text.find(end, i);
        const std::size_t stop = at == std::string::npos ? n : at + std::strlen(end);
        for (; i < stop; ++i)
            line += text[i] == '\n';
        return at != std::string::npos;
    };
    for (std::size_t i = 0; i < n;) {
        const unsigned char c = static_cast<unsigned char>(text[i]);
        if (c == '<' && text.compare(i, 4, "<!--") == 0) {
            skipPast(i, "-->");
        } else if (c == '<' && text.compare(i, 9, "<![CDATA[") == 0) {
            skipPast(i, "]]>");
        } else if (c == '<' && i + 1 < n && text[i + 1] != '/' && text[i + 1] != '?' &&
                   text[i + 1] != '!') {
            // A start tag: each '=' outside quotes begins an attribute.
            const int tag_line = line;
            int attributes = 0;
            char quote = 0;
            for (++i; i < n && (quote || text[i] != '>'); ++i) {
                const char t = text[i];
                line += t == '\n';
                if (quote && t == quote)
                    quote = 0;
                else if (!quote && (t == '"' || t == '\''))
                    quote = t;
                else if (!quote && t == '=' && ++attributes > kMaxAttributesPerElement)
                    return makeError(lineOf(source, tag_line) + "an element has more than " +
                                     std::to_string(kMaxAttributesPerElement) +
                                     " attributes (the limit of every hmanager format)");
                else if (isForbiddenXmlChar(static_cast<unsigned char>(t)))
                    return fail("control character " + std::to_string(int(t)) + " in a tag");
                else if (t == '&' && text.compare(i, 2, "&#") == 0) {
                    const std::size_t semi = text.find(';', i);
                    const bool hex = i + 2 < n && (text[i + 2] == 'x' || text[i + 2] == 'X');
                    if (semi != std::string::npos && semi - i < 12) {
                        const unsigned long value = std::strtoul(
                            text.substr(i + (hex ? 3 : 2), semi - i - (hex ? 3 : 2)).c_str(),
                            nullptr, hex ? 16 : 10);
                        if (isForbiddenXmlChar(value))
                            return fail("character reference " + text.substr(i, semi - i + 1) +
                                        " names a control character XML does not allow");
                    }
                }
            }
        } else {
            if (isForbiddenXmlChar(c))
                return fail("control character " + std::to_string(int(c)) +
                            " (XML does not allow it)");
            if (c == '&' && text.compare(i, 2, "&#") == 0) {
                const std::size_t semi = text.find(';', i);
                const bool hex = i + 2 < n && (text[i + 2] == 'x' || text[i + 2] == 'X');
                if (semi != std::string::npos && semi - i < 12) {
                    const unsigned long value =
                        std::strtoul(text.substr(i + (hex ? 3 : 2), semi - i - (hex ? 3 : 2)).c_str(),
                                     nullptr, hex ? 16 : 10);
                    if (isForbiddenXmlChar(value))
                        return fail("character reference " + text.substr(i, semi - i + 1) +
                                    " names a control character XML does not allow");
                }
            }
            line += c == '\n';
            ++i;
        }
    }
    return std::nullopt;
}

/// checkXmlText, then tinyxml2's parse; its errors as malformedXmlError.
inline std::optional<Error> parseXml(const std::string &source, const std::string &text,
                                     tinyxml2::XMLDocument &doc)
{
    if (std::optional<Error> error = checkXmlText(source, text))
        return error;
    if (doc.Parse(text.data(), text.size()) != tinyxml2::XML_SUCCESS)
        return malformedXmlError(source, doc);
    return std::nullopt;
}

/// A second element after the root (tinyxml2 accepts it) would be data a reader ignores.
inline std::optional<Error> secondRootError(const std::string &source,
                                            const tinyxml2::XMLElement *root)
{
    if (const tinyxml2::XMLElement *second = root ? root->NextSiblingElement() : nullptr)
        return makeError(lineOf(source, second->GetLineNum()) + "second root element <" +
                         second->Name() + ">");
    return std::nullopt;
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
        // At most 64 bytes of it: a message must stay a line even for a megabyte of name.
        if (const char *name = m_element->Attribute("name")) {
            const std::string shown(name, std::min<std::size_t>(std::strlen(name), 64));
            text += " name='" + shown + (shown.size() < std::strlen(name) ? "...'" : "'");
        }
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
