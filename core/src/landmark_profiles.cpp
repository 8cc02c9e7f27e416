#include "hm/core/landmark_profiles.h"

#include "hm/core/field_model.h"

#include "xml_util.h"

#include <tinyxml2.h>

#include <charconv>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>

namespace hm {

namespace {

using tinyxml2::XMLElement;
using xml::ElementReader;

constexpr const char *kRootName = "hmanager-landmark-profiles";
// A team's file holds a handful of profiles (the shipped one 4); 64 is far beyond any, and keeps
// the recognition, which checks every candidate against every profile, bounded (5,000 took 48 s).
constexpr int kMaxProfiles = 64;
// A name is a label in menus and messages, copied into every candidate: 64 bytes say enough (a
// 50 MB name took 2.9 GB). The class list names at most a few classes of at most 255 bytes.
constexpr std::size_t kMaxNameBytes = 64;
constexpr std::size_t kMaxClassesBytes = 1024;
// The shipped file is 2 kB; 1 MB holds kMaxProfiles profiles with every limit many times over.
constexpr std::uintmax_t kMaxFileBytes = 1u << 20;

const std::vector<LandmarkQuantity> kGoalPost = {
    {"area_px", "px", false, "pixels of the post (after splitting it from the crossbar)"},
    {"width_px", "px", false, "width of the post across its principal axis"},
    {"height_px", "px", false, "length of the post along its principal axis"},
    {"aspect", "", false, "height over width"},
    {"fill_ratio", "", false, "pixels over the area of its axis-aligned rectangle"},
    {"lean_deg", "deg", false,
     "angle of the post's axis from the world's vertical (from the image's without a view)"},
    {"ground_below", "", false,
     "share of ground pixels (ground_classes: carpet or paint) in a band under the base"},
    {"base_below_border_px", "px", false, "base below the field border (image rows)"},
    {"base_below_horizon_px", "px", true, "base below the horizon (image rows)"},
    {"top_above_horizon_px", "px", true, "top above the horizon (image rows)"},
    {"size_ratio", "", true, "width over the width size_mm has at the base's distance"},
    {"aspect_share", "", true,
     "aspect over the aspect a size_mm wide, height_mm tall post standing at the base has in the "
     "image (a lower bound when the top is cut)"},
    {"distance_mm", "mm", true, "ground distance of the base"},
};

const std::vector<LandmarkQuantity> kBall = {
    {"area_px", "px", false, "pixels of the blob"},
    {"width_px", "px", false, "width of the bounding box"},
    {"height_px", "px", false, "height of the bounding box"},
    {"aspect", "", false, "height over width"},
    {"fill_ratio", "", false, "pixels over bounding-box area (pi/4 for a disc)"},
    {"field_around", "", false, "share of field pixels in a ring around the bounding box"},
    {"below_border_px", "px", false, "centre below the field border (image rows)"},
    {"below_horizon_px", "px", true, "lowest point below the horizon (image rows)"},
    {"size_ratio", "", true, "width over the width size_mm has at the ball's distance"},
    {"distance_mm", "mm", true, "ground distance of the lowest point"},
};

const std::vector<LandmarkQuantity> kFieldBorder = {
    {"points", "", false, "column samples on the line"},
    {"inlier_share", "", false, "share of the remaining border samples on the line"},
    {"length_px", "px", false, "extent of the samples along the line"},
    {"residual_px", "px", false, "RMS distance of the samples from the line"},
    {"above_share", "", false,
     "share of all border samples above the line (none for the field's real top edge: what "
     "stands on the carpet only pushes samples down)"},
    {"below_horizon_px", "px", true, "centre of the line below the horizon (image rows)"},
    {"angle_to_horizon_deg", "deg", true, "angle between the line and the horizon"},
};

const std::vector<LandmarkQuantity> kLCorner = {
    {"angle_deg", "deg", false, "angle between the two arms in the image"},
    {"arm_px", "px", false, "length of the shorter traced arm"},
    {"arm_bend_px", "px", false,
     "how far an arm's traced centre line bends within 40 px of the junction: the largest "
     "distance of its points there from the chord through the first and last of them, the "
     "larger of the two arms (paint lines are straight that near a corner; an arc of the "
     "centre circle is not)"},
    {"room_px", "px", false,
     "frame left behind the junction against either arm (where a T's through line would go on)"},
    {"field_around", "", false, "share of field among the non-paint pixels around the corner"},
    {"behind_field", "", false,
     "share of field behind each arm (where a T's through line would go on), the lower of two"},
    {"below_border_px", "px", false, "corner below the field border (image rows)"},
    {"below_horizon_px", "px", true, "corner below the horizon (image rows)"},
    {"ground_angle_deg", "deg", true, "angle between the arms on the ground"},
    {"arm_mm", "mm", true, "ground length of the shorter traced arm"},
    {"distance_mm", "mm", true, "ground distance of the corner"},
};

std::vector<std::string> splitWords(const std::string &text)
{
    std::vector<std::string> out;
    std::istringstream in(text);
    for (std::string word; in >> word;)
        out.push_back(word);
    return out;
}

Result<LandmarkProfile> readProfile(const std::string &source, const XMLElement *e)
{
    ElementReader r(source, e);
    LandmarkProfile p;
    p.line = e->GetLineNum();
    std::string kind, classes;
    HM_XML_TRY(r.nonEmptyText("name", p.name));
    if (p.name.size() > kMaxNameBytes)
        return r.attributeError("name", "name of " + std::to_string(p.name.size()) +
                                            " bytes is longer than " +
                                            std::to_string(kMaxNameBytes));
    HM_XML_TRY(r.nonEmptyText("kind", kind));
    const auto k = landmarkKindFromString(kind);
    if (!k)
        return r.attributeError("kind", "kind '" + kind +
                                            "' is not one of goal-post, ball, field-border, l-corner");
    p.kind = *k;
    HM_XML_TRY(r.nonEmptyText("classes", classes));
    if (classes.size() > kMaxClassesBytes)
        return r.attributeError("classes", "classes of " + std::to_string(classes.size()) +
                                               " bytes is longer than " +
                                               std::to_string(kMaxClassesBytes));
    p.classes = splitWords(classes);
    if (p.classes.empty())
        return r.attributeError("classes", "names no colour class");
    HM_XML_TRY(r.optionalNumber("size_mm", p.size_mm));
    if (p.size_mm < 0)
        return r.attributeError("size_mm", "size_mm must not be negative");
    HM_XML_TRY(r.optionalNumber("height_mm", p.height_mm));
    if (p.height_mm < 0)
        return r.attributeError("height_mm", "height_mm must not be negative");
    HM_XML_TRY(r.finishAttributes());
    HM_XML_TRY(r.noText());

    std::set<std::string> seen;
    for (const XMLElement *c = e->FirstChildElement(); c; c = c->NextSiblingElement()) {
        ElementReader lr(source, c);
        if (std::string(c->Name()) != "limit")
            return r.errorAtLine(c->GetLineNum(),
                                 std::string("holds unexpected element <") + c->Name() + ">");
        LandmarkLimit limit;
        limit.line = c->GetLineNum();
        HM_XML_TRY(lr.nonEmptyText("quantity", limit.quantity));
        if (!findLandmarkQuantity(p.kind, limit.quantity)) {
            std::string known;
            for (const LandmarkQuantity &q : landmarkQuantities(p.kind))
                known += std::string(known.empty() ? "" : ", ") + q.name;
            return lr.attributeError("quantity", "quantity '" + limit.quantity + "' is not measured on a " +
                                                     toString(p.kind) + " (known: " + known + ")");
        }
        if (!seen.insert(limit.quantity).second)
            return lr.error("bounds quantity '" + limit.quantity + "' a second time");
        double v = 0.0;
        if (lr.has("min")) {
            HM_XML_TRY(lr.number("min", v));
            limit.min = v;
        }
        if (lr.has("max")) {
            HM_XML_TRY(lr.number("max", v));
            limit.max = v;
        }
        if (!limit.min && !limit.max)
            return lr.error("needs min, max or both");
        if (limit.min && limit.max && *limit.min > *limit.max)
            return lr.error("min " + xml::formatDouble(*limit.min) + " is above max " +
                            xml::formatDouble(*limit.max));
        if (limit.quantity == "size_ratio" && p.size_mm <= 0)
            return lr.error("bounds size_ratio but <landmark name='" + p.name + "'> has no size_mm");
        if (limit.quantity == "aspect_share" && (p.size_mm <= 0 || p.height_mm <= 0))
            return lr.error("bounds aspect_share but <landmark name='" + p.name +
                            "'> lacks size_mm or height_mm");
        HM_XML_TRY(lr.finishAttributes());
        p.limits.push_back(limit);
    }
    return p;
}

} // namespace

std::string toString(LandmarkKind kind)
{
    switch (kind) {
    case LandmarkKind::GoalPost:
        return "goal-post";
    case LandmarkKind::Ball:
        return "ball";
    case LandmarkKind::FieldBorder:
        return "field-border";
    case LandmarkKind::LCorner:
        return "l-corner";
    }
    return "?";
}

std::optional<LandmarkKind> landmarkKindFromString(const std::string &name)
{
    for (LandmarkKind k : {LandmarkKind::GoalPost, LandmarkKind::Ball, LandmarkKind::FieldBorder,
                           LandmarkKind::LCorner})
        if (toString(k) == name)
            return k;
    return std::nullopt;
}

const std::vector<LandmarkQuantity> &landmarkQuantities(LandmarkKind kind)
{
    switch (kind) {
    case LandmarkKind::GoalPost:
        return kGoalPost;
    case LandmarkKind::Ball:
        return kBall;
    case LandmarkKind::FieldBorder:
        return kFieldBorder;
    case LandmarkKind::LCorner:
        break;
    }
    return kLCorner;
}

const LandmarkQuantity *findLandmarkQuantity(LandmarkKind kind, const std::string &name)
{
    for (const LandmarkQuantity &q : landmarkQuantities(kind))
        if (name == q.name)
            return &q;
    return nullptr;
}

const LandmarkLimit *LandmarkProfile::limit(const std::string &quantity) const
{
    for (const LandmarkLimit &l : limits)
        if (l.quantity == quantity)
            return &l;
    return nullptr;
}

Result<LandmarkProfiles> LandmarkProfiles::parse(const std::string &text, const std::string &source)
{
    tinyxml2::XMLDocument doc;
    if (std::optional<Error> error = xml::parseXml(source, text, doc))
        return std::move(*error);
    const XMLElement *root = doc.RootElement();
    if (!root || std::string(root->Name()) != kRootName)
        return makeError(source + ": root element is not <" + kRootName + ">");
    if (std::optional<Error> error = xml::secondRootError(source, root))
        return std::move(*error);
    ElementReader r(source, root);
    int version = 0;
    HM_XML_TRY(r.integer("version", version));
    if (version != kVersion)
        return r.attributeError("version", "version " + std::to_string(version) +
                                               " is not supported (this build reads " +
                                               std::to_string(kVersion) + ")");
    LandmarkProfiles out;
    out.m_source = source;
    HM_XML_TRY(r.nonEmptyText("field_class", out.m_field_class));
    std::string ground;
    if (r.has("ground_classes")) {
        HM_XML_TRY(r.nonEmptyText("ground_classes", ground));
        out.m_ground_classes = splitWords(ground);
    }
    if (out.m_ground_classes.empty())
        out.m_ground_classes = {out.m_field_class};
    HM_XML_TRY(r.finishAttributes());
    HM_XML_TRY(r.noText());
    std::set<std::string> names;
    for (const XMLElement *e = root->FirstChildElement(); e; e = e->NextSiblingElement()) {
        if (std::string(e->Name()) != "landmark")
            return r.errorAtLine(e->GetLineNum(),
                                 std::string("holds unexpected element <") + e->Name() + ">");
        if (out.m_profiles.size() >= std::size_t(kMaxProfiles))
            return makeError(xml::lineOf(source, e->GetLineNum()) + "more than " +
                             std::to_string(kMaxProfiles) + " <landmark> profiles in one file");
        auto p = readProfile(source, e);
        if (!p)
            return p.error();
        if (!names.insert(p->name).second)
            return makeError(xml::lineOf(source, p->line) + "<landmark name='" + p->name +
                             "'> is defined twice");
        out.m_profiles.push_back(std::move(*p));
    }
    if (out.m_profiles.empty())
        return makeError(xml::lineOf(source, root->GetLineNum()) + "<" + kRootName +
                         "> defines no landmark");
    return out;
}

Result<LandmarkProfiles> LandmarkProfiles::load(const std::string &path)
{
    std::error_code ec;
    if (!std::filesystem::is_regular_file(path, ec))
        return makeError(path + ": cannot open the landmark profiles: not a regular file");
    if (std::filesystem::file_size(path, ec) > kMaxFileBytes)
        return makeError(path + ": more than " + std::to_string(kMaxFileBytes) +
                         " bytes; not a landmark profiles file");
    std::ifstream in(path, std::ios::binary);
    if (!in)
        return makeError(path + ": cannot open the landmark profiles");
    std::ostringstream text;
    text << in.rdbuf();
    return parse(text.str(), path);
}

Result<LandmarkProfiles> LandmarkProfiles::standard()
{
    return load(resourceDir() + "/landmark-profiles.xml");
}

namespace {

std::string joinWords(const std::vector<std::string> &words)
{
    std::string out;
    for (const std::string &w : words)
        out += (out.empty() ? "" : " ") + w;
    return out;
}

void setNumber(XMLElement *e, const char *name, double value)
{
    e->SetAttribute(name, xml::formatDouble(value).c_str());
}

/// The line of a reader's message "SOURCE:LINE: ...", 0 when it names none.
int messageLine(const std::string &message, const std::string &source)
{
    const std::string prefix = source + ":";
    if (message.compare(0, prefix.size(), prefix) != 0)
        return 0;
    int line = 0;
    const char *begin = message.c_str() + prefix.size();
    const auto result = std::from_chars(begin, message.c_str() + message.size(), line);
    return result.ec == std::errc() && *result.ptr == ':' ? line : 0;
}

/// "[landmark 'post', limit 'aspect']" when the line of the generated document holds a limit:
/// the reader's <limit> messages do not say whose limit they are, which an editor has to show.
std::string limitContext(const std::string &generated, int line)
{
    tinyxml2::XMLDocument doc;
    if (line <= 0 || doc.Parse(generated.c_str(), generated.size()) != tinyxml2::XML_SUCCESS ||
        !doc.RootElement())
        return {};
    for (const XMLElement *e = doc.RootElement()->FirstChildElement(); e; e = e->NextSiblingElement()) {
        int index = 0;
        for (const XMLElement *c = e->FirstChildElement(); c; c = c->NextSiblingElement()) {
            ++index;
            if (c->GetLineNum() != line)
                continue;
            const char *name = e->Attribute("name");
            const char *quantity = c->Attribute("quantity");
            const std::string which = quantity && *quantity ? std::string("'") + quantity + "'"
                                                            : std::to_string(index);
            return std::string(" [landmark '") + (name ? name : "") + "', limit " + which + "]";
        }
    }
    return {};
}

} // namespace

std::string LandmarkProfiles::toXml() const
{
    tinyxml2::XMLDocument doc;
    doc.InsertEndChild(doc.NewDeclaration());
    doc.InsertEndChild(doc.NewComment(
        " Landmark profiles (format: docs/colour.md, schema: landmark-profiles.xsd) "));
    XMLElement *root = doc.NewElement(kRootName);
    doc.InsertEndChild(root);
    root->SetAttribute("version", kVersion);
    root->SetAttribute("field_class", m_field_class.c_str());
    if (!m_ground_classes.empty())
        root->SetAttribute("ground_classes", joinWords(m_ground_classes).c_str());
    // The schema's attribute order, profiles and limits in their order: same profiles, same bytes.
    for (const LandmarkProfile &p : m_profiles) {
        XMLElement *e = root->InsertNewChildElement("landmark");
        e->SetAttribute("name", p.name.c_str());
        e->SetAttribute("kind", hm::toString(p.kind).c_str());
        e->SetAttribute("classes", joinWords(p.classes).c_str());
        // 0 is "unknown", the reader's default; anything else (a negative value too, for the
        // reader to refuse) is written.
        if (p.size_mm != 0.0)
            setNumber(e, "size_mm", p.size_mm);
        if (p.height_mm != 0.0)
            setNumber(e, "height_mm", p.height_mm);
        for (const LandmarkLimit &l : p.limits) {
            XMLElement *c = e->InsertNewChildElement("limit");
            c->SetAttribute("quantity", l.quantity.c_str());
            if (l.min)
                setNumber(c, "min", *l.min);
            if (l.max)
                setNumber(c, "max", *l.max);
        }
    }
    tinyxml2::XMLPrinter printer;
    doc.Print(&printer);
    return std::string(printer.CStr());
}

Result<LandmarkProfiles> LandmarkProfiles::fromParts(std::string field_class,
                                                     std::vector<std::string> ground_classes,
                                                     std::vector<LandmarkProfile> profiles,
                                                     const std::string &source)
{
    // One set of checks: what the reader refuses in a file is refused here, in its words.
    LandmarkProfiles draft;
    draft.m_source = source;
    draft.m_field_class = std::move(field_class);
    draft.m_ground_classes = std::move(ground_classes);
    draft.m_profiles = std::move(profiles);
    const std::string generated = draft.toXml();
    Result<LandmarkProfiles> back = parse(generated, source);
    if (!back)
        return makeError(back.message() +
                         limitContext(generated, messageLine(back.message(), source)));
    return back;
}

Status LandmarkProfiles::checkClasses(const ColourClasses &classes) const
{
    if (!classes.find(m_field_class))
        return makeError(m_source + ": field_class '" + m_field_class +
                         "' is not a class of the colour table");
    for (const std::string &c : m_ground_classes)
        if (!classes.find(c))
            return makeError(m_source + ": ground class '" + c + "' is not a class of the colour table");
    for (const LandmarkProfile &p : m_profiles)
        for (const std::string &c : p.classes)
            if (!classes.find(c) || c == classes.at(kUnknownClass).name)
                return makeError(xml::lineOf(m_source, p.line) + "<landmark name='" + p.name +
                                 "'> class '" + c + "' is not a class of the colour table");
    return Status::success();
}

} // namespace hm
