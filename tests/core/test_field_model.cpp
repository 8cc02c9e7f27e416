#include "hm/core/field_model.h"

#include "hm/core/camera_model.h"
#include "hm/core/nao_head.h"
#include "hm/core/units.h"

#include <gtest/gtest.h>

#include <optional>

#include <Eigen/Geometry>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <string>

#include <unistd.h>

namespace {

using hm::FieldModel;
using hm::Junction;
using hm::JunctionType;

const FieldModel &spl2012()
{
    static const FieldModel field = [] {
        auto loaded = FieldModel::preset("spl2012");
        if (!loaded)
            ADD_FAILURE() << loaded.message();
        return loaded ? *loaded : FieldModel();
    }();
    return field;
}

const FieldModel &spl2020()
{
    static const FieldModel field = [] {
        auto loaded = FieldModel::preset("spl2020");
        if (!loaded)
            ADD_FAILURE() << loaded.message();
        return loaded ? *loaded : FieldModel();
    }();
    return field;
}

std::map<JunctionType, int> countByType(const FieldModel &field)
{
    std::map<JunctionType, int> counts{{JunctionType::L, 0}, {JunctionType::T, 0},
                                       {JunctionType::X, 0}};
    for (const Junction &j : field.junctions())
        ++counts[j.type];
    return counts;
}

const Junction *junctionAt(const FieldModel &field, const Eigen::Vector2d &p)
{
    for (const Junction &j : field.junctions()) {
        if ((j.position - p).norm() < 1e-6)
            return &j;
    }
    return nullptr;
}

bool hasArm(const Junction &j, const Eigen::Vector2d &arm)
{
    for (const Eigen::Vector2d &a : j.arms) {
        if ((a - arm).norm() < 1e-9)
            return true;
    }
    return false;
}

// A scratch folder per test for malformed field files.
class TempDir
{
public:
    TempDir()
    {
        const auto *info = ::testing::UnitTest::GetInstance()->current_test_info();
        m_path = std::filesystem::temp_directory_path() /
                 ("hm_field_test_" + std::to_string(::getpid()) + "_" + info->name());
        std::filesystem::create_directories(m_path);
    }
    ~TempDir()
    {
        std::error_code ec;
        std::filesystem::remove_all(m_path, ec);
    }
    std::string write(const std::string &name, const std::string &content) const
    {
        const auto file = m_path / name;
        std::ofstream(file) << content;
        return file.string();
    }
    std::string path(const std::string &name) const { return (m_path / name).string(); }

private:
    std::filesystem::path m_path;
};

// Line 1 is the declaration, line 2 the root; elements follow from line 3.
std::string fieldFile(const std::string &body, const std::string &root_attributes =
                                                   R"(version="1" name="test" length_mm="6000" )"
                                                   R"(width_mm="4000" line_width_mm="50" )"
                                                   R"(border_mm="700")")
{
    return "<?xml version=\"1.0\"?>\n<hmanager-field " + root_attributes + ">\n" + body +
           "</hmanager-field>\n";
}

} // namespace

TEST(FieldModel, Spl2012Dimensions)
{
    const FieldModel &f = spl2012();
    EXPECT_EQ(f.name(), "spl2012");
    EXPECT_DOUBLE_EQ(f.lengthMm(), 6000.0);
    EXPECT_DOUBLE_EQ(f.widthMm(), 4000.0);
    EXPECT_DOUBLE_EQ(f.lineWidthMm(), 50.0);
    EXPECT_DOUBLE_EQ(f.borderMm(), 700.0);
    // 2 goal lines, 2 touch lines, centre line, 3 per penalty area.
    EXPECT_EQ(f.lines().size(), 11u);
    ASSERT_EQ(f.circles().size(), 1u);
    EXPECT_DOUBLE_EQ(f.circles()[0].radius_mm, 600.0);
    ASSERT_EQ(f.marks().size(), 2u);
    for (const auto &mark : f.marks()) {
        EXPECT_DOUBLE_EQ(std::abs(mark.centre.x()), 1200.0) << mark.name; // 1800 from goal line
        EXPECT_DOUBLE_EQ(mark.size_mm, 100.0);
    }
    ASSERT_EQ(f.goals().size(), 2u);
    for (const auto &goal : f.goals()) {
        // Inner width 1400 between the posts' surfaces, posts 100 thick.
        EXPECT_DOUBLE_EQ((goal.left_post - goal.right_post).norm() - goal.post_diameter_mm,
                         1400.0);
        EXPECT_DOUBLE_EQ(std::abs(goal.left_post.x()), 3000.0);
        EXPECT_DOUBLE_EQ(goal.height_mm, 800.0);
        EXPECT_EQ(goal.colour_bgr, Eigen::Vector3d(0, 255, 255)) << "yellow";
    }
}

