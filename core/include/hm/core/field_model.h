#pragma once

#include "hm/core/nao_head.h"
#include "hm/core/result.h"

#include <Eigen/Core>

#include <string>
#include <vector>

namespace hm {

/// A straight field line, given by its centre line from a to b (field frame, mm).
struct FieldLine {
    std::string name;
    Eigen::Vector2d a = Eigen::Vector2d::Zero();
    Eigen::Vector2d b = Eigen::Vector2d::Zero();
};

/// A painted circle (the centre circle), centre line of the paint at radius_mm.
struct FieldCircle {
    std::string name;
    Eigen::Vector2d centre = Eigen::Vector2d::Zero();
    double radius_mm = 0.0;
};

/// A penalty mark or the centre spot: a cross of two bars of length size_mm and line width.
struct FieldMark {
    std::string name;
    Eigen::Vector2d centre = Eigen::Vector2d::Zero();
    double size_mm = 100.0;
};

/// A goal: two posts standing on the goal line and a crossbar.
struct Goal {
    std::string name;
    Eigen::Vector2d left_post = Eigen::Vector2d::Zero();  ///< post centre, field frame
    Eigen::Vector2d right_post = Eigen::Vector2d::Zero(); ///< post centre, field frame
    double post_diameter_mm = 100.0;
    double height_mm = 800.0;       ///< height of the crossbar's top
    double depth_mm = 500.0;        ///< how far the net extends behind the goal line
    Eigen::Vector3d colour_bgr{255, 255, 255}; ///< post paint, 0..255
};

enum class JunctionType { L, T, X };
std::string toString(JunctionType type);

/// Where field lines meet. Directions are the unit vectors (field frame) along which the arms
/// leave the junction: two for L, three for T, four for X.
struct Junction {
    JunctionType type = JunctionType::L;
    Eigen::Vector2d position = Eigen::Vector2d::Zero();
    std::vector<Eigen::Vector2d> arms;
    std::vector<std::string> elements; ///< names of the lines / circle that meet there
};

/// A crossing of a ray along the ground with a line's centre line.
struct LineCrossing {
    std::string element;        ///< line or circle name
    double distance_mm = 0.0;   ///< from the ray origin to the centre of the paint
    double incidence_rad = 0.0; ///< angle between the ray and the line (pi/2 = perpendicular)
};

/// A painted strip: a line, or one bar of a mark's cross, from a to b along its centre line. The
/// paint is a line width across and runs half a width past each end (square caps).
struct PaintStrip {
    std::string element;
    Eigen::Vector2d a = Eigen::Vector2d::Zero();
    Eigen::Vector2d b = Eigen::Vector2d::Zero();
};

/// A stretch of a ground ray that runs over an element's paint (its full width, the square caps
/// of a line included).
struct PaintSpan {
    std::string element;   ///< line, circle or mark name
    double from_mm = 0.0;  ///< along the ray, from its origin
    double to_mm = 0.0;
};

/// What a camera sees of the field: the line segments (clipped to the part projecting inside the
/// image) and junctions inside the image, with their pixels.
struct VisibleElements {
    struct Segment {
        std::string element;
        Eigen::Vector2d field_a, field_b; ///< clipped centre-line endpoints
    };
    struct VisibleJunction {
        Junction junction;
        Eigen::Vector2d pixel;
    };
    std::vector<Segment> lines;
    std::vector<VisibleJunction> junctions;
    std::vector<std::string> goals;
};

/// The field: dimensions and painted elements, read from a field file in resources/fields.
class FieldModel
{
public:
    /// Reads a field XML file (format in docs/fields.md, examples in resources/fields).
    static Result<FieldModel> load(const std::string &path);
    /// Loads a preset by name ("spl2012", "spl2020") from resourceDir()/fields.
    static Result<FieldModel> preset(const std::string &name);

    const std::string &name() const { return m_name; }
    double lengthMm() const { return m_length_mm; } ///< between goal lines (x extent)
    double widthMm() const { return m_width_mm; }   ///< between touch lines (y extent)
    double lineWidthMm() const { return m_line_width_mm; }
    double borderMm() const { return m_border_mm; } ///< carpet beyond the outer lines
    const std::vector<FieldLine> &lines() const { return m_lines; }
    const std::vector<FieldCircle> &circles() const { return m_circles; }
    const std::vector<FieldMark> &marks() const { return m_marks; }
    const std::vector<Goal> &goals() const { return m_goals; }
    /// Derived from the geometry when the field is loaded.
    const std::vector<Junction> &junctions() const { return m_junctions; }

    /// Signed distance (mm) from a field point to the nearest painted edge: negative on paint.
    double signedDistanceToPaint(const Eigen::Vector2d &field_xy) const;
    /// True when the point is on the carpet (inside the outer lines plus the border strip).
    bool onCarpet(const Eigen::Vector2d &field_xy) const;

    /// Crossings of the ground ray from a placement along a bearing (robot frame, rad) with every
    /// line and circle, nearest first, out to max_distance_mm.
    std::vector<LineCrossing> crossingsAlongBearing(const Placement &placement, double bearing_rad,
                                                    double max_distance_mm = 20000.0) const;
    /// Every straight piece of paint: the lines, then two bars per mark whose caps make the cross
    /// size_mm long (as the renderer paints them).
    std::vector<PaintStrip> paintStrips() const;
    /// Stretches of the same ray over paint, nearest first: where a circle's paint is touched
    /// without its centre line being crossed, or a line's end cap, crossingsAlongBearing has
    /// nothing, but the camera sees paint.
    std::vector<PaintSpan> paintAlongBearing(const Placement &placement, double bearing_rad,
                                             double max_distance_mm = 20000.0) const;
    /// Lines, junctions and goals a posed camera sees from a placement.
    VisibleElements visibleFrom(const CameraView &view, const Placement &placement) const;

private:
    void deriveJunctions();

    std::string m_name;
    double m_length_mm = 0.0;
    double m_width_mm = 0.0;
    double m_line_width_mm = 50.0;
    double m_border_mm = 700.0;
    std::vector<FieldLine> m_lines;
    std::vector<FieldCircle> m_circles;
    std::vector<FieldMark> m_marks;
    std::vector<Goal> m_goals;
    std::vector<Junction> m_junctions;
};

/// Directory holding hmanager's resources: $HMANAGER_RESOURCES if set, else the source tree's
/// resources/ (compiled in), else ../share/hmanager next to the executable.
std::string resourceDir();

} // namespace hm
