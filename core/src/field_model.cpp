#include "hm/core/field_model.h"

#include "hm/core/units.h"

#include <tinyxml2.h>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <initializer_list>
#include <limits>
#include <optional>
#include <set>
#include <string_view>
#include <system_error>

namespace hm {

namespace {

constexpr int kFormatVersion = 1;
constexpr const char *kRootName = "hmanager-field";

// Points closer than this are the same point when deriving junctions. Field files are written in
// whole millimetres, so 1 mm separates "meant to meet" from "merely close".
constexpr double kJunctionTolerance_mm = 1.0;
// Arms closer than this angle are one arm (two lines leaving a point along the same direction).
const double kSameArmCos = std::cos(degToRad(1.0));

// Step between samples when clipping a line against the image in visibleFrom().
constexpr double kVisibilityStep_mm = 20.0;
// Bisection steps refining each clipped end: 20 mm / 2^10 is well below a millimetre.
constexpr int kClipBisections = 10;

// Where the ray o + t d (d a unit vector) meets a circle: t at entry and exit, false if it misses.
bool rayCircle(const Eigen::Vector2d &o, const Eigen::Vector2d &d, const Eigen::Vector2d &centre,
               double radius, double &t_in, double &t_out)
{
    const Eigen::Vector2d f = o - centre;
    const double b = f.dot(d);
    const double disc = b * b - (f.squaredNorm() - radius * radius);
    if (disc < 0.0)
        return false;
    const double sq = std::sqrt(disc);
    t_in = -b - sq;
    t_out = -b + sq;
    return true;
}

double cross2(const Eigen::Vector2d &a, const Eigen::Vector2d &b)
{
    return a.x() * b.y() - a.y() * b.x();
}

Eigen::Vector2d perp(const Eigen::Vector2d &v)
{
    return {-v.y(), v.x()};
}

// Signed distance to an axis-aligned box centred at the origin, given the point's per-axis
// excess over the half extents (|q| - h). Exact inside and outside.
double boxSignedDistance(double excess_a, double excess_b)
{
    const double oa = std::max(excess_a, 0.0);
    const double ob = std::max(excess_b, 0.0);
    const double outside = std::sqrt(oa * oa + ob * ob);
    const double inside = std::min(std::max(excess_a, excess_b), 0.0);
    return outside + inside;
}

// Everything needed to report "file:line: what" while reading one file.
class FieldReader
{
public:
    explicit FieldReader(std::string path) : m_path(std::move(path)) {}

    Error fail(int line, const std::string &what) const
    {
        if (line > 0)
            return makeError(m_path + ":" + std::to_string(line) + ": " + what);
        return makeError(m_path + ": " + what);
    }

    // "<line> 'centre-line'" or just "<line>" when the name itself is what is missing.
    static std::string describe(const tinyxml2::XMLElement &e)
    {
        std::string d = std::string("<") + e.Name() + ">";
        if (const char *name = e.Attribute("name"); name && *name)
            d += std::string(" '") + name + "'";
        return d;
    }

    // Refuses attributes outside the allowed set: a typo ("radius" for "radius_mm") would
    // otherwise silently fall back to nothing and be reported as a missing attribute elsewhere,
    // or worse, be ignored.
    std::optional<Error> checkAttributes(const tinyxml2::XMLElement &e,
                                         std::initializer_list<std::string_view> allowed) const
    {
        for (const tinyxml2::XMLAttribute *a = e.FirstAttribute(); a; a = a->Next()) {
            const std::string_view n = a->Name();
            if (std::find(allowed.begin(), allowed.end(), n) == allowed.end())
                return fail(e.GetLineNum(),
                            describe(e) + " has unknown attribute '" + std::string(n) + "'");
        }
        return std::nullopt;
    }

    std::optional<Error> readString(const tinyxml2::XMLElement &e, const char *attr,
                                    std::string &out) const
    {
        const char *v = e.Attribute(attr);
        if (!v)
            return fail(e.GetLineNum(), describe(e) + " is missing attribute '" + attr + "'");
        if (!*v)
            return fail(e.GetLineNum(), describe(e) + " has an empty attribute '" + attr + "'");
        out = v;
        return std::nullopt;
    }