TEST(FieldModel, Spl2020Dimensions)
{
    const FieldModel &f = spl2020();
    EXPECT_EQ(f.name(), "spl2020");
    EXPECT_DOUBLE_EQ(f.lengthMm(), 9000.0);
    EXPECT_DOUBLE_EQ(f.widthMm(), 6000.0);
    EXPECT_DOUBLE_EQ(f.borderMm(), 700.0);
    // Outer 4, centre line, 3 per penalty area, 3 per goal area.
    EXPECT_EQ(f.lines().size(), 17u);
    ASSERT_EQ(f.circles().size(), 1u);
    EXPECT_DOUBLE_EQ(f.circles()[0].radius_mm, 750.0);
    EXPECT_EQ(f.marks().size(), 3u); // two penalty marks and the centre mark
    ASSERT_EQ(f.goals().size(), 2u);
    for (const auto &goal : f.goals()) {
        EXPECT_DOUBLE_EQ((goal.left_post - goal.right_post).norm() - goal.post_diameter_mm,
                         1500.0);
        EXPECT_EQ(goal.colour_bgr, Eigen::Vector3d(255, 255, 255)) << "white";
    }
    for (const auto &mark : f.marks()) {
        if (mark.name != "centre-mark") {
            EXPECT_DOUBLE_EQ(std::abs(mark.centre.x()), 3200.0) << mark.name;
        }
    }
}

TEST(FieldModel, Spl2012Junctions)
{
    // 4 field corners (L), 2 L per penalty area where its front meets its sides, 2 T per penalty
    // area where its sides meet the goal line, 2 T where the centre line meets the touch lines,
    // 2 X where the centre line crosses the centre circle.
    const auto counts = countByType(spl2012());
    EXPECT_EQ(counts.at(JunctionType::L), 8);
    EXPECT_EQ(counts.at(JunctionType::T), 6);
    EXPECT_EQ(counts.at(JunctionType::X), 2);
    EXPECT_EQ(spl2012().junctions().size(), 16u);

    const Junction *corner = junctionAt(spl2012(), {-3000, -2000});
    ASSERT_NE(corner, nullptr);
    EXPECT_EQ(corner->type, JunctionType::L);
    EXPECT_EQ(corner->arms.size(), 2u);
    EXPECT_TRUE(hasArm(*corner, {1, 0}));
    EXPECT_TRUE(hasArm(*corner, {0, 1}));
    EXPECT_EQ(corner->elements.size(), 2u);

    const Junction *penalty_corner = junctionAt(spl2012(), {2400, 1100});
    ASSERT_NE(penalty_corner, nullptr);
    EXPECT_EQ(penalty_corner->type, JunctionType::L);
    EXPECT_TRUE(hasArm(*penalty_corner, {1, 0}));
    EXPECT_TRUE(hasArm(*penalty_corner, {0, -1}));

    const Junction *side = junctionAt(spl2012(), {0, 2000});
    ASSERT_NE(side, nullptr);
    EXPECT_EQ(side->type, JunctionType::T);
    EXPECT_EQ(side->arms.size(), 3u);
    EXPECT_TRUE(hasArm(*side, {1, 0}));
    EXPECT_TRUE(hasArm(*side, {-1, 0}));
    EXPECT_TRUE(hasArm(*side, {0, -1}));

    const Junction *penalty_t = junctionAt(spl2012(), {-3000, 1100});
    ASSERT_NE(penalty_t, nullptr);
    EXPECT_EQ(penalty_t->type, JunctionType::T);
    EXPECT_TRUE(hasArm(*penalty_t, {1, 0}));

    const Junction *cross = junctionAt(spl2012(), {0, 600});
    ASSERT_NE(cross, nullptr);
    EXPECT_EQ(cross->type, JunctionType::X);
    ASSERT_EQ(cross->arms.size(), 4u);
    EXPECT_TRUE(hasArm(*cross, {0, 1}));
    EXPECT_TRUE(hasArm(*cross, {0, -1}));
    EXPECT_TRUE(hasArm(*cross, {1, 0}));  // tangent to the circle
    EXPECT_TRUE(hasArm(*cross, {-1, 0})); // tangent to the circle
    EXPECT_EQ(cross->elements.size(), 2u);

    for (const Junction &j : spl2012().junctions()) {
        for (const Eigen::Vector2d &arm : j.arms)
            EXPECT_NEAR(arm.norm(), 1.0, 1e-12);
    }
}

