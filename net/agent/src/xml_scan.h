#pragma once

// The few start tags the agent reads from its XML files (link lengths, the configuration's root
// and <lut>): element names and attributes, comments, declarations and text skipped. Not an XML
// parser: enough for files our own writers produce, and bounded by the caller's size limit.

#include <map>
#include <optional>
#include <string>
#include <vector>

namespace hm::agent::xml {

struct Element {
    std::string name;
    std::map<std::string, std::string> attributes; ///< values with the five entities decoded
    int line = 1;
};

/// Start (and empty) tags in document order; empty when a tag is not closed or is malformed.
std::optional<std::vector<Element>> scan(const std::string &text, std::string *error = nullptr);

/// Whether the bytes look like XML at all: after a byte-order mark and white space, a '<'.
bool looksLikeXml(const std::string &text);

} // namespace hm::agent::xml
