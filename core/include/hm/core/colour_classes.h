#pragma once

#include "hm/core/result.h"

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace hm {

/// Index of a colour class in a ColourClasses list; what a lookup-table cell holds.
using ClassId = std::uint8_t;
/// Cells nobody assigned, and pixels that match no class.
constexpr ClassId kUnknownClass = 0;

struct ColourClass {
    std::string name;
    std::uint8_t display_r = 0; ///< colour the class is drawn in on an overlay
    std::uint8_t display_g = 0;
    std::uint8_t display_b = 0;
};

/// The colour classes of a lookup table (field, line, goal, ball, team colours, ...), read from a
/// class file (resources/colour-classes.xml, format in docs/colour.md), never hard-coded. Class 0
/// is always "unknown".
class ColourClasses
{
public:
    static constexpr int kVersion = 1;
    /// At most this many classes: ids must fit a cell byte and leave room for the RLE format.
    static constexpr int kMaxClasses = 64;

    /// Reads and validates a class file. Errors name the file and line.
    static Result<ColourClasses> load(const std::string &path);
    /// resourceDir()/colour-classes.xml.
    static Result<ColourClasses> standard();
    /// Validates a list built in memory (names unique, non-empty, "unknown" first, count limit).
    static Result<ColourClasses> fromList(std::vector<ColourClass> classes);

    int size() const { return int(m_classes.size()); }
    const ColourClass &at(ClassId id) const { return m_classes.at(id); }
    const std::vector<ColourClass> &classes() const { return m_classes; }
    std::optional<ClassId> find(const std::string &name) const;
    /// find() or an error naming the missing class.
    Result<ClassId> require(const std::string &name) const;

    bool operator==(const ColourClasses &other) const;
    bool operator!=(const ColourClasses &other) const { return !(*this == other); }

private:
    std::vector<ColourClass> m_classes;
};

} // namespace hm