    // Numbers are parsed with from_chars: locale independent (a GUI process may run under a
    // locale with a decimal comma) and strict about trailing garbage, unlike sscanf.
    std::optional<Error> readNumber(const tinyxml2::XMLElement &e, const char *attr,
                                    double &out) const
    {
        const char *v = e.Attribute(attr);
        if (!v)
            return fail(e.GetLineNum(), describe(e) + " is missing attribute '" + attr + "'");
        std::string_view s(v);
        while (!s.empty() && (s.front() == ' ' || s.front() == '\t'))
            s.remove_prefix(1);
        while (!s.empty() && (s.back() == ' ' || s.back() == '\t'))
            s.remove_suffix(1);
        if (!s.empty() && s.front() == '+')
            s.remove_prefix(1);
        double value = 0.0;
        const auto [end, ec] = std::from_chars(s.data(), s.data() + s.size(), value);
        if (s.empty() || ec != std::errc() || end != s.data() + s.size() || !std::isfinite(value))
            return fail(e.GetLineNum(), describe(e) + " attribute '" + attr +
                                            "' is not a finite number: '" + v + "'");
        out = value;
        return std::nullopt;
    }

    std::optional<Error> readPoint(const tinyxml2::XMLElement &e, const char *ax, const char *ay,
                                   Eigen::Vector2d &out) const
    {
        double x = 0.0;
        double y = 0.0;
        if (auto err = readNumber(e, ax, x))
            return err;
        if (auto err = readNumber(e, ay, y))
            return err;
        out = {x, y};
        return std::nullopt;
    }

    std::optional<Error> readPositive(const tinyxml2::XMLElement &e, const char *attr,
                                      double &out, bool allow_zero = false) const
    {
        if (auto err = readNumber(e, attr, out))
            return err;
        if (out < 0.0 || (!allow_zero && out == 0.0))
            return fail(e.GetLineNum(), describe(e) + " attribute '" + attr + "' must be " +
                                            (allow_zero ? "zero or positive" : "positive") +
                                            ", got " + e.Attribute(attr));
        return std::nullopt;
    }