TEST(FieldModel, Spl2020Junctions)
{
    // As spl2012 plus the goal areas: 2 L and 2 T each.
    const auto counts = countByType(spl2020());
    EXPECT_EQ(counts.at(JunctionType::L), 12);
    EXPECT_EQ(counts.at(JunctionType::T), 10);
    EXPECT_EQ(counts.at(JunctionType::X), 2);
    const Junction *goal_area_t = junctionAt(spl2020(), {4500, -1100});
    ASSERT_NE(goal_area_t, nullptr);
    EXPECT_EQ(goal_area_t->type, JunctionType::T);
}

TEST(FieldModel, JunctionTypeNames)
{
    EXPECT_EQ(hm::toString(JunctionType::L), "L");
    EXPECT_EQ(hm::toString(JunctionType::T), "T");
    EXPECT_EQ(hm::toString(JunctionType::X), "X");
}

TEST(FieldModel, SignedDistanceToPaint)
{
    const FieldModel &f = spl2012();
    EXPECT_DOUBLE_EQ(f.signedDistanceToPaint({0, 1000}), -25.0);   // on the centre line
    EXPECT_DOUBLE_EQ(f.signedDistanceToPaint({100, 1000}), 75.0);  // 100 mm beside it
    EXPECT_DOUBLE_EQ(f.signedDistanceToPaint({-25, 1000}), 0.0);   // on its edge
    EXPECT_DOUBLE_EQ(f.signedDistanceToPaint({0, 0}), -25.0);      // centre spot
    EXPECT_DOUBLE_EQ(f.signedDistanceToPaint({300, 0}), 275.0);    // centre line and circle alike
    EXPECT_DOUBLE_EQ(f.signedDistanceToPaint({500, 0}), 75.0);     // 100 mm inside the circle
    EXPECT_DOUBLE_EQ(f.signedDistanceToPaint({-1800, 1500}), 475.0); // nearest: touch line
    // Square caps close the outer corner: the paint's corner is at (-3025, -2025).
    EXPECT_NEAR(f.signedDistanceToPaint({-3035, -2035}), std::sqrt(200.0), 1e-9);
    EXPECT_LT(f.signedDistanceToPaint({-3020, -2020}), 0.0);
    // Penalty mark: a cross of two 100 x 50 bars.
    EXPECT_DOUBLE_EQ(f.signedDistanceToPaint({-1200, 0}), -25.0);
    EXPECT_DOUBLE_EQ(f.signedDistanceToPaint({-1140, 0}), 10.0);  // past the end of a bar
    EXPECT_DOUBLE_EQ(f.signedDistanceToPaint({-1160, 0}), -10.0); // inside a bar's end
    EXPECT_GT(f.signedDistanceToPaint({-1160, 40}), 0.0);         // between the arms
}

TEST(FieldModel, OnCarpet)
{
    const FieldModel &f = spl2012();
    EXPECT_TRUE(f.onCarpet({0, 0}));
    EXPECT_TRUE(f.onCarpet({3700, 0}));
    EXPECT_FALSE(f.onCarpet({3701, 0}));
    EXPECT_TRUE(f.onCarpet({-3700, -2700}));
    EXPECT_FALSE(f.onCarpet({0, -2701}));
}

