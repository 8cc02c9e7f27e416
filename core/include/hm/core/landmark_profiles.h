#pragma once

#include "hm/core/colour_classes.h"
#include "hm/core/result.h"

#include <optional>
#include <string>
#include <vector>

namespace hm {

/// What a landmark profile describes (docs/colour.md). The recogniser for each kind is in
/// landmarks.h; the quantities it measures are listed by landmarkQuantities().
enum class LandmarkKind { GoalPost, Ball, FieldBorder, LCorner };

std::string toString(LandmarkKind kind);
std::optional<LandmarkKind> landmarkKindFromString(const std::string &name);

/// A quantity measured on a candidate, which a profile may bound.
struct LandmarkQuantity {
    const char *name;
    const char *unit; ///< "px", "mm", "deg", "" for ratios and counts
    /// Needs the camera view (head angles): horizon, ground distance, expected size. Without a
    /// view a limit on it is skipped and the candidate says so.
    bool needs_view;
    const char *meaning;
};

/// The quantities a kind's recogniser measures, in the order it reports them.
const std::vector<LandmarkQuantity> &landmarkQuantities(LandmarkKind kind);
const LandmarkQuantity *findLandmarkQuantity(LandmarkKind kind, const std::string &name);

/// One bound of a profile: quantity within [min, max] (either side may be open).
struct LandmarkLimit {
    std::string quantity;
    std::optional<double> min;
    std::optional<double> max;
    int line = 0; ///< where it was read, for messages
};

/// One landmark: its colour classes (a blob is a connected set of pixels of any of them, so a
/// black-and-white ball is one blob) and the limits its candidates must meet.
struct LandmarkProfile {
    std::string name;
    LandmarkKind kind = LandmarkKind::GoalPost;
    std::vector<std::string> classes;
    /// Physical width (post diameter, ball diameter), for the size_ratio quantity; 0 = unknown.
    double size_mm = 0.0;
    /// Physical height (a goal post up to the crossbar), for the aspect_share quantity; 0 = unknown.
    double height_mm = 0.0;
    std::vector<LandmarkLimit> limits;
    int line = 0;

    const LandmarkLimit *limit(const std::string &quantity) const;
};

/// The landmark profiles file (resources/landmark-profiles.xml, schema
/// resources/landmark-profiles.xsd, format in docs/colour.md).
class LandmarkProfiles
{
public:
    static constexpr int kVersion = 1;

    /// Errors are "FILE:LINE: <element name='...'> what".
    static Result<LandmarkProfiles> load(const std::string &path);
    static Result<LandmarkProfiles> parse(const std::string &xml, const std::string &source);
    /// resourceDir()/landmark-profiles.xml.
    static Result<LandmarkProfiles> standard();
    /// Profiles from edited values (an editor's), checked exactly as a file is: they are written
    /// with toXml() and read back with parse(source), so the messages are the reader's, naming a
    /// line of that generated document. A message about a limit ends with "[landmark 'NAME',
    /// limit 'QUANTITY']" so an editor can say which row is wrong. An empty ground_classes means
    /// the field class alone, as in a file.
    static Result<LandmarkProfiles> fromParts(std::string field_class,
                                              std::vector<std::string> ground_classes,
                                              std::vector<LandmarkProfile> profiles,
                                              const std::string &source);

    /// The profiles as a profiles file: one element per line, attributes and elements in a fixed
    /// order, numbers in their shortest exact form, so the same profiles give the same bytes and
    /// parse() reads them back unchanged (but for the line numbers). Valid against the schema
    /// when the profiles are valid (a parse() or fromParts() result always is).
    std::string toXml() const;

    const std::string &source() const { return m_source; }
    /// The colour class of the carpet, for the field_around quantities.
    const std::string &fieldClass() const { return m_field_class; }
    /// What the ground is made of (carpet and paint: a goal post stands on the goal line), for
    /// ground_below. Defaults to the field class alone.
    const std::vector<std::string> &groundClasses() const { return m_ground_classes; }
    const std::vector<LandmarkProfile> &profiles() const { return m_profiles; }

    /// Every class a profile names must exist in the table's classes; the error names the line.
    Status checkClasses(const ColourClasses &classes) const;

private:
    std::string m_source;
    std::string m_field_class = "field";
    std::vector<std::string> m_ground_classes;
    std::vector<LandmarkProfile> m_profiles;
};

} // namespace hm