    // Colour names the rules use for goals and team markers, or #rrggbb. Stored as BGR.
    std::optional<Error> readColour(const tinyxml2::XMLElement &e, const char *attr,
                                    Eigen::Vector3d &bgr) const
    {
        std::string v;
        if (auto err = readString(e, attr, v))
            return err;
        struct Named {
            const char *name;
            double b, g, r;
        };
        static const Named kNamed[] = {
            {"white", 255, 255, 255}, {"yellow", 0, 255, 255},    {"blue", 255, 0, 0},
            {"sky-blue", 235, 206, 135}, {"red", 0, 0, 255},      {"black", 0, 0, 0},
        };
        for (const Named &n : kNamed) {
            if (v == n.name) {
                bgr = {n.b, n.g, n.r};
                return std::nullopt;
            }
        }
        if (v.size() == 7 && v[0] == '#') {
            unsigned int rgb = 0;
            const auto [end, ec] = std::from_chars(v.data() + 1, v.data() + 7, rgb, 16);
            if (ec == std::errc() && end == v.data() + 7) {
                bgr = {double(rgb & 0xff), double((rgb >> 8) & 0xff), double((rgb >> 16) & 0xff)};
                return std::nullopt;
            }
        }
        return fail(e.GetLineNum(), describe(e) + " attribute '" + attr + "' is not a colour: '" +
                                        v + "' (use white, yellow, blue, sky-blue, red, black "
                                            "or #rrggbb)");
    }

private:
    std::string m_path;
};

} // namespace

std::string toString(JunctionType type)
{
    switch (type) {
    case JunctionType::L:
        return "L";
    case JunctionType::T:
        return "T";
    case JunctionType::X:
        return "X";
    }
    return "?";
}

Result<FieldModel> FieldModel::load(const std::string &path)
{
    const FieldReader reader(path);

    // Check the file first so a missing preset reads "no such file", not an XML error code.
    std::error_code ec;
    const auto status = std::filesystem::status(path, ec);
    if (ec || !std::filesystem::exists(status))
        return reader.fail(0, "cannot open field file: no such file");
    if (!std::filesystem::is_regular_file(status))
        return reader.fail(0, "cannot open field file: not a regular file");

    tinyxml2::XMLDocument doc;
    if (doc.LoadFile(path.c_str()) != tinyxml2::XML_SUCCESS) {
        if (doc.ErrorID() == tinyxml2::XML_ERROR_EMPTY_DOCUMENT)
            return reader.fail(0, "the field file is empty");
        // ErrorStr() repeats the error name and line; keep only its detail after "Line number=N: ".
        std::string detail = doc.ErrorStr() ? doc.ErrorStr() : "";
        if (const auto at = detail.find("Line number="); at != std::string::npos) {
            const auto colon = detail.find(": ", at);
            detail = colon == std::string::npos ? std::string() : detail.substr(colon + 2);
        }
        return reader.fail(doc.ErrorLineNum(), std::string("malformed XML (") + doc.ErrorName() +
                                                   ")" + (detail.empty() ? "" : ": " + detail));
    }

    const tinyxml2::XMLElement *root = doc.RootElement();
    if (!root)
        return reader.fail(0, "the field file has no root element");
    if (std::string_view(root->Name()) != kRootName)
        return reader.fail(root->GetLineNum(), std::string("root element is <") + root->Name() +
                                                   ">, expected <" + kRootName +
                                                   ">: not a field file");

    // The version is checked before anything else is read: a newer file is refused whole.
    const char *version = root->Attribute("version");
    if (!version)
        return reader.fail(root->GetLineNum(),
                           std::string("<") + kRootName + "> is missing attribute 'version'");
    if (std::string_view(version) != std::to_string(kFormatVersion))
        return reader.fail(root->GetLineNum(),
                           std::string("unsupported field file version '") + version +
                               "' (this hmanager reads version " +
                               std::to_string(kFormatVersion) + ")");

    FieldModel field;
    if (auto err = reader.checkAttributes(*root, {"version", "name", "length_mm", "width_mm",
                                                  "line_width_mm", "border_mm"}))
        return *err;
    if (auto err = reader.readString(*root, "name", field.m_name))
        return *err;
    if (auto err = reader.readPositive(*root, "length_mm", field.m_length_mm))
        return *err;
    if (auto err = reader.readPositive(*root, "width_mm", field.m_width_mm))
        return *err;
    if (auto err = reader.readPositive(*root, "line_width_mm", field.m_line_width_mm))
        return *err;
    if (auto err = reader.readPositive(*root, "border_mm", field.m_border_mm, true))
        return *err;

    // Names identify elements in junctions, crossings and the UI, so they must be unique.
    std::set<std::string> names;
    auto claimName = [&](const tinyxml2::XMLElement &e,
                         const std::string &name) -> std::optional<Error> {
        if (!names.insert(name).second)
            return reader.fail(e.GetLineNum(), FieldReader::describe(e) +
                                                   ": the name is already used by another element");
        return std::nullopt;
    };

    for (const tinyxml2::XMLElement *e = root->FirstChildElement(); e;
         e = e->NextSiblingElement()) {
        const std::string_view tag = e->Name();
        if (tag == "line") {
            FieldLine line;
            if (auto err = reader.checkAttributes(*e, {"name", "x1", "y1", "x2", "y2"}))
                return *err;
            if (auto err = reader.readString(*e, "name", line.name))
                return *err;
            if (auto err = reader.readPoint(*e, "x1", "y1", line.a))
                return *err;
            if (auto err = reader.readPoint(*e, "x2", "y2", line.b))
                return *err;
            if ((line.b - line.a).norm() < kJunctionTolerance_mm)
                return reader.fail(e->GetLineNum(), FieldReader::describe(*e) +
                                                        " has (almost) coinciding endpoints");
            if (auto err = claimName(*e, line.name))
                return *err;
            field.m_lines.push_back(std::move(line));
        } else if (tag == "circle") {
            FieldCircle circle;
            if (auto err = reader.checkAttributes(*e, {"name", "x", "y", "radius_mm"}))
                return *err;
            if (auto err = reader.readString(*e, "name", circle.name))
                return *err;
            if (auto err = reader.readPoint(*e, "x", "y", circle.centre))
                return *err;
            if (auto err = reader.readPositive(*e, "radius_mm", circle.radius_mm))
                return *err;
            if (auto err = claimName(*e, circle.name))
                return *err;
            field.m_circles.push_back(std::move(circle));
        } else if (tag == "mark") {
            FieldMark mark;
            if (auto err = reader.checkAttributes(*e, {"name", "x", "y", "size_mm"}))
                return *err;
            if (auto err = reader.readString(*e, "name", mark.name))
                return *err;
            if (auto err = reader.readPoint(*e, "x", "y", mark.centre))
                return *err;
            if (auto err = reader.readPositive(*e, "size_mm", mark.size_mm))
                return *err;
            if (auto err = claimName(*e, mark.name))
                return *err;
            field.m_marks.push_back(std::move(mark));
        } else if (tag == "goal") {
            Goal goal;
            if (auto err = reader.checkAttributes(
                    *e, {"name", "left_x", "left_y", "right_x", "right_y", "post_diameter_mm",
                         "height_mm", "depth_mm", "colour"}))
                return *err;
            if (auto err = reader.readString(*e, "name", goal.name))
                return *err;
            if (auto err = reader.readPoint(*e, "left_x", "left_y", goal.left_post))
                return *err;
            if (auto err = reader.readPoint(*e, "right_x", "right_y", goal.right_post))
                return *err;
            if (auto err = reader.readPositive(*e, "post_diameter_mm", goal.post_diameter_mm))
                return *err;
            if (auto err = reader.readPositive(*e, "height_mm", goal.height_mm))
                return *err;
            if (auto err = reader.readPositive(*e, "depth_mm", goal.depth_mm, true))
                return *err;
            if (auto err = reader.readColour(*e, "colour", goal.colour_bgr))
                return *err;
            if ((goal.left_post - goal.right_post).norm() <= goal.post_diameter_mm)
                return reader.fail(e->GetLineNum(), FieldReader::describe(*e) +
                                                        ": the posts overlap");
            if (auto err = claimName(*e, goal.name))
                return *err;
            field.m_goals.push_back(std::move(goal));
        } else {
            return reader.fail(e->GetLineNum(),
                               std::string("unknown element <") + e->Name() + "> in <" +
                                   kRootName + "> (expected line, circle, mark or goal)");
        }
    }

    if (field.m_lines.empty())
        return reader.fail(root->GetLineNum(), "the field has no <line> elements");

    field.deriveJunctions();
    return field;
}

Result<FieldModel> FieldModel::preset(const std::string &name)
{
    // Preset names are file stems, never paths: refuse anything that could walk out of fields/.
    const bool plain = !name.empty() && std::all_of(name.begin(), name.end(), [](char c) {
        return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') ||
               c == '-' || c == '_';
    });
    if (!plain)
        return makeError("invalid field preset name '" + name +
                         "' (use a name such as spl2012 or spl2020)");

    const std::string path = resourceDir() + "/fields/" + name + ".xml";
    std::error_code ec;
    if (!std::filesystem::is_regular_file(path, ec))
        return makeError("unknown field preset '" + name + "': no file " + path +
                         " (set HMANAGER_RESOURCES to the resources folder if it lives "
                         "elsewhere)");
    return load(path);
}

double FieldModel::signedDistanceToPaint(const Eigen::Vector2d &p) const
{
    // Called per pixel by the renderer: plain loops over the primitives, no allocation.
    const double hw = 0.5 * m_line_width_mm;
    double best = std::numeric_limits<double>::infinity();

    // The box distance is never below the larger of its two per-axis excesses, so a primitive
    // whose bound already exceeds the best so far is skipped before its square root.
    auto consider = [&best](double excess_a, double excess_b) {
        if (std::max(excess_a, excess_b) < best)
            best = std::min(best, boxSignedDistance(excess_a, excess_b));
    };

    for (const FieldLine &line : m_lines) {
        const Eigen::Vector2d d = line.b - line.a;
        const Eigen::Vector2d q = p - 0.5 * (line.a + line.b);
        // Square caps: the paint extends half a width past each endpoint, so two lines meeting
        // at a corner leave no notch. Axis-parallel lines (all of an SPL field) skip the norm.
        if (d.x() == 0.0) {
            consider(std::abs(q.y()) - (0.5 * std::abs(d.y()) + hw), std::abs(q.x()) - hw);
        } else if (d.y() == 0.0) {
            consider(std::abs(q.x()) - (0.5 * std::abs(d.x()) + hw), std::abs(q.y()) - hw);
        } else {
            const double len = d.norm();
            const Eigen::Vector2d u = d / len;
            consider(std::abs(q.dot(u)) - (0.5 * len + hw), std::abs(cross2(u, q)) - hw);
        }
    }

    for (const FieldCircle &circle : m_circles)
        best = std::min(best, std::abs((p - circle.centre).norm() - circle.radius_mm) - hw);

    for (const FieldMark &mark : m_marks) {
        const Eigen::Vector2d q = (p - mark.centre).cwiseAbs();
        const double half = 0.5 * mark.size_mm;
        consider(q.x() - half, q.y() - hw); // bar along x
        consider(q.x() - hw, q.y() - half); // bar along y
    }
    return best;
}

bool FieldModel::onCarpet(const Eigen::Vector2d &p) const
{
    return std::abs(p.x()) <= 0.5 * m_length_mm + m_border_mm &&
           std::abs(p.y()) <= 0.5 * m_width_mm + m_border_mm;
}

std::vector<LineCrossing> FieldModel::crossingsAlongBearing(const Placement &placement,
                                                            double bearing_rad,
                                                            double max_distance_mm) const
{
    std::vector<LineCrossing> crossings;
    const Eigen::Vector2d o(placement.x_mm, placement.y_mm);
    const double angle = placement.heading_rad + bearing_rad;
    const Eigen::Vector2d d(std::cos(angle), std::sin(angle));

    for (const FieldLine &line : m_lines) {
        const Eigen::Vector2d e = line.b - line.a;
        const double len = e.norm();
        const double denom = cross2(d, e);
        // A ray running along a line never "crosses" it at a defined distance.
        if (std::abs(denom) < 1e-9 * len)
            continue;
        const Eigen::Vector2d w = line.a - o;
        const double t = cross2(w, e) / denom;
        const double s = cross2(w, d) / denom;
        if (t < 0.0 || t > max_distance_mm || s < 0.0 || s > 1.0)
            continue;
        const double c = std::min(1.0, std::abs(d.dot(e / len)));
        crossings.push_back({line.name, t, std::acos(c)});
    }

    for (const FieldCircle &circle : m_circles) {
        double roots[2];
        if (!rayCircle(o, d, circle.centre, circle.radius_mm, roots[0], roots[1]))
            continue;
        for (int i = 0; i < (roots[1] > roots[0] ? 2 : 1); ++i) {
            const double t = roots[i];
            if (t < 0.0 || t > max_distance_mm)
                continue;
            const Eigen::Vector2d n = (o + t * d - circle.centre) / circle.radius_mm;
            // Angle to the tangent: pi/2 when the ray runs along the radius.
            const double c = std::min(1.0, std::abs(d.dot(n)));
            crossings.push_back({circle.name, t, std::asin(c)});
        }
    }

    std::sort(crossings.begin(), crossings.end(),
              [](const LineCrossing &x, const LineCrossing &y) {
                  return x.distance_mm < y.distance_mm;
              });
    return crossings;
}

std::vector<PaintStrip> FieldModel::paintStrips() const
{
    std::vector<PaintStrip> strips;
    for (const FieldLine &line : m_lines)
        strips.push_back({line.name, line.a, line.b});
    const double hw = 0.5 * m_line_width_mm;
    for (const FieldMark &m : m_marks) {
        const double h = std::max(0.0, 0.5 * m.size_mm - hw);
        strips.push_back({m.name, m.centre - Eigen::Vector2d(h, 0), m.centre + Eigen::Vector2d(h, 0)});
        strips.push_back({m.name, m.centre - Eigen::Vector2d(0, h), m.centre + Eigen::Vector2d(0, h)});
    }
    return strips;
}

std::vector<PaintSpan> FieldModel::paintAlongBearing(const Placement &placement, double bearing_rad,
                                                     double max_distance_mm) const
{
    std::vector<PaintSpan> spans;
    const Eigen::Vector2d o(placement.x_mm, placement.y_mm);
    const double angle = placement.heading_rad + bearing_rad;
    const Eigen::Vector2d d(std::cos(angle), std::sin(angle));
    const double hw = 0.5 * m_line_width_mm;
    auto keep = [&](const std::string &name, double from, double to) {
        from = std::max(from, 0.0);
        to = std::min(to, max_distance_mm);
        if (from <= to)
            spans.push_back({name, from, to});
    };
    // A painted strip from a to b, square caps: a box of half extents |b - a| / 2 + hw and hw
    // (slab method in the box's frame).
    auto strip = [&](const std::string &name, const Eigen::Vector2d &a, const Eigen::Vector2d &b) {
        const Eigen::Vector2d e = b - a;
        const double len = e.norm();
        // A zero-length strip is still a square of paint a line width across (a small mark).
        const Eigen::Vector2d u = len > 0.0 ? Eigen::Vector2d(e / len) : Eigen::Vector2d(1.0, 0.0);
        const Eigen::Vector2d v(-u.y(), u.x());
        const Eigen::Vector2d f = o - 0.5 * (a + b);
        const double origin[2] = {f.dot(u), f.dot(v)};
        const double dir[2] = {d.dot(u), d.dot(v)};
        const double half[2] = {0.5 * len + hw, hw};
        double lo = -std::numeric_limits<double>::infinity(), hi = std::numeric_limits<double>::infinity();
        for (int k = 0; k < 2; ++k) {
            if (std::abs(dir[k]) < 1e-12) {
                if (std::abs(origin[k]) > half[k])
                    return;
                continue;
            }
            double t1 = (-half[k] - origin[k]) / dir[k], t2 = (half[k] - origin[k]) / dir[k];
            if (t1 > t2)
                std::swap(t1, t2);
            lo = std::max(lo, t1);
            hi = std::min(hi, t2);
        }
        if (lo <= hi)
            keep(name, lo, hi);
    };
    for (const PaintStrip &p : paintStrips())
        strip(p.element, p.a, p.b);
    for (const FieldCircle &circle : m_circles) {
        // The ring between radius - hw and radius + hw: the outer disc's chord less the inner's.
        double o_in, o_out, i_in, i_out;
        if (!rayCircle(o, d, circle.centre, circle.radius_mm + hw, o_in, o_out))
            continue;
        if (circle.radius_mm <= hw || !rayCircle(o, d, circle.centre, circle.radius_mm - hw, i_in, i_out) ||
            !(i_out > i_in)) { // no hole on the ray: it misses the hole, or the ring is a disc
            keep(circle.name, o_in, o_out);
        } else {
            keep(circle.name, o_in, i_in);
            keep(circle.name, i_out, o_out);
        }
    }
    std::sort(spans.begin(), spans.end(),
              [](const PaintSpan &x, const PaintSpan &y) { return x.from_mm < y.from_mm; });
    return spans;
}

VisibleElements FieldModel::visibleFrom(const CameraView &view, const Placement &placement) const
{
    VisibleElements visible;
    auto pixelOf = [&](const Eigen::Vector2d &field_xy) -> std::optional<Eigen::Vector2d> {
        const auto px = view.groundToPixel(placement.toRobot(field_xy));
        if (px && view.inImage(*px))
            return px;
        return std::nullopt;
    };

    for (const FieldLine &line : m_lines) {
        const double len = (line.b - line.a).norm();
        const int steps = std::max(1, int(std::ceil(len / kVisibilityStep_mm)));
        auto at = [&](double s) -> Eigen::Vector2d { return line.a + s * (line.b - line.a); };
        auto seen = [&](double s) { return pixelOf(at(s)).has_value(); };

        // Longest run of consecutive samples inside the image. A lens with strong distortion or
        // a line passing behind the camera can split a line into several runs.
        int best_first = -1;
        int best_last = -1;
        int run_first = -1;
        for (int i = 0; i <= steps; ++i) {
            if (seen(double(i) / steps)) {
                if (run_first < 0)
                    run_first = i;
                if (best_first < 0 || i - run_first > best_last - best_first) {
                    best_first = run_first;
                    best_last = i;
                }
            } else {
                run_first = -1;
            }
        }
        if (best_first < 0)
            continue;

        // Refine each end between the last sample outside and the first inside.
        auto refine = [&](double inside, double outside) {
            for (int k = 0; k < kClipBisections; ++k) {
                const double mid = 0.5 * (inside + outside);
                (seen(mid) ? inside : outside) = mid;
            }
            return inside;
        };
        double s_a = double(best_first) / steps;
        double s_b = double(best_last) / steps;
        if (best_first > 0)
            s_a = refine(s_a, double(best_first - 1) / steps);
        if (best_last < steps)
            s_b = refine(s_b, double(best_last + 1) / steps);
        visible.lines.push_back({line.name, at(s_a), at(s_b)});
    }

    for (const Junction &junction : m_junctions) {
        if (const auto px = pixelOf(junction.position))
            visible.junctions.push_back({junction, *px});
    }

    for (const Goal &goal : m_goals) {
        bool seen = false;
        for (const Eigen::Vector2d &post : {goal.left_post, goal.right_post}) {
            const Eigen::Vector2d r = placement.toRobot(post);
            const auto foot = view.groundToPixel(r);
            const auto top = view.robotToPixel(Eigen::Vector3d(r.x(), r.y(), goal.height_mm));
            seen = seen || (foot && view.inImage(*foot)) || (top && view.inImage(*top));
        }
        if (seen)
            visible.goals.push_back(goal.name);
    }
    return visible;
}

void FieldModel::deriveJunctions()
{
    m_junctions.clear();
    const double tol = kJunctionTolerance_mm;

    // 1. Candidate points: every line endpoint, every crossing of two lines, every meeting of a
    //    line and a circle, and of two circles. Candidates are only places to look; step 2
    //    decides from all elements together what (if anything) meets there.
    std::vector<Eigen::Vector2d> candidates;
    for (const FieldLine &line : m_lines) {
        candidates.push_back(line.a);
        candidates.push_back(line.b);
    }
    for (size_t i = 0; i < m_lines.size(); ++i) {
        for (size_t j = i + 1; j < m_lines.size(); ++j) {
            const Eigen::Vector2d e1 = m_lines[i].b - m_lines[i].a;
            const Eigen::Vector2d e2 = m_lines[j].b - m_lines[j].a;
            const double denom = cross2(e1, e2);
            if (std::abs(denom) < 1e-9 * e1.norm() * e2.norm())
                continue; // parallel: they can only meet at endpoints, already candidates
            const Eigen::Vector2d w = m_lines[j].a - m_lines[i].a;
            const double s = cross2(w, e2) / denom;
            const double t = cross2(w, e1) / denom;
            const double ms = tol / e1.norm();
            const double mt = tol / e2.norm();
            if (s >= -ms && s <= 1.0 + ms && t >= -mt && t <= 1.0 + mt)
                candidates.push_back(m_lines[i].a + s * e1);
        }
    }
    for (const FieldCircle &circle : m_circles) {
        for (const FieldLine &line : m_lines) {
            const Eigen::Vector2d e = line.b - line.a;
            const double len = e.norm();
            const Eigen::Vector2d u = e / len;
            const Eigen::Vector2d f = line.a - circle.centre;
            const double b = f.dot(u);
            const double disc = b * b - (f.squaredNorm() - circle.radius_mm * circle.radius_mm);
            if (disc < 0.0)
                continue;
            const double sq = std::sqrt(disc);
            for (const double t : {-b - sq, -b + sq}) {
                if (t >= -tol && t <= len + tol)
                    candidates.push_back(line.a + t * u);
            }
        }
    }
    for (size_t i = 0; i < m_circles.size(); ++i) {
        for (size_t j = i + 1; j < m_circles.size(); ++j) {
            const FieldCircle &c1 = m_circles[i];
            const FieldCircle &c2 = m_circles[j];
            const Eigen::Vector2d dc = c2.centre - c1.centre;
            const double dist = dc.norm();
            if (dist < tol)
                continue; // concentric: never meet (or coincide, which is not a junction)
            const double a = (dist * dist + c1.radius_mm * c1.radius_mm -
                              c2.radius_mm * c2.radius_mm) /
                             (2.0 * dist);
            const double h2 = c1.radius_mm * c1.radius_mm - a * a;
            if (h2 < 0.0)
                continue;
            const Eigen::Vector2d base = c1.centre + a * dc / dist;
            const Eigen::Vector2d off = std::sqrt(h2) * perp(dc / dist);
            candidates.push_back(base + off);
            candidates.push_back(base - off);
        }
    }

    // 2. At each distinct candidate, collect the arms of every element passing through it.
    std::vector<Eigen::Vector2d> visited;
    for (const Eigen::Vector2d &p : candidates) {
        const bool seen_before = std::any_of(visited.begin(), visited.end(), [&](const auto &v) {
            return (v - p).norm() <= tol;
        });
        if (seen_before)
            continue;
        visited.push_back(p);

        std::vector<Eigen::Vector2d> arms;
        std::vector<std::string> elements;
        auto addArm = [&](const Eigen::Vector2d &arm) {
            for (const Eigen::Vector2d &existing : arms) {
                if (existing.dot(arm) > kSameArmCos)
                    return;
            }
            arms.push_back(arm + Eigen::Vector2d::Zero()); // + 0 turns -0 into 0 for printing
        };

        for (const FieldLine &line : m_lines) {
            const Eigen::Vector2d e = line.b - line.a;
            const double len = e.norm();
            const Eigen::Vector2d u = e / len;
            const double along = (p - line.a).dot(u);
            const double off = std::abs(cross2(u, p - line.a));
            if (off > tol || along < -tol || along > len + tol)
                continue;
            if (along <= tol) {
                addArm(u); // at endpoint a: the line leaves towards b
            } else if (along >= len - tol) {
                addArm(-u); // at endpoint b
            } else {
                addArm(u);
                addArm(-u);
            }
            elements.push_back(line.name);
        }
        for (const FieldCircle &circle : m_circles) {
            const Eigen::Vector2d r = p - circle.centre;
            if (std::abs(r.norm() - circle.radius_mm) > tol)
                continue;
            const Eigen::Vector2d tangent = perp(r.normalized());
            addArm(tangent);
            addArm(-tangent);
            elements.push_back(circle.name);
        }

        if (elements.size() < 2 || arms.size() < 2)
            continue;
        Junction junction;
        junction.position = p;
        if (arms.size() == 2) {
            // Two segments continuing each other in a straight line are one line, not a corner.
            if (arms[0].dot(arms[1]) < -kSameArmCos)
                continue;
            junction.type = JunctionType::L;
        } else if (arms.size() == 3) {
            junction.type = JunctionType::T;
        } else {
            junction.type = JunctionType::X;
        }
        // Arms counter-clockwise from +x, so a junction reads the same whatever the file order.
        std::sort(arms.begin(), arms.end(), [](const auto &x, const auto &y) {
            auto key = [](const Eigen::Vector2d &v) {
                const double a = std::atan2(v.y(), v.x());
                return a < -1e-9 ? a + 2.0 * kPi : std::max(a, 0.0); // -0 and noise -> 0
            };
            return key(x) < key(y);
        });
        junction.arms = std::move(arms);
        junction.elements = std::move(elements);
        m_junctions.push_back(std::move(junction));
    }

    std::sort(m_junctions.begin(), m_junctions.end(), [](const Junction &x, const Junction &y) {
        if (x.position.x() != y.position.x())
            return x.position.x() < y.position.x();
        return x.position.y() < y.position.y();
    });
}

std::string resourceDir()
{
    if (const char *env = std::getenv("HMANAGER_RESOURCES"); env && *env)
        return env;
#ifdef HM_SOURCE_RESOURCE_DIR
    return HM_SOURCE_RESOURCE_DIR;
#else
    std::error_code ec;
    const std::filesystem::path exe = std::filesystem::read_symlink("/proc/self/exe", ec);
    if (ec)
        return "../share/hmanager";
    return (exe.parent_path() / ".." / "share" / "hmanager").lexically_normal().string();
#endif
}

} // namespace hm