TEST(FieldModel, CrossingsFromPenaltyMark)
{
    const FieldModel &f = spl2012();
    const hm::Placement own_mark{-1200.0, 0.0, 0.0};
    const auto crossings = f.crossingsAlongBearing(own_mark, 0.0);
    ASSERT_EQ(crossings.size(), 5u);
    EXPECT_EQ(crossings[0].element, "centre-circle");
    EXPECT_NEAR(crossings[0].distance_mm, 600.0, 1e-9);
    EXPECT_EQ(crossings[1].element, "centre-line");
    EXPECT_NEAR(crossings[1].distance_mm, 1200.0, 1e-9);
    EXPECT_EQ(crossings[2].element, "centre-circle");
    EXPECT_NEAR(crossings[2].distance_mm, 1800.0, 1e-9);
    EXPECT_EQ(crossings[3].element, "opponent-penalty-front");
    EXPECT_NEAR(crossings[3].distance_mm, 3600.0, 1e-9);
    EXPECT_EQ(crossings[4].element, "opponent-goal-line");
    EXPECT_NEAR(crossings[4].distance_mm, 4200.0, 1e-9);
    for (const auto &c : crossings)
        EXPECT_NEAR(c.incidence_rad, hm::kPi / 2, 1e-9) << c.element;

    // The same ray expressed with a heading and an opposite bearing.
    const auto turned = f.crossingsAlongBearing({-1200.0, 0.0, hm::kPi / 2}, -hm::kPi / 2, 2000.0);
    ASSERT_EQ(turned.size(), 3u);
    EXPECT_NEAR(turned[2].distance_mm, 1800.0, 1e-9);

    // Looking back: own penalty front at 1200, own goal line at 1800.
    const auto back = f.crossingsAlongBearing(own_mark, hm::kPi);
    ASSERT_EQ(back.size(), 2u);
    EXPECT_EQ(back[0].element, "own-penalty-front");
    EXPECT_NEAR(back[0].distance_mm, 1200.0, 1e-9);
}

TEST(FieldModel, PaintAlongARayIncludesWhatTheCentreLinesMiss)
{
    const FieldModel &f = spl2012(); // circle radius 600, lines 50 wide, marks 100
    auto spanOf = [](const std::vector<hm::PaintSpan> &spans, const std::string &element, double near_mm) {
        for (const hm::PaintSpan &p : spans)
            if (p.element == element && p.from_mm - 1.0 <= near_mm && near_mm <= p.to_mm + 1.0)
                return std::optional<hm::PaintSpan>(p);
        return std::optional<hm::PaintSpan>();
    };
    // From the own penalty mark straight ahead: the mark under the feet, the circle's two
    // crossings and the centre line, each the paint's full width.
    const auto ahead = f.paintAlongBearing({-1200.0, 0.0, 0.0}, 0.0, 2000.0);
    auto mark = spanOf(ahead, "own-penalty-mark", 0.0);
    ASSERT_TRUE(mark);
    EXPECT_NEAR(mark->to_mm, 50.0, 1e-9);
    auto near_arc = spanOf(ahead, "centre-circle", 600.0);
    ASSERT_TRUE(near_arc);
    EXPECT_NEAR(near_arc->from_mm, 575.0, 1e-9);
    EXPECT_NEAR(near_arc->to_mm, 625.0, 1e-9);
    auto line = spanOf(ahead, "centre-line", 1200.0);
    ASSERT_TRUE(line);
    EXPECT_NEAR(line->from_mm, 1175.0, 1e-9);
    EXPECT_NEAR(line->to_mm, 1225.0, 1e-9);
    ASSERT_TRUE(spanOf(ahead, "centre-circle", 1800.0));

    // 610 mm to the side the ray passes outside the circle's centre line, so there is no
    // crossing, but it runs 272 mm over the circle's paint where the centre line crosses.
    const hm::Placement beside{-1200.0, 610.0, 0.0};
    for (const auto &c : f.crossingsAlongBearing(beside, 0.0, 2000.0))
        EXPECT_NE(c.element, "centre-circle");
    const auto touched = f.paintAlongBearing(beside, 0.0, 2000.0);
    auto ring = spanOf(touched, "centre-circle", 1200.0);
    ASSERT_TRUE(ring);
    const double half = std::sqrt(625.0 * 625.0 - 610.0 * 610.0);
    EXPECT_NEAR(ring->from_mm, 1200.0 - half, 1e-9);
    EXPECT_NEAR(ring->to_mm, 1200.0 + half, 1e-9);
    EXPECT_TRUE(spanOf(touched, "centre-line", 1200.0));
    // Sorted nearest first.
    for (std::size_t i = 1; i < touched.size(); ++i)
        EXPECT_LE(touched[i - 1].from_mm, touched[i].from_mm);
}

TEST(FieldModel, CrossingsObliqueAndAlongALine)
{
    const FieldModel &f = spl2012();
    // From the centre spot along the centre line: the line itself is not a crossing.
    const auto along = f.crossingsAlongBearing({0.0, 0.0, 0.0}, hm::kPi / 2);
    ASSERT_EQ(along.size(), 2u);
    EXPECT_EQ(along[0].element, "centre-circle");
    EXPECT_NEAR(along[0].distance_mm, 600.0, 1e-9);
    EXPECT_EQ(along[1].element, "left-touch-line");
    EXPECT_NEAR(along[1].distance_mm, 2000.0, 1e-9);

    // 45 degrees to the centre line from (-1000, 0): crossing at (0, 1000), 1414 mm away.
    const auto oblique = f.crossingsAlongBearing({-1000.0, 0.0, 0.0}, hm::kPi / 4, 1500.0);
    bool found = false;
    for (const auto &c : oblique) {
        if (c.element == "centre-line") {
            found = true;
            EXPECT_NEAR(c.distance_mm, 1000.0 * std::sqrt(2.0), 1e-9);
            EXPECT_NEAR(c.incidence_rad, hm::kPi / 4, 1e-9);
        }
    }
    EXPECT_TRUE(found);
}

TEST(FieldModel, PresetAndResourceDir)
{
    EXPECT_FALSE(hm::resourceDir().empty());
    auto unknown = FieldModel::preset("spl1999");
    ASSERT_FALSE(unknown);
    EXPECT_NE(unknown.message().find("spl1999"), std::string::npos) << unknown.message();
    auto sneaky = FieldModel::preset("../fields/spl2012");
    ASSERT_FALSE(sneaky);
    EXPECT_NE(sneaky.message().find("invalid field preset name"), std::string::npos);

    // $HMANAGER_RESOURCES wins over the compiled-in directory.
    TempDir dir;
    std::filesystem::create_directories(dir.path("fields"));
    dir.write("fields/tiny.xml",
              fieldFile(R"(<line name="a" x1="0" y1="0" x2="1000" y2="0"/>)" "\n"));
    const char *previous = std::getenv("HMANAGER_RESOURCES");
    const std::string saved = previous ? previous : "";
    ::setenv("HMANAGER_RESOURCES", dir.path("").c_str(), 1);
    EXPECT_EQ(std::filesystem::path(hm::resourceDir()), std::filesystem::path(dir.path("")));
    auto tiny = FieldModel::preset("tiny");
    if (previous)
        ::setenv("HMANAGER_RESOURCES", saved.c_str(), 1);
    else
        ::unsetenv("HMANAGER_RESOURCES");
    ASSERT_TRUE(tiny) << tiny.message();
    EXPECT_EQ(tiny->lines().size(), 1u);
    EXPECT_TRUE(tiny->junctions().empty());
}

TEST(FieldModel, MissingFile)
{
    TempDir dir;
    const std::string path = dir.path("nowhere.xml");
    auto loaded = FieldModel::load(path);
    ASSERT_FALSE(loaded);
    EXPECT_NE(loaded.message().find(path), std::string::npos) << loaded.message();
    EXPECT_NE(loaded.message().find("no such file"), std::string::npos) << loaded.message();
}

TEST(FieldModel, MalformedFilesSayWhere)
{
    TempDir dir;
    struct Case {
        std::string content;
        std::string expected_location; // "bad.xml:<line>:"
        std::string expected_text;
    };
    const std::string ok_line = R"(  <line name="a" x1="0" y1="0" x2="1000" y2="0"/>)" "\n";
    const Case cases[] = {
        {fieldFile(ok_line + R"(  <line name="centre-line" x1="0" y1="-2000" y2="2000"/>)" "\n"),
         ":4:", "<line> 'centre-line' is missing attribute 'x2'"},
        {fieldFile(ok_line + R"(  <circle name="c" x="0" y="zero" radius_mm="600"/>)" "\n"),
         ":4:", "attribute 'y' is not a finite number: 'zero'"},
        {fieldFile(ok_line + R"(  <circle name="c" x="0" y="0" radius="600"/>)" "\n"), ":4:",
         "unknown attribute 'radius'"},
        {fieldFile(ok_line + ok_line), ":4:", "already used"},
        {fieldFile(ok_line + "  <spot name=\"s\" x=\"0\" y=\"0\"/>\n"), ":4:",
         "unknown element <spot>"},
        {fieldFile(ok_line + R"(  <goal name="g" left_x="3000" left_y="750" right_x="3000" )"
                             R"(right_y="-750" post_diameter_mm="100" height_mm="800" )"
                             R"(depth_mm="500" colour="mauve"/>)" "\n"),
         ":4:", "is not a colour: 'mauve'"},
        {fieldFile(ok_line + R"(  <circle name="c" x="0" y="0" radius_mm="-5"/>)" "\n"), ":4:",
         "must be positive"},
        {fieldFile(ok_line, R"(version="2" name="future")"), ":2:",
         "unsupported field file version '2'"},
        {fieldFile(ok_line, R"(name="unversioned")"), ":2:", "missing attribute 'version'"},
        {"<?xml version=\"1.0\"?>\n\n<robot-config version=\"1\"/>\n", ":3:",
         "root element is <robot-config>"},
        {fieldFile(ok_line + "  <line name=\"b\" x1=\"0\" y1=\"0\"\n x2=\"1\" y2=\"1\">\n"), ":",
         "malformed XML"},
        {fieldFile(""), ":2:", "no <line> elements"},
    };
    int index = 0;
    for (const Case &c : cases) {
        const std::string name = "bad" + std::to_string(index++) + ".xml";
        const std::string path = dir.write(name, c.content);
        auto loaded = FieldModel::load(path);
        ASSERT_FALSE(loaded) << name;
        const std::string &msg = loaded.message();
        EXPECT_NE(msg.find(name + c.expected_location), std::string::npos) << msg;
        EXPECT_NE(msg.find(c.expected_text), std::string::npos) << msg;
    }

    // An XML syntax error names the line tinyxml2 stopped at.
    const std::string path = dir.write("syntax.xml", "<?xml version=\"1.0\"?>\n"
                                                     "<hmanager-field version=\"1\">\n"
                                                     "  <line name=\"a\" x1=\"0\n"
                                                     "</hmanager-field>\n");
    auto loaded = FieldModel::load(path);
    ASSERT_FALSE(loaded);
    EXPECT_NE(loaded.message().find("syntax.xml:"), std::string::npos) << loaded.message();

    auto empty = FieldModel::load(dir.write("empty.xml", ""));
    ASSERT_FALSE(empty);
    EXPECT_NE(empty.message().find("empty.xml"), std::string::npos) << empty.message();
}

TEST(FieldModel, GeneralJunctionsFromGeometry)
{
    // A plus sign of two lines crossing, a T, and a line ending on a circle.
    TempDir dir;
    const std::string path = dir.write(
        "shapes.xml",
        fieldFile(R"(  <line name="h" x1="-1000" y1="0" x2="1000" y2="0"/>
  <line name="v" x1="0" y1="-1000" x2="0" y2="1000"/>
  <line name="stem" x1="500" y1="0" x2="500" y2="-800"/>
  <line name="spoke" x1="-2000" y1="2000" x2="-2000" y2="1500"/>
  <circle name="ring" x="-2000" y="1000" radius_mm="500"/>
)"));
    auto loaded = FieldModel::load(path);
    ASSERT_TRUE(loaded) << loaded.message();
    const auto counts = countByType(*loaded);
    EXPECT_EQ(counts.at(JunctionType::X), 1);
    EXPECT_EQ(counts.at(JunctionType::T), 2); // stem on h, spoke ending on the ring
    EXPECT_EQ(counts.at(JunctionType::L), 0);
    const Junction *x = junctionAt(*loaded, {0, 0});
    ASSERT_NE(x, nullptr);
    EXPECT_EQ(x->type, JunctionType::X);
    const Junction *t = junctionAt(*loaded, {500, 0});
    ASSERT_NE(t, nullptr);
    EXPECT_TRUE(hasArm(*t, {0, -1}));
}

namespace {

// A pinhole camera built by hand so this test does not depend on the head kinematics:
// height_mm above the robot origin, optical axis pitched down by pitch_rad, facing robot +x.
hm::CameraView handMadeView(double height_mm, double pitch_rad)
{
    hm::Intrinsics in;
    in.width = 640;
    in.height = 480;
    const double hfov = hm::degToRad(60.97);
    const double vfov = hm::degToRad(47.64);
    in.fx = 0.5 * in.width / std::tan(0.5 * hfov);
    in.fy = 0.5 * in.height / std::tan(0.5 * vfov);
    in.u0 = 0.5 * (in.width - 1);
    in.v0 = 0.5 * (in.height - 1);

    const double c = std::cos(pitch_rad);
    const double s = std::sin(pitch_rad);
    Eigen::Matrix3d r; // columns: optical x (right), y (down), z (forward) in the robot frame
    r.col(0) = Eigen::Vector3d(0, -1, 0);
    r.col(1) = Eigen::Vector3d(-s, 0, -c);
    r.col(2) = Eigen::Vector3d(c, 0, -s);
    Eigen::Isometry3d t_robot_camera = Eigen::Isometry3d::Identity();
    t_robot_camera.linear() = r;
    t_robot_camera.translation() = Eigen::Vector3d(0, 0, height_mm);
    return hm::CameraView(hm::CameraModel(in), t_robot_camera);
}

} // namespace

TEST(FieldModel, VisibleFromPenaltyMark)
{
    const FieldModel &f = spl2012();
    const hm::Placement own_mark{-1200.0, 0.0, 0.0};
    // Optical axis meets the ground at the centre line, 1200 mm ahead.
    const hm::CameraView view = handMadeView(500.0, std::atan2(500.0, 1200.0));
    const auto visible = f.visibleFrom(view, own_mark);

    const hm::VisibleElements::Segment *centre = nullptr;
    for (const auto &s : visible.lines) {
        if (s.element == "centre-line")
            centre = &s;
        EXPECT_NE(s.element, "own-goal-line");
        EXPECT_NE(s.element, "own-penalty-front");
        // The clipped ends project inside the image (to within the bisection's precision).
        for (const Eigen::Vector2d &end : {s.field_a, s.field_b}) {
            const auto px = view.groundToPixel(own_mark.toRobot(end));
            ASSERT_TRUE(px.has_value()) << s.element;
            EXPECT_TRUE(view.inImage(*px)) << s.element << " " << px->transpose();
        }
    }
    ASSERT_NE(centre, nullptr);
    EXPECT_NEAR(centre->field_a.x(), 0.0, 1e-9);
    // The image edge clips the centre line well inside the touch lines (half FOV ~30.5 deg at
    // 1200 mm ahead: about +-700 mm near the image centre row).
    EXPECT_GT(std::abs(centre->field_b.y() - centre->field_a.y()), 1000.0);
    EXPECT_LT(std::abs(centre->field_b.y() - centre->field_a.y()), 3000.0);

    int circle_crossings = 0;
    for (const auto &j : visible.junctions) {
        EXPECT_TRUE(view.inImage(j.pixel)) << j.pixel.transpose();
        if (j.junction.type == JunctionType::X)
            ++circle_crossings;
    }
    EXPECT_EQ(circle_crossings, 2);

    ASSERT_EQ(visible.goals.size(), 1u);
    EXPECT_EQ(visible.goals[0], "opponent-goal");

    // Turned around, the camera sees the own goal and nothing of the centre line.
    const auto back = f.visibleFrom(view, {-1200.0, 0.0, hm::kPi});
    ASSERT_EQ(back.goals.size(), 1u);
    EXPECT_EQ(back.goals[0], "own-goal");
    for (const auto &s : back.lines)
        EXPECT_NE(s.element, "centre-line");
}

TEST(FieldModel, VisibleFromNominalNao)
{
    // Short check with the real head kinematics: the top camera at zero head angles looks almost
    // horizontally, so from the own penalty mark it sees the far half and the opponent goal.
    const FieldModel &f = spl2012();
    const auto geometry = hm::HeadGeometry::naoNominal();
    const hm::HeadAngles head{0.0, 0.0};
    const hm::CameraView top(hm::CameraModel(hm::Intrinsics::fromFov(
                                 640, 480, hm::degToRad(60.97), hm::degToRad(47.64))),
                             hm::robotFromCamera(geometry, hm::CameraId::Top, head));
    const auto visible = f.visibleFrom(top, {-1200.0, 0.0, 0.0});
    bool penalty_front = false;
    for (const auto &s : visible.lines)
        penalty_front = penalty_front || s.element == "opponent-penalty-front";
    EXPECT_TRUE(penalty_front);
    ASSERT_EQ(visible.goals.size(), 1u);
    EXPECT_EQ(visible.goals[0], "opponent-goal");
}
