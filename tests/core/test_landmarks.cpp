// Landmark profiles (reader, schema) and recognition: verdicts on hand-made class images, and
// goal-post / L-corner precision and recall on rendered frames of random robots against the
// truth's field features projected into the image.
#include "hm/core/blobs.h"
#include "hm/core/field_model.h"
#include "hm/core/landmark_profiles.h"
#include "hm/core/landmarks.h"
#include "hm/core/lut_commands.h"
#include "hm/core/lut_seed.h"
#include "hm/core/renderer.h"
#include "hm/core/segmentation.h"
#include "hm/core/sim_truth.h"
#include "hm/core/units.h"
#include "hm/core/yuyv.h"
#include "real_nao_frames.h"

#include <gtest/gtest.h>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <functional>
#include <initializer_list>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <random>
#include <set>
#include <sstream>

#include <unistd.h>

using namespace hm;
namespace fs = std::filesystem;

namespace {

const std::string kResources = HM_SOURCE_DIR "/resources";

bool haveXmllint()
{
    return std::system("command -v xmllint >/dev/null 2>&1") == 0;
}

fs::path testDir()
{
    const fs::path dir = fs::temp_directory_path() / ("hm_test_landmarks_" + std::to_string(::getpid()));
    fs::create_directories(dir);
    return dir;
}

std::string parseError(const std::string &xml)
{
    auto p = LandmarkProfiles::parse(xml, "p.xml");
    return p.ok() ? std::string("(parsed)") : p.message();
}

const char *kHead = "<?xml version=\"1.0\"?>\n<hmanager-landmark-profiles version=\"1\" field_class=\"field\">\n";

} // namespace

TEST(LandmarkProfiles, ShippedFilesLoadAndNameTheTableClasses)
{
    auto classes = ColourClasses::standard();
    ASSERT_TRUE(classes.ok()) << classes.message();
    for (const char *name : {"landmark-profiles.xml", "landmark-profiles-white-goals.xml"}) {
        auto p = LandmarkProfiles::load(kResources + "/" + name);
        ASSERT_TRUE(p.ok()) << p.message();
        EXPECT_TRUE(p->checkClasses(*classes).ok()) << name;
        std::set<LandmarkKind> kinds;
        for (const LandmarkProfile &lp : p->profiles())
            kinds.insert(lp.kind);
        EXPECT_EQ(kinds.size(), 4u) << name << " must profile every landmark kind";
    }
    auto standard = LandmarkProfiles::standard();
    ASSERT_TRUE(standard.ok()) << standard.message();
    const LandmarkLimit *aspect = nullptr;
    for (const LandmarkProfile &lp : standard->profiles())
        if (lp.kind == LandmarkKind::GoalPost)
            aspect = lp.limit("aspect");
    ASSERT_NE(aspect, nullptr);
    EXPECT_TRUE(aspect->min.has_value());
}

TEST(LandmarkProfiles, ShippedFilesValidateAgainstTheSchema)
{
    if (!haveXmllint())
        GTEST_SKIP() << "xmllint is not installed (apt-get install libxml2-utils)";
    const fs::path dir = testDir();
    for (const char *name : {"landmark-profiles.xml", "landmark-profiles-white-goals.xml"}) {
        const std::string cmd = "xmllint --noout --schema '" + kResources +
                                "/landmark-profiles.xsd' '" + kResources + "/" + name + "' > '" +
                                (dir / "log").string() + "' 2>&1";
        EXPECT_EQ(std::system(cmd.c_str()), 0) << name;
    }
    // The schema is not a rubber stamp: an unknown quantity fails it.
    const fs::path bad = dir / "bad.xml";
    std::ofstream(bad) << kHead
                       << "<landmark name=\"x\" kind=\"ball\" classes=\"ball\"><limit quantity=\"colour\" min=\"1\"/></landmark>\n"
                          "</hmanager-landmark-profiles>\n";
    const std::string cmd = "xmllint --noout --schema '" + kResources + "/landmark-profiles.xsd' '" +
                            bad.string() + "' > /dev/null 2>&1";
    EXPECT_NE(std::system(cmd.c_str()), 0);
    fs::remove_all(dir);
}

TEST(LandmarkProfiles, MalformedFilesSayWhatAndWhichLine)
{
    const std::string tail = "</hmanager-landmark-profiles>\n";
    // Line 3 holds the landmark, line 4 its limit.
    const std::string lm = "<landmark name=\"post\" kind=\"goal-post\" classes=\"goal\" size_mm=\"100\">\n";
    EXPECT_NE(parseError(std::string(kHead) + lm + "<limit quantity=\"aspect\" min=\"3\" max=\"2\"/>\n</landmark>\n" + tail)
                  .find("p.xml:4:"),
              std::string::npos);
    EXPECT_NE(parseError(std::string(kHead) + lm + "<limit quantity=\"aspect\" min=\"3\" max=\"2\"/>\n</landmark>\n" + tail)
                  .find("min 3 is above max 2"),
              std::string::npos);
    const std::string unknown =
        parseError(std::string(kHead) + lm + "<limit quantity=\"arm_mm\" min=\"3\"/>\n</landmark>\n" + tail);
    EXPECT_NE(unknown.find("p.xml:4:"), std::string::npos) << unknown;
    EXPECT_NE(unknown.find("'arm_mm' is not measured on a goal-post"), std::string::npos) << unknown;
    EXPECT_NE(parseError(std::string(kHead) + lm + "<limit quantity=\"aspect\" min=\"x\"/>\n</landmark>\n" + tail)
                  .find("p.xml:4: <limit> attribute 'min' is not a finite number: 'x'"),
              std::string::npos);
    EXPECT_NE(parseError(std::string(kHead) + lm + "<limit quantity=\"aspect\"/>\n</landmark>\n" + tail)
                  .find("needs min, max or both"),
              std::string::npos);
    EXPECT_NE(parseError(std::string(kHead) + lm + "<limit quantity=\"aspect\" min=\"1\" mni=\"2\"/>\n</landmark>\n" + tail)
                  .find("unknown attribute 'mni'"),
              std::string::npos);
    EXPECT_NE(parseError(std::string(kHead) + "<landmark name=\"p\" kind=\"post\" classes=\"goal\"/>\n" + tail)
                  .find("p.xml:3: <landmark name='p'> kind 'post' is not one of"),
              std::string::npos);
    EXPECT_NE(parseError(std::string(kHead) + lm + "</landmark>\n" + lm + "</landmark>\n" + tail)
                  .find("p.xml:5: <landmark name='post'> is defined twice"),
              std::string::npos);
    EXPECT_NE(parseError(std::string(kHead) +
                         "<landmark name=\"b\" kind=\"ball\" classes=\"ball\">\n<limit quantity=\"size_ratio\" min=\"1\"/>\n</landmark>\n" + tail)
                  .find("has no size_mm"),
              std::string::npos);
    EXPECT_NE(parseError(std::string(kHead) + lm + "<limit quantity=\"aspect_share\" min=\"0.5\"/>\n</landmark>\n" + tail)
                  .find("lacks size_mm or height_mm"),
              std::string::npos);
    EXPECT_NE(parseError(std::string(kHead) + lm + "<limit quantity=\"aspect\" min=\"1\">\n" + tail).find("p.xml:"),
              std::string::npos);
    EXPECT_NE(parseError("<hmanager-landmark-profiles version=\"2\" field_class=\"field\"/>")
                  .find("version 2 is not supported"),
              std::string::npos);
    EXPECT_NE(parseError(std::string(kHead) + tail).find("defines no landmark"), std::string::npos);

    // A class the table does not have is caught before recognition, with the landmark's line.
    auto p = LandmarkProfiles::parse(std::string(kHead) +
                                         "<landmark name=\"b\" kind=\"ball\" classes=\"orange\"/>\n" + tail,
                                     "p.xml");
    ASSERT_TRUE(p.ok()) << p.message();
    auto classes = ColourClasses::standard();
    ASSERT_TRUE(classes.ok());
    const Status s = p->checkClasses(*classes);
    ASSERT_FALSE(s.ok());
    EXPECT_NE(s.message().find("p.xml:3: <landmark name='b'> class 'orange'"), std::string::npos)
        << s.message();
    EXPECT_FALSE(LandmarkProfiles::load("/nonexistent/p.xml").ok());
}

// 5,000 profiles took 48 s and a 50 MB name 2.9 GB: both are bounded by the reader.
TEST(LandmarkProfiles, ProfileCountsAndNameLengthsAreCapped)
{
    const std::string tail = "</hmanager-landmark-profiles>\n";
    auto profiles = [&](int n) {
        std::string body;
        for (int i = 0; i < n; ++i)
            body += "<landmark name=\"b" + std::to_string(i) + "\" kind=\"ball\" classes=\"ball\"/>\n";
        return std::string(kHead) + body + tail;
    };
    EXPECT_EQ(parseError(profiles(64)), "(parsed)");
    EXPECT_EQ(parseError(profiles(65)), "p.xml:67: more than 64 <landmark> profiles in one file");
    EXPECT_NE(parseError(profiles(5000)).find("more than 64 <landmark> profiles"), std::string::npos);

    const std::string name(64, 'n');
    EXPECT_EQ(parseError(std::string(kHead) + "<landmark name=\"" + name +
                         "\" kind=\"ball\" classes=\"ball\"/>\n" + tail),
              "(parsed)");
    const std::string huge = parseError(std::string(kHead) + "<landmark name=\"" +
                                        std::string(5u << 20, 'n') +
                                        "\" kind=\"ball\" classes=\"ball\"/>\n" + tail);
    EXPECT_NE(huge.find("p.xml:3: <landmark name='" + name +
                        "...'> name of 5242880 bytes is longer than 64"),
              std::string::npos)
        << huge.substr(0, 300);
    EXPECT_LT(huge.size(), 300u) << "the message stays one short line";
    EXPECT_NE(parseError(std::string(kHead) + "<landmark name=\"b\" kind=\"ball\" classes=\"" +
                         std::string(2000, 'c') + "\"/>\n" + tail)
                  .find("classes of 2000 bytes is longer than 1024"),
              std::string::npos);
    EXPECT_NE(parseError(profiles(1) + "<hmanager-landmark-profiles/>\n").find("second root element"),
              std::string::npos);
}

TEST(Blobs, EveryRunKnowsItsBlob)
{
    cv::Mat classes(60, 80, CV_8UC1);
    cv::randu(classes, 0, 3);
    cv::Mat big;
    cv::resize(classes(cv::Rect(0, 0, 20, 15)), big, classes.size(), 0, 0, cv::INTER_NEAREST);
    BlobFinder finder;
    finder.find(big, 40);
    std::vector<int> area(finder.blobs().size(), 0), runs(finder.blobs().size(), 0);
    for (const hm::Run &r : finder.runs()) {
        ASSERT_GE(r.blob, -1);
        if (r.blob < 0)
            continue;
        ASSERT_LT(std::size_t(r.blob), finder.blobs().size());
        EXPECT_EQ(finder.blobs()[std::size_t(r.blob)].cls, r.cls);
        area[std::size_t(r.blob)] += r.end - r.start;
        ++runs[std::size_t(r.blob)];
    }
    for (std::size_t b = 0; b < finder.blobs().size(); ++b) {
        EXPECT_EQ(area[b], finder.blobs()[b].area_px);
        EXPECT_EQ(runs[b], finder.blobs()[b].runs);
    }
}

namespace {

// A class image: carpet below row 100, a wall above, a table with the standard classes.
struct Scene {
    ColourLut lut;
    cv::Mat classes;
    ClassId field, line, goal;
};

Scene carpetScene()
{
    auto classes = ColourClasses::standard();
    EXPECT_TRUE(classes.ok());
    auto lut = ColourLut::create(*classes);
    EXPECT_TRUE(lut.ok());
    Scene s{*lut, cv::Mat(240, 320, CV_8UC1, cv::Scalar(0)), *classes->find("field"),
            *classes->find("line"), *classes->find("goal")};
    s.classes(cv::Rect(0, 100, 320, 140)).setTo(s.field);
    return s;
}

const LandmarkCandidate *candidateAt(const Landmarks &l, LandmarkKind kind, double u)
{
    const LandmarkCandidate *best = nullptr;
    for (const LandmarkCandidate &c : l.candidates)
        if (c.kind == kind && (!best || std::abs(c.pixel.x() - u) < std::abs(best->pixel.x() - u)))
            best = &c;
    return best;
}

} // namespace

TEST(Landmarks, VerdictsNameTheConstraintTheMeasuredValueAndTheLimit)
{
    Scene s = carpetScene();
    // A post standing on the carpet (6 x 60 px), a wide goal-coloured box (rejected by aspect)
    // and a post floating in the wall with no carpet under it (rejected by ground_below).
    s.classes(cv::Rect(50, 45, 6, 60)).setTo(s.goal);
    s.classes(cv::Rect(150, 80, 40, 30)).setTo(s.goal);
    s.classes(cv::Rect(250, 10, 6, 50)).setTo(s.goal);
    auto profiles = LandmarkProfiles::standard();
    ASSERT_TRUE(profiles.ok()) << profiles.message();
    auto found = recogniseLandmarks(*profiles, s.lut, s.classes, cv::Mat(), std::nullopt);
    ASSERT_TRUE(found.ok()) << found.message();

    const LandmarkCandidate *post = candidateAt(*found, LandmarkKind::GoalPost, 52.5);
    ASSERT_NE(post, nullptr);
    EXPECT_TRUE(post->accepted) << post->reason;
    EXPECT_NEAR(post->pixel.x(), 52.5, 1e-9);
    EXPECT_NEAR(post->pixel.y(), 104, 1e-9); // the lowest pixel centre along the axis
    // Along the principal axes: sqrt(12 var) of a 6 x 60 rectangle of pixels.
    EXPECT_NEAR(*post->value("aspect"), std::sqrt(3599.0 / 35.0), 1e-9);
    EXPECT_NEAR(*post->value("lean_deg"), 0.0, 1e-9);
    // Without head angles the horizon limits cannot be checked, and the candidate says so.
    EXPECT_NE(std::find_if(post->unchecked.begin(), post->unchecked.end(),
                           [](const std::string &u) { return u.rfind("base_below_horizon_px: no camera view", 0) == 0; }),
              post->unchecked.end());

    const LandmarkCandidate *box = candidateAt(*found, LandmarkKind::GoalPost, 169.5);
    ASSERT_NE(box, nullptr);
    EXPECT_FALSE(box->accepted);
    ASSERT_FALSE(box->failed.empty());
    // Its long axis is horizontal: too squat and lying down.
    EXPECT_EQ(box->failed.front().quantity, "aspect");
    EXPECT_NEAR(box->failed.front().measured, std::sqrt(1599.0 / 899.0), 1e-9);
    EXPECT_EQ(box->reason, "aspect 1.33 is below the minimum 1.5");
    ASSERT_GE(box->failed.size(), 2u);
    EXPECT_EQ(box->failed[1].quantity, "lean_deg");
    EXPECT_NEAR(box->failed[1].measured, 90.0, 1e-9);

    const LandmarkCandidate *floating = candidateAt(*found, LandmarkKind::GoalPost, 252.5);
    ASSERT_NE(floating, nullptr);
    EXPECT_FALSE(floating->accepted);
    EXPECT_EQ(floating->failed.front().quantity, "ground_below");
    EXPECT_EQ(floating->failed.front().measured, 0.0);

    // The field's top edge is one border line at row 100.
    const auto borders = found->accepted(LandmarkKind::FieldBorder);
    ASSERT_EQ(borders.size(), 1u);
    EXPECT_NEAR(borders.front()->pixel.y(), 100.0, 0.5);
    ASSERT_TRUE(found->borderVAt(10).has_value());
    EXPECT_NEAR(*found->borderVAt(10), 100.0, 0.5);
}

TEST(Landmarks, AGoalBlobWithItsCrossbarSplitsIntoTwoPosts)
{
    Scene s = carpetScene();
    s.classes(cv::Rect(100, 40, 5, 70)).setTo(s.goal);  // left post, base at row 109
    s.classes(cv::Rect(200, 40, 5, 70)).setTo(s.goal);  // right post
    s.classes(cv::Rect(100, 40, 105, 5)).setTo(s.goal); // crossbar
    auto profiles = LandmarkProfiles::standard();
    ASSERT_TRUE(profiles.ok());
    auto found = recogniseLandmarks(*profiles, s.lut, s.classes, cv::Mat(), std::nullopt);
    ASSERT_TRUE(found.ok()) << found.message();
    const auto posts = found->accepted(LandmarkKind::GoalPost);
    ASSERT_EQ(posts.size(), 2u);
    EXPECT_NEAR(posts[0]->pixel.x(), 102.0, 1e-9);
    EXPECT_NEAR(posts[1]->pixel.x(), 202.0, 1e-9);
    EXPECT_EQ(posts[0]->max_v, 109);
    EXPECT_NEAR(posts[0]->pixel.y(), 109, 1e-9); // the lowest pixel along the axis
}

TEST(Landmarks, BadInputIsAnError)
{
    Scene s = carpetScene();
    auto profiles = LandmarkProfiles::standard();
    ASSERT_TRUE(profiles.ok());
    EXPECT_FALSE(recogniseLandmarks(*profiles, s.lut, cv::Mat(), cv::Mat(), std::nullopt).ok());
    auto r = recogniseLandmarks(*profiles, s.lut, s.classes, cv::Mat(10, 10, CV_8UC3), std::nullopt);
    ASSERT_FALSE(r.ok());
    EXPECT_NE(r.message().find("320x240"), std::string::npos) << r.message();
}

namespace {

// A frame of carpet below a grey wall (the border at row 100) with one painted L: its centre lines
// meet at `corner` and leave along `dir_a` and `dir_b`; the outer corner is square (each arm is a
// rectangle reaching half a width behind the corner), as on a field. Blurred and noisy a little.
// The class image marks the paint as line and the rest of the carpet as field.
struct PaintedL {
    cv::Mat bgr, classes;
    ColourLut lut;
};

PaintedL paintedL(const Eigen::Vector2d &corner, double dir_a_deg, double dir_b_deg, double width_px,
                  double widen_b = 1.0)
{
    auto classes = ColourClasses::standard();
    EXPECT_TRUE(classes.ok());
    auto lut = ColourLut::create(*classes);
    EXPECT_TRUE(lut.ok());
    const cv::Size size(640, 480);
    cv::Mat paint(size, CV_8UC1, cv::Scalar(0));
    for (const double deg : {dir_a_deg, dir_b_deg}) {
        const Eigen::Vector2d d(std::cos(degToRad(deg)), std::sin(degToRad(deg)));
        const Eigen::Vector2d n(-d.y(), d.x());
        const Eigen::Vector2d from = corner - 0.5 * width_px * d, to = corner + 900.0 * d;
        // Arm b may widen as under perspective: widen_b times as wide 200 px out.
        const double grow = deg == dir_b_deg ? 1.0 + (widen_b - 1.0) * 900.0 / 200.0 : 1.0;
        std::vector<cv::Point> quad;
        const Eigen::Vector2d h = 0.5 * width_px * n, h_to = grow * h;
        for (const Eigen::Vector2d &q : std::vector<Eigen::Vector2d>{from + h, to + h_to, to - h_to, from - h})
            quad.emplace_back(int(std::lround(8.0 * q.x())), int(std::lround(8.0 * q.y())));
        cv::fillConvexPoly(paint, quad, cv::Scalar(255), cv::LINE_AA, 3); // 3 fractional bits
    }
    paint.rowRange(0, 100).setTo(0);
    PaintedL out{cv::Mat(size, CV_8UC3, cv::Scalar(40, 140, 40)), cv::Mat(size, CV_8UC1, cv::Scalar(0)), *lut};
    out.bgr.rowRange(0, 100).setTo(cv::Scalar(120, 120, 120));
    // Paint over carpet by its anti-aliased coverage.
    for (int v = 0; v < size.height; ++v)
        for (int u = 0; u < size.width; ++u) {
            const double a = paint.at<std::uint8_t>(v, u) / 255.0;
            cv::Vec3b &c = out.bgr.at<cv::Vec3b>(v, u);
            for (int k = 0; k < 3; ++k)
                c[k] = cv::saturate_cast<std::uint8_t>((1.0 - a) * c[k] + a * 235.0);
        }
    cv::GaussianBlur(out.bgr, out.bgr, cv::Size(0, 0), 0.8);
    cv::Mat noise(size, CV_16SC3);
    cv::randn(noise, cv::Scalar(0, 0, 0), cv::Scalar(3, 3, 3));
    cv::Mat shaded;
    out.bgr.convertTo(shaded, CV_16SC3);
    shaded += noise;
    shaded.convertTo(out.bgr, CV_8UC3);
    out.classes.rowRange(100, size.height).setTo(*classes->find("field"));
    out.classes.setTo(*classes->find("line"), paint >= 128);
    return out;
}

} // namespace

// An L near the robot: arm b runs towards the camera and widens under perspective (2.5 times as
// wide 200 px out). What the profile looks at around and behind the corner (field_around,
// behind_field) scales with the paint's width at the corner, not with the width where the
// detector's trace along the arm ended. Each L is found once, at its centre lines' meeting point.
TEST(Landmarks, AnLWithAnArmWideningTowardsTheCameraIsFoundOnceAtItsCorner)
{
    auto profiles = LandmarkProfiles::standard();
    ASSERT_TRUE(profiles.ok()) << profiles.message();
    const Eigen::Vector2d corner(300.3, 260.6);
    for (const double width : {6.0, 16.0, 30.0}) {
        for (const auto &[a, b] : std::vector<std::pair<double, double>>{{-8.0, 112.0}, {12.0, 148.0}, {1.0, 92.0}, {-160.0, -30.0}}) {
            const PaintedL l = paintedL(corner, a, b, width, 2.5);
            auto found = recogniseLandmarks(*profiles, l.lut, l.classes, l.bgr, std::nullopt);
            ASSERT_TRUE(found.ok()) << found.message();
            const auto ls = found->accepted(LandmarkKind::LCorner);
            std::string all;
            for (const LandmarkCandidate &c : found->candidates)
                if (c.kind == LandmarkKind::LCorner)
                    all += " (" + std::to_string(c.pixel.x()) + ", " + std::to_string(c.pixel.y()) + "): " + c.reason;
            ASSERT_EQ(ls.size(), 1u) << "width " << width << " px, arms at " << a << " and " << b
                                     << " deg; L candidates:" << all;
            EXPECT_LT((ls.front()->pixel - corner).norm(), 1.5)
                << "width " << width << " px, arms at " << a << " and " << b << " deg: "
                << ls.front()->pixel.transpose();
            // Between the lines, not the arms: at most 90 degrees.
            EXPECT_NEAR(*ls.front()->value("angle_deg"), std::min(b - a, 180.0 - (b - a)), 2.0)
                << "width " << width;
        }
    }
}

namespace {

// ---- rendered set with ground truth -------------------------------------------------------------

struct TruthFrame {
    std::string name;
    cv::Mat bgr, yuyv, labels;
    SimTruth truth;
    CameraId camera = CameraId::Top;
    HeadAngles head;
    CameraView nominal_view; // what recognition gets: the head angles as read, nominal geometry
};

// Frames aimed at the field's L-corners and goal posts from random spots around them, at random
// head angles, with the random robots' own distractors plus one robot or ball put near the line
// of sight, and a global brightness change on top of the renderer's lighting gradient and
// vignetting.
std::vector<TruthFrame> renderLandmarkSet(const FieldModel &field, std::uint64_t first_seed,
                                          int robots, int frames_per_robot)
{
    const Renderer renderer(field);
    RenderOptions options;
    options.labels = true;
    std::vector<Eigen::Vector2d> targets;
    for (const Junction &j : field.junctions())
        if (j.type == JunctionType::L)
            targets.push_back(j.position);
    const std::size_t corner_targets = targets.size();
    for (const Goal &g : field.goals())
        targets.push_back(0.5 * (g.left_post + g.right_post));
    std::vector<TruthFrame> out;
    for (int r = 0; r < robots; ++r) {
        const std::uint64_t seed = first_seed + std::uint64_t(r);
        const SimTruth base = SimTruth::random(seed, field);
        std::mt19937 rng(std::uint32_t(seed * 7919));
        auto uni = [&](double a, double b) { return std::uniform_real_distribution<double>(a, b)(rng); };
        for (int k = 0; k < frames_per_robot; ++k) {
            const bool corner = k % 3 != 2;
            const Eigen::Vector2d target =
                corner ? targets[std::size_t(rng() % corner_targets)]
                       : targets[corner_targets + std::size_t(rng() % (targets.size() - corner_targets))];
            const bool bottom = k == 1 || k == 4;
            // A spot on the field in front of the target, looking at it.
            SimTruth truth = base;
            Eigen::Vector2d from;
            double d = 0.0;
            for (int attempt = 0; attempt < 100; ++attempt) {
                d = bottom ? uni(450.0, 900.0) : uni(1200.0, 3800.0);
                const double phi = uni(0.0, 2 * kPi);
                from = target + d * Eigen::Vector2d(std::cos(phi), std::sin(phi));
                if (std::abs(from.x()) < 0.5 * field.lengthMm() - 200 &&
                    std::abs(from.y()) < 0.5 * field.widthMm() - 200)
                    break;
            }
            const Eigen::Vector2d to = target - from;
            const double yaw_head = degToRad(uni(-15.0, 15.0));
            truth.placement.x_mm = from.x();
            truth.placement.y_mm = from.y();
            truth.placement.heading_rad = std::atan2(to.y(), to.x()) - yaw_head + degToRad(uni(-8.0, 8.0));
            truth.nominal_placement = truth.placement;
            if (uni(0.0, 1.0) < 0.6) {
                // A distractor near the target, a little to one side of the line of sight.
                Distractor dis;
                dis.kind = uni(0.0, 1.0) < 0.5 ? Distractor::Kind::Robot : Distractor::Kind::Ball;
                dis.size_mm = dis.kind == Distractor::Kind::Robot ? 270.0 : 100.0;
                const Eigen::Vector2d side(-to.y() / to.norm(), to.x() / to.norm());
                dis.field_xy_mm = from + uni(0.5, 0.9) * to + uni(300.0, 700.0) * (uni(0, 1) < 0.5 ? -1 : 1) * side;
                truth.distractors.push_back(dis);
            }
            const CameraId cam = bottom ? CameraId::Bottom : CameraId::Top;
            const double height = bottom ? 470.0 : 520.0;
            const double tilt = bottom ? degToRad(39.7) : degToRad(1.2);
            HeadAngles head{yaw_head, std::atan2(height, d) - tilt + degToRad(uni(-6.0, 6.0))};
            head.pitch_rad = std::clamp(head.pitch_rad, degToRad(-38.0), degToRad(29.0));
            RenderedFrame f = renderer.render(truth, cam, head, seed * 1000 + std::uint64_t(k), options);
            TruthFrame t;
            t.name = "robot " + std::to_string(seed) + " frame " + std::to_string(k) + (bottom ? " bottom" : " top");
            const double gain = uni(0.75, 1.2);
            f.bgr.convertTo(t.bgr, CV_8UC3, gain);
            t.yuyv = bgrToYuyv(t.bgr);
            t.labels = f.labels;
            t.truth = truth;
            t.camera = cam;
            t.head = head;
            FrameInfo info;
            info.camera = cam;
            info.head = head;
            t.nominal_view = nominalView(info);
            out.push_back(std::move(t));
        }
    }
    return out;
}

// The light a simulated click covers: 0.7 to 1.4 times the clicked pixel's brightness (the set's
// global gain alone spans 0.75-1.2, and the lighting gradient, vignetting and a post's shaded side
// add to it).
const LightRange kClickLight{0.7, 1.4};

// The user's clicks on the goal colour: each takes the colour cell holding the most goal pixels
// that are not yet goal and assigns it with a neighbourhood, under the light range `light` (never
// over field or line cells).
void clickGoal(ColourLut &lut, LutUndoStack &stack, const std::vector<TruthFrame> &frames,
               double radius_levels, LightRange light)
{
    const ClassId goal = *lut.classes().find("goal");
    std::map<std::size_t, std::size_t> wrong;
    std::map<std::size_t, Yuv> colour;
    for (const TruthFrame &f : frames)
        for (int v = 0; v < f.yuyv.rows; ++v) {
            const std::uint8_t *row = f.yuyv.ptr<std::uint8_t>(v);
            for (int u = 0; u < f.yuyv.cols; ++u) {
                if (Label(f.labels.at<std::uint8_t>(v, u)) != Label::Goal)
                    continue;
                const std::uint8_t *pair = row + 4 * (u / 2);
                const Yuv c{row[2 * u], pair[1], pair[3]};
                if (lut.classify(c) == goal)
                    continue;
                ++wrong[lut.cellIndex(c)];
                colour[lut.cellIndex(c)] = c;
            }
        }
    if (wrong.empty())
        return;
    auto worst = std::max_element(wrong.begin(), wrong.end(),
                                  [](const auto &a, const auto &b) { return a.second < b.second; });
    stack.push(std::make_unique<AssignColoursCommand>(lut, std::vector<Yuv>{colour[worst->first]}, goal,
                                                      radius_levels, AssignPolicy::KeepAssigned, light));
}

struct TruthPost {
    Eigen::Vector2d base, top;
    double width_px = 0.0;
    bool expected = false;
};

struct TruthCorner {
    Eigen::Vector2d pixel;
    double width_px = 0.0;
    double angle_deg = 0.0; ///< between the arms in the image
    bool in_view = false;   ///< in the frame, unoccluded, both arms showing paint
    bool clear = false;     ///< no robot, goal or ball within 40 px
    bool expected = false;  ///< in view and within the junction detector's reach
};

bool insideFrame(const cv::Mat &img, const Eigen::Vector2d &p, double margin)
{
    return p.x() >= margin && p.y() >= margin && p.x() <= img.cols - 1 - margin &&
           p.y() <= img.rows - 1 - margin;
}

Label labelAt(const cv::Mat &labels, const Eigen::Vector2d &p)
{
    const int u = std::clamp(int(std::lround(p.x())), 0, labels.cols - 1);
    const int v = std::clamp(int(std::lround(p.y())), 0, labels.rows - 1);
    return Label(labels.at<std::uint8_t>(v, u));
}

// A point's pixel through the view, or nothing when the lens model cannot give it: behind the
// camera, or so far outside the lens's field that the distortion polynomial folds back (the pixel's
// ray no longer points at the point; a post a few decimetres from the camera put its base at
// (-6265, -529)).
std::optional<Eigen::Vector2d> pixelOf(const CameraView &view, const Eigen::Vector3d &p_robot)
{
    const auto px = view.robotToPixel(p_robot);
    if (!px)
        return px;
    const auto ray = view.rayInRobot(*px);
    const Eigen::Vector3d to = (p_robot - view.robotFromCamera().translation()).normalized();
    if (!ray || ray->dot(to) < std::cos(degToRad(0.5)))
        return std::nullopt;
    return px;
}

// Posts of the truth projected through the true camera. A post counts for recall when its base
// is in the frame, it is at least 3 px wide, at least 15 px of it are in the frame and most of
// its axis is unoccluded (goal-labelled). A post whose base the lens model cannot project (too
// near, below the frame) is listed from its lowest point that projects, for precision only.
std::vector<TruthPost> truthPosts(const FieldModel &field, const TruthFrame &f)
{
    const CameraView view = f.truth.trueView(f.camera, f.head);
    std::vector<TruthPost> out;
    for (const Goal &g : field.goals())
        for (const Eigen::Vector2d &p : {g.left_post, g.right_post}) {
            const Eigen::Vector2d r = f.truth.placement.toRobot(p);
            double base_h = 0.0;
            std::optional<Eigen::Vector2d> base;
            for (; base_h < g.height_mm && !base; base_h += 20.0)
                base = pixelOf(view, Eigen::Vector3d(r.x(), r.y(), base_h));
            base_h -= 20.0;
            // The highest point of the post that projects (near posts leave the lens's field).
            std::optional<Eigen::Vector2d> top;
            for (double h = g.height_mm; h >= std::max(50.0, base_h + 20.0) && !top; h *= 0.7)
                top = pixelOf(view, Eigen::Vector3d(r.x(), r.y(), h));
            if (!base || !top)
                continue;
            TruthPost t{*base, *top};
            const Eigen::Vector2d c = view.robotFromCamera().translation().head<2>();
            const Eigen::Vector2d across = Eigen::Vector2d(-(r - c).y(), (r - c).x()).normalized();
            const Eigen::Vector2d a_xy = r + 0.5 * g.post_diameter_mm * across, b_xy = r - 0.5 * g.post_diameter_mm * across;
            // Across the post at its base, or as low as both sides project.
            for (double h = base_h; h < g.height_mm && t.width_px == 0.0; h += 20.0) {
                const auto a = pixelOf(view, Eigen::Vector3d(a_xy.x(), a_xy.y(), h));
                const auto b = pixelOf(view, Eigen::Vector3d(b_xy.x(), b_xy.y(), h));
                t.width_px = a && b ? (*a - *b).norm() : 0.0;
            }
            int inside = 0, goal = 0;
            for (double s = 0.0; s <= 1.0; s += 0.01) {
                const Eigen::Vector2d q = t.base + s * (t.top - t.base);
                if (!insideFrame(f.labels, q, 0))
                    continue;
                ++inside;
                goal += labelAt(f.labels, q) == Label::Goal;
            }
            const double visible_px = (t.top - t.base).norm() * inside / 101.0;
            t.expected = base_h == 0.0 && insideFrame(f.labels, t.base, 2.0) && t.width_px >= 3.0 &&
                         visible_px >= 15.0 && goal >= 0.7 * inside;
            out.push_back(t);
        }
    return out;
}

// L junctions of the truth projected through the true camera. One is in view when it is in the
// frame with room for the arms around it (25 px margin), it is not occluded and both arms show
// paint at 150 and 300 mm from it. It counts for recall when, in addition, no robot, goal or ball
// lies within 40 px of it (the detector rejects junctions with such clutter beside them by
// design), its paint is at least 5.5 px wide across both arms and its arms are at least 25
// degrees apart in the image: the
// junction detector (corner_detector.h) fits edge profiles across the paint and separates two
// lines by their directions, and does not find thinner or more grazing corners reliably (corners
// beyond ~2-3 m, or seen along a line). Precision counts every accepted corner, near or far.
std::vector<TruthCorner> truthCorners(const FieldModel &field, const TruthFrame &f)
{
    const CameraView view = f.truth.trueView(f.camera, f.head);
    std::vector<TruthCorner> out;
    for (const Junction &j : field.junctions()) {
        if (j.type != JunctionType::L)
            continue;
        const Eigen::Vector2d r = f.truth.placement.toRobot(j.position);
        const auto px = view.groundToPixel(r);
        if (!px)
            continue;
        TruthCorner t{*px};
        t.width_px = 1e9;
        bool arms_ok = true;
        std::vector<Eigen::Vector2d> arm_px;
        for (const Eigen::Vector2d &arm_field : j.arms) {
            const Eigen::Vector2d arm = f.truth.placement.fieldFromRobot().linear().transpose() * arm_field;
            const Eigen::Vector2d n(-arm.y(), arm.x());
            const auto a = view.groundToPixel(r + 0.5 * field.lineWidthMm() * n);
            const auto b = view.groundToPixel(r - 0.5 * field.lineWidthMm() * n);
            t.width_px = std::min(t.width_px, a && b ? (*a - *b).norm() : 0.0);
            for (double s : {150.0, 300.0}) {
                const auto q = view.groundToPixel(r + s * arm);
                arms_ok = arms_ok && q && insideFrame(f.labels, *q, 0) && labelAt(f.labels, *q) == Label::Line;
                if (q && s == 300.0)
                    arm_px.push_back((*q - t.pixel).normalized());
            }
        }
        bool unoccluded = false;
        for (int dv = -1; dv <= 1; ++dv)
            for (int du = -1; du <= 1; ++du)
                unoccluded = unoccluded || labelAt(f.labels, t.pixel + Eigen::Vector2d(du, dv)) == Label::Line;
        if (arm_px.size() == 2)
            t.angle_deg = radToDeg(std::acos(std::clamp(arm_px[0].dot(arm_px[1]), -1.0, 1.0)));
        // The junction detector rejects junctions with a robot, goal or ball beside them (a
        // white object there makes corner-like paint): such corners are not expected either.
        bool clutter = false;
        for (int dv = -40; dv <= 40 && !clutter; dv += 2)
            for (int du = -40; du <= 40 && !clutter; du += 2) {
                if (du * du + dv * dv > 40 * 40)
                    continue;
                const Eigen::Vector2d q = t.pixel + Eigen::Vector2d(du, dv);
                const Label l = insideFrame(f.labels, q, 0) ? labelAt(f.labels, q) : Label::Field;
                clutter = l == Label::Robot || l == Label::Ball || l == Label::Goal;
            }
        t.in_view = insideFrame(f.labels, t.pixel, 25.0) && arms_ok && unoccluded;
        t.clear = !clutter;
        t.expected = t.in_view && t.clear && t.width_px >= 5.5 && t.angle_deg >= 25.0;
        out.push_back(t);
    }
    return out;
}

bool postMatches(const LandmarkCandidate &c, const TruthPost &t)
{
    // The candidate's base must lie on the projected post axis, between its top and its base.
    const Eigen::Vector2d axis = t.top - t.base;
    const double s = axis.dot(c.pixel - t.base) / axis.squaredNorm();
    const Eigen::Vector2d on = t.base + std::clamp(s, 0.0, 1.0) * axis;
    return (c.pixel - on).norm() <= std::max(5.0, 1.5 * t.width_px) && s <= 1.0 &&
           s >= -std::max(8.0, t.width_px) / axis.norm();
}

bool cornerMatches(const LandmarkCandidate &c, const TruthCorner &t)
{
    return (c.pixel - t.pixel).norm() <= std::max(6.0, 2.0 * t.width_px);
}

struct Score {
    int expected = 0, found = 0, accepted = 0, true_accepted = 0;
    double recall() const { return expected ? double(found) / expected : 1.0; }
    double precision() const { return accepted ? double(true_accepted) / accepted : 1.0; }
};

} // namespace

TEST(LandmarksRendered, GoalPostsAndLCornersReachPrecisionAndRecallOf95Percent)
{
    auto field = FieldModel::preset("spl2012");
    ASSERT_TRUE(field.ok()) << field.message();
    auto classes = ColourClasses::standard();
    ASSERT_TRUE(classes.ok());
    auto profiles = LandmarkProfiles::standard();
    ASSERT_TRUE(profiles.ok()) << profiles.message();
    // HM_LANDMARK_SEED renders another set (robots SEED..SEED+4) to check the numbers elsewhere;
    // the test pins robots 501-505.
    const char *seed_env = std::getenv("HM_LANDMARK_SEED");
    const std::uint64_t first_seed = seed_env ? std::strtoull(seed_env, nullptr, 10) : 501;
    const std::vector<TruthFrame> frames = renderLandmarkSet(*field, first_seed, 5, 9);

    // Seed from the set's frames (what `lut seed` does with a session's image set), then at most
    // five clicks on the goal colour, which seeding leaves to the user.
    std::vector<SeedFrame> seed;
    for (const TruthFrame &f : frames)
        seed.push_back({f.yuyv, f.nominal_view});
    auto lut = seedLut(*classes, seed);
    ASSERT_TRUE(lut.ok()) << lut.message();
    LutUndoStack stack;
    for (int click = 0; click < 5; ++click)
        clickGoal(*lut, stack, frames, 16.0, kClickLight);
    EXPECT_LE(stack.count(), 5u);

    const char *overlay_dir = std::getenv("HM_OVERLAY_DIR");
    Score posts, corners, corners_in_view;
    cv::Mat cls;
    for (const TruthFrame &f : frames) {
        ASSERT_TRUE(classifyYuyv(*lut, f.yuyv, Resolution::Full, cls).ok());
        auto found = recogniseLandmarks(*profiles, *lut, cls, yuyvToBgr(f.yuyv), f.nominal_view);
        ASSERT_TRUE(found.ok()) << found.message();
        const std::vector<TruthPost> tp = truthPosts(*field, f);
        const std::vector<TruthCorner> tc = truthCorners(*field, f);
        const auto ap = found->accepted(LandmarkKind::GoalPost);
        const auto ac = found->accepted(LandmarkKind::LCorner);
        for (const TruthPost &t : tp) {
            if (!t.expected)
                continue;
            ++posts.expected;
            const bool hit = std::any_of(ap.begin(), ap.end(), [&](const LandmarkCandidate *c) { return postMatches(*c, t); });
            posts.found += hit;
            if (!hit) {
                std::printf("%s: missed post at (%.0f, %.0f), width %.1f px;", f.name.c_str(), t.base.x(), t.base.y(), t.width_px);
                for (const LandmarkCandidate &c : found->candidates)
                    if (c.kind == LandmarkKind::GoalPost && std::abs(c.pixel.x() - t.base.x()) < 40)
                        std::printf(" candidate (%.0f, %.0f): %s", c.pixel.x(), c.pixel.y(), c.reason.c_str());
                std::printf("\n");
            }
        }
        for (const LandmarkCandidate *c : ap) {
            ++posts.accepted;
            const bool ok = std::any_of(tp.begin(), tp.end(), [&](const TruthPost &t) { return postMatches(*c, t); });
            posts.true_accepted += ok;
            if (!ok)
                std::printf("%s: false post at (%.0f, %.0f)\n", f.name.c_str(), c->pixel.x(), c->pixel.y());
        }
        for (const TruthCorner &t : tc) {
            if (t.in_view) {
                ++corners_in_view.expected;
                corners_in_view.found += std::any_of(ac.begin(), ac.end(), [&](const LandmarkCandidate *c) { return cornerMatches(*c, t); });
            }
            if (!t.expected)
                continue;
            ++corners.expected;
            const bool hit = std::any_of(ac.begin(), ac.end(), [&](const LandmarkCandidate *c) { return cornerMatches(*c, t); });
            corners.found += hit;
            if (!hit) {
                std::printf("%s: missed L at (%.0f, %.0f), width %.1f px;", f.name.c_str(), t.pixel.x(), t.pixel.y(), t.width_px);
                for (const LandmarkCandidate &c : found->candidates)
                    if (c.kind == LandmarkKind::LCorner && (c.pixel - t.pixel).norm() < 20)
                        std::printf(" candidate: %s", c.reason.c_str());
                std::printf("\n");
            }
        }
        for (const LandmarkCandidate *c : ac) {
            ++corners.accepted;
            const bool ok = std::any_of(tc.begin(), tc.end(), [&](const TruthCorner &t) { return cornerMatches(*c, t); });
            corners.true_accepted += ok;
            if (!ok)
                std::printf("%s: false L at (%.0f, %.0f)\n", f.name.c_str(), c->pixel.x(), c->pixel.y());
        }
        if (overlay_dir) {
            cv::Mat overlay = renderClasses(*lut, cls, f.bgr);
            drawLandmarks(overlay, *found);
            std::string file = f.name;
            std::replace(file.begin(), file.end(), ' ', '-');
            cv::imwrite(std::string(overlay_dir) + "/" + file + ".png", overlay);
            cv::imwrite(std::string(overlay_dir) + "/" + file + "-frame.png", f.bgr); // to rerun a detector on
        }
    }
    std::printf("%zu frames, %zu clicks: goal posts %d/%d found (recall %.3f), %d/%d accepted true "
                "(precision %.3f); L-corners %d/%d found (recall %.3f), %d/%d accepted true (precision %.3f)\n",
                frames.size(), stack.count(), posts.found, posts.expected, posts.recall(),
                posts.true_accepted, posts.accepted, posts.precision(), corners.found,
                corners.expected, corners.recall(), corners.true_accepted, corners.accepted,
                corners.precision());
    std::printf("L-corners in view at any width and angle: %d/%d found (recall %.3f)\n",
                corners_in_view.found, corners_in_view.expected, corners_in_view.recall());
    // Enough of each for a percentage to mean something.
    EXPECT_GE(posts.expected, 20);
    EXPECT_GE(corners.expected, 15);
    EXPECT_GE(posts.recall(), 0.95);
    EXPECT_GE(posts.precision(), 0.95);
    EXPECT_GE(corners.recall(), 0.95);
    EXPECT_GE(corners.precision(), 0.95);
}

namespace {

// Seeds a table from `frames`, recognises landmarks in the frames at `indices` and expects every
// expected truth L-corner there to be accepted at its pixel and no accepted L to be false; counts
// the expected corners in `checked`.
// Seeds a table from the frames (then five clicks on the goal colour when asked), recognises
// each indexed frame and hands it with its landmarks to check.
void forRecognisedFrames(const std::vector<TruthFrame> &frames, std::initializer_list<std::size_t> indices,
                         bool goal_clicks, const std::function<void(const TruthFrame &, const Landmarks &)> &check)
{
    auto classes = ColourClasses::standard();
    ASSERT_TRUE(classes.ok());
    auto profiles = LandmarkProfiles::standard();
    ASSERT_TRUE(profiles.ok()) << profiles.message();
    std::vector<SeedFrame> seed;
    for (const TruthFrame &f : frames)
        seed.push_back({f.yuyv, f.nominal_view});
    auto lut = seedLut(*classes, seed);
    ASSERT_TRUE(lut.ok()) << lut.message();
    LutUndoStack stack;
    for (int click = 0; goal_clicks && click < 5; ++click)
        clickGoal(*lut, stack, frames, 16.0, kClickLight);
    cv::Mat cls;
    for (const std::size_t i : indices) {
        const TruthFrame &f = frames[i];
        ASSERT_TRUE(classifyYuyv(*lut, f.yuyv, Resolution::Full, cls).ok());
        auto found = recogniseLandmarks(*profiles, *lut, cls, yuyvToBgr(f.yuyv), f.nominal_view);
        ASSERT_TRUE(found.ok()) << found.message();
        check(f, *found);
    }
}

void expectLCornersFoundAndNoneFalse(const FieldModel &field, const std::vector<TruthFrame> &frames,
                                     std::initializer_list<std::size_t> indices, int &checked)
{
    forRecognisedFrames(frames, indices, false, [&](const TruthFrame &f, const Landmarks &found) {
        const std::vector<TruthCorner> tc = truthCorners(field, f);
        const auto ac = found.accepted(LandmarkKind::LCorner);
        for (const TruthCorner &t : tc) {
            if (!t.expected)
                continue;
            ++checked;
            EXPECT_TRUE(std::any_of(ac.begin(), ac.end(), [&](const LandmarkCandidate *c) { return cornerMatches(*c, t); }))
                << f.name << ": the L at " << t.pixel.transpose() << ", paint " << t.width_px
                << " px, " << t.angle_deg << " deg";
        }
        for (const LandmarkCandidate *c : ac)
            EXPECT_TRUE(std::any_of(tc.begin(), tc.end(), [&](const TruthCorner &t) { return cornerMatches(*c, t); }))
                << f.name << ": false L at " << c->pixel.transpose();
    });
}

} // namespace

// Corners the junction detector misses at full and at half resolution alone (misses of the recall
// test on robots 601 and 702): far ones from the top camera with paint 5.7-6.7 px wide, whose
// line segments stop short of the corner at full resolution and which are too thin at half, and
// a goal-area corner before the bottom camera with paint 16 px wide, whose skeleton bends into
// the corner. Robot 601's frame 7 also needs the paint width at the corner: with the width where
// the trace ended, behind_field looks 67 px behind the corner, above the field border. Each is
// found at its pixel; nothing false is accepted.
TEST(LandmarksRendered, LCornersBetweenFullAndHalfResolutionAreFound)
{
    auto field = FieldModel::preset("spl2012");
    ASSERT_TRUE(field.ok()) << field.message();
    std::vector<TruthFrame> frames = renderLandmarkSet(*field, 601, 1, 8);
    for (TruthFrame &f : renderLandmarkSet(*field, 702, 1, 2))
        frames.push_back(std::move(f));
    int checked = 0;
    expectLCornersFoundAndNoneFalse(*field, frames, {3, 7, 9}, checked);
    EXPECT_GE(checked, 3);
}

// Goal-area corners seen from the side, 25-30 degrees apart in the image (misses of the recall
// test on robots 503, 703 and 901 before the detector cut arm traces at a kink): the trace of the
// short arm ran on into the goal line's T junction and along the goal line, its fit bent like the
// centre circle and the junction was rejected. Each is found at its pixel; nothing false is
// accepted.
TEST(LandmarksRendered, AcuteGoalAreaCornersSeenFromTheSideAreFound)
{
    auto field = FieldModel::preset("spl2012");
    ASSERT_TRUE(field.ok()) << field.message();
    std::vector<TruthFrame> frames = renderLandmarkSet(*field, 503, 1, 7);
    for (TruthFrame &f : renderLandmarkSet(*field, 703, 1, 1))
        frames.push_back(std::move(f));
    for (TruthFrame &f : renderLandmarkSet(*field, 901, 1, 6))
        frames.push_back(std::move(f));
    int checked = 0;
    expectLCornersFoundAndNoneFalse(*field, frames, {6, 7, 13}, checked);
    EXPECT_GE(checked, 3);
}

// Where the halfway line meets the centre circle, and at the tight end of the circle's ellipse
// seen from afar, one arm of a junction runs along the arc (false Ls of the recall test on robots
// 1401-1405, robot 1404 frame 3): the arc bends 5.6 and 8.5 px from its chord within 40 px of
// the junction, a corner's straight arms at most 3.3 px on the ten rendered sets. arm_bend_px
// rejects them; nothing false is accepted and every expected L is found.
TEST(LandmarksRendered, JunctionsOnTheCentreCircleAreNoLCorners)
{
    auto field = FieldModel::preset("spl2012");
    ASSERT_TRUE(field.ok()) << field.message();
    const std::vector<TruthFrame> frames = renderLandmarkSet(*field, 1404, 1, 4);
    int checked = 0;
    expectLCornersFoundAndNoneFalse(*field, frames, {3}, checked);
}

namespace {

// Seeds a table from `frames`, clicks the goal colour five times as the recall test does,
// recognises landmarks in the frames at `indices` and expects every expected truth post there to
// be accepted at its base and no accepted post to be false; counts the expected posts in
// `checked`.
void expectPostsFoundAndNoneFalse(const FieldModel &field, const std::vector<TruthFrame> &frames,
                                  std::initializer_list<std::size_t> indices, int &checked)
{
    forRecognisedFrames(frames, indices, true, [&](const TruthFrame &f, const Landmarks &found) {
        const std::vector<TruthPost> tp = truthPosts(field, f);
        const auto ap = found.accepted(LandmarkKind::GoalPost);
        for (const TruthPost &t : tp) {
            if (!t.expected)
                continue;
            ++checked;
            EXPECT_TRUE(std::any_of(ap.begin(), ap.end(), [&](const LandmarkCandidate *c) { return postMatches(*c, t); }))
                << f.name << ": the post at " << t.base.transpose() << ", " << t.width_px << " px wide";
        }
        for (const LandmarkCandidate *c : ap)
            EXPECT_TRUE(std::any_of(tp.begin(), tp.end(), [&](const TruthPost &t) { return postMatches(*c, t); }))
                << f.name << ": false post at " << c->pixel.transpose();
    });
}

} // namespace

// Goal posts whose colour the set's typical brightness leaves far behind (misses of the recall
// test on robots 901-905 with clicks that covered only a ball around the clicked colour): a near
// post at gain ~0.75 whose lit side alone was goal (robot 901 frame 7) and a post at gain ~1.2
// with its red and green saturated (903 frame 3). With the clicks' light range each post is
// accepted at its base and no accepted post is false (without it, on these 18 frames, the bright
// post is missed).
TEST(LandmarksRendered, GoalPostsUnderDimmerAndBrighterLightAreFound)
{
    auto field = FieldModel::preset("spl2012");
    ASSERT_TRUE(field.ok()) << field.message();
    std::vector<TruthFrame> frames = renderLandmarkSet(*field, 901, 1, 9);
    for (TruthFrame &f : renderLandmarkSet(*field, 903, 1, 9))
        frames.push_back(std::move(f));
    int checked = 0;
    expectPostsFoundAndNoneFalse(*field, frames, {7, 9 + 3}, checked);
    EXPECT_GE(checked, 2);
}

// Posts at the frame's side whose upper part leaves the frame through the side, not the top
// (misses of the recall test on robots 803 and 1404, rejected by top_above_horizon_px -205 and
// -80: the wedge's upper end at the side was taken for the post's top): the top is cut, and
// aspect and top_above_horizon_px are not checked on it. Each is accepted at its base, nothing
// false.
TEST(LandmarksRendered, PostsLeavingTheFrameThroughItsSideAreFound)
{
    auto field = FieldModel::preset("spl2012");
    ASSERT_TRUE(field.ok()) << field.message();
    std::vector<TruthFrame> frames = renderLandmarkSet(*field, 803, 1, 3);
    for (TruthFrame &f : renderLandmarkSet(*field, 1404, 1, 3))
        frames.push_back(std::move(f));
    int checked = 0;
    expectPostsFoundAndNoneFalse(*field, frames, {2, 3 + 2}, checked);
    EXPECT_GE(checked, 2);
}

namespace {

using hmtest::readRealHead;
const std::string kRealDir = hmtest::realNaoDir();

} // namespace

TEST(LandmarksReal, FieldBorderAndBallsOnAHandCheckedNaoFrame)
{
    ASSERT_TRUE(fs::is_directory(kRealDir)) << "real frames missing in " << kRealDir;
    auto classes = ColourClasses::standard();
    ASSERT_TRUE(classes.ok());
    // The table of LutSeedReal: seeded from the ten frames, the dark curtains erased from field.
    std::vector<SeedFrame> seed;
    cv::Mat p1top;
    CameraView p1view;
    for (int point = 1; point <= 5; ++point) {
        const std::string dir = kRealDir + "/point" + std::to_string(point);
        auto head = readRealHead(dir + "/record.csv");
        ASSERT_TRUE(head.has_value()) << dir;
        for (CameraId cam : {CameraId::Top, CameraId::Bottom}) {
            cv::Mat bgr = cv::imread(dir + "/image" + toString(cam) + ".jpg");
            ASSERT_FALSE(bgr.empty());
            FrameInfo info;
            info.camera = cam;
            info.head = *head;
            seed.push_back({bgr, nominalView(info)});
            if (point == 1 && cam == CameraId::Top) {
                p1top = bgr;
                p1view = nominalView(info);
            }
        }
    }
    auto lut = seedLut(*classes, seed);
    ASSERT_TRUE(lut.ok()) << lut.message();
    cv::Mat curtain(p1top.size(), CV_8UC1, cv::Scalar(0));
    curtain(cv::Rect(280, 10, 150, 200)).setTo(255);
    auto samples = yuvSamples(p1top, curtain);
    ASSERT_TRUE(samples.ok());
    LutUndoStack stack;
    stack.push(std::make_unique<EraseColoursCommand>(*lut, *samples, 0.0, *lut->classes().find("field")));

    // White goals: the posts share the paint's class.
    auto profiles = LandmarkProfiles::load(kResources + "/landmark-profiles-white-goals.xml");
    ASSERT_TRUE(profiles.ok()) << profiles.message();
    cv::Mat cls;
    ASSERT_TRUE(classifyBgr(*lut, p1top, Resolution::Full, cls).ok());
    auto found = recogniseLandmarks(*profiles, *lut, cls, p1top, p1view);
    ASSERT_TRUE(found.ok()) << found.message();
    for (const LandmarkCandidate &c : found->candidates)
        if (c.accepted)
            std::printf("accepted %s at (%.0f, %.0f)\n", c.profile.c_str(), c.pixel.x(), c.pixel.y());
    // Goal posts: the white posts stand in front of white walls and curtains, and colour joins
    // them into blobs. The wall at the left (a part ~180 px wide, cut by the frame's top and
    // left side) is at least 10 times as wide as a 100 mm post at its base's distance; a patch
    // of curtain above the carpet at (366, 243) is 29 px wide and 44 px tall, a fifth of the
    // aspect a 100 x 800 mm post has there. Both were accepted before size_ratio counted a cut
    // part's width as a lower bound and aspect_share existed. The real goal's posts at the right
    // are parts of too-wide parts (curtain, wall), split off as runs of columns solid from the
    // carpet up for most of a post's height; they are the only posts accepted.
    const std::vector<Eigen::Vector2d> goal = {{441, 246}, {613, 251}};
    for (const Eigen::Vector2d &g : goal)
        EXPECT_TRUE(std::any_of(found->candidates.begin(), found->candidates.end(), [&](const LandmarkCandidate &c) {
            return c.kind == LandmarkKind::GoalPost && c.accepted && (c.pixel - g).norm() < 10;
        })) << "the real post at " << g.transpose() << " is not found";
    EXPECT_EQ(found->accepted(LandmarkKind::GoalPost).size(), goal.size());
    const LandmarkCandidate *wall = nullptr, *patch = nullptr;
    for (const LandmarkCandidate &c : found->candidates) {
        if (c.kind != LandmarkKind::GoalPost)
            continue;
        if (c.min_u == 0 && c.min_v == 0 && c.max_u - c.min_u > 150)
            wall = &c;
        if ((c.pixel - Eigen::Vector2d(366, 243)).norm() < 10)
            patch = &c;
    }
    ASSERT_NE(wall, nullptr);
    ASSERT_FALSE(wall->failed.empty());
    EXPECT_EQ(wall->failed.front().quantity, "size_ratio") << wall->reason;
    EXPECT_TRUE(wall->failed.front().at_least) << wall->reason;
    EXPECT_GT(wall->failed.front().measured, 8.0) << wall->reason;
    ASSERT_NE(patch, nullptr);
    ASSERT_FALSE(patch->failed.empty());
    EXPECT_EQ(patch->failed.front().quantity, "aspect_share") << patch->reason;
    EXPECT_LT(patch->value("aspect_share").value_or(1.0), 0.3) << patch->reason;
    // Checked by eye on the overlay (docs/images/colour-real-landmarks.png): the carpet's top
    // edge runs at rows ~256, ~244 and ~247 at columns 20, 320 and 620; five balls lie on the carpet, the two at the
    // far border and the left edge are small or cut, the three nearer ones must be found, and
    // nothing else may be taken for a ball.
    const std::vector<Eigen::Vector2d> balls = {{390, 286}, {502, 293}, {146, 362}, {492, 252}, {6, 342}};
    int near_balls = 0;
    for (const LandmarkCandidate *c : found->accepted(LandmarkKind::Ball)) {
        const auto hit = std::find_if(balls.begin(), balls.end(),
                                      [&](const Eigen::Vector2d &b) { return (c->pixel - b).norm() < 10; });
        EXPECT_NE(hit, balls.end()) << "a ball accepted at " << c->pixel.transpose();
        near_balls += hit != balls.end() && hit - balls.begin() < 3;
    }
    EXPECT_EQ(near_balls, 3);
    ASSERT_TRUE(found->borderVAt(320).has_value());
    for (const auto &[u, v] : std::vector<std::pair<double, double>>{{20, 256}, {320, 244}, {620, 247}})
        EXPECT_NEAR(*found->borderVAt(u), v, 6.0) << "column " << u;
    // The L-corners accepted on all ten frames, listed to be checked by eye when the junction
    // detector changes (the frames hold no hand-labelled Ls; point4's top frame shows one at
    // (111, 252)).
    // Goal posts accepted on the ten frames: point1's two, the left post of the goal on point2's
    // top frame and point4's, checked by eye (their right posts merge with the white background
    // behind them and are not split off), and one false one, point4's white pillar at the right edge
    // (613..639 wide, cut by the top and the side: size_ratio at least 2.8, inside the maximum 3;
    // a maximum of 2.5 loses a rendered post at 2.56, robot 1104 frame 2).
    const std::vector<std::pair<std::size_t, Eigen::Vector2d>> real_posts = {
        {0, {441, 246}}, {0, {613, 251}}, {2, {148, 299}}, {6, {269, 240}}, {6, {626, 233}}};
    int l_accepted = 0, posts_accepted = 0;
    for (std::size_t i = 0; i < seed.size(); ++i) {
        cv::Mat frame_cls;
        ASSERT_TRUE(classifyBgr(*lut, seed[i].image, Resolution::Full, frame_cls).ok());
        auto frame_found = recogniseLandmarks(*profiles, *lut, frame_cls, seed[i].image, seed[i].view);
        ASSERT_TRUE(frame_found.ok()) << frame_found.message();
        for (const LandmarkCandidate *c : frame_found->accepted(LandmarkKind::GoalPost)) {
            std::printf("point%zu %s: accepted goal post at (%.0f, %.0f), box (%d, %d)-(%d, %d)\n", i / 2 + 1,
                        i % 2 == 0 ? "top" : "bottom", c->pixel.x(), c->pixel.y(), c->min_u, c->min_v,
                        c->max_u, c->max_v);
            EXPECT_TRUE(std::any_of(real_posts.begin(), real_posts.end(), [&](const auto &p) {
                return p.first == i && (c->pixel - p.second).norm() < 10;
            })) << "frame " << i << ": a goal post accepted at " << c->pixel.transpose();
            ++posts_accepted;
        }
        for (const LandmarkCandidate *c : frame_found->accepted(LandmarkKind::LCorner)) {
            std::printf("point%zu %s: accepted L-corner at (%.0f, %.0f)\n", i / 2 + 1,
                        i % 2 == 0 ? "top" : "bottom", c->pixel.x(), c->pixel.y());
            ++l_accepted;
        }
    }
    std::printf("real frames: %d L-corners, %d goal posts accepted\n", l_accepted, posts_accepted);
    EXPECT_EQ(posts_accepted, 5);
    for (const Eigen::Vector2d &g : goal)
        for (const LandmarkCandidate &c : found->candidates)
            if (c.kind == LandmarkKind::GoalPost && c.accepted && (c.pixel - g).norm() < 10) {
                std::printf("point1 top post at (%.0f, %.0f):", c.pixel.x(), c.pixel.y());
                for (const auto &[q, v] : c.measured)
                    std::printf(" %s %.3g", q.c_str(), v);
                std::printf("\n");
            }
    if (const char *dir = std::getenv("HM_OVERLAY_DIR")) {
        cv::Mat overlay = renderClasses(*lut, cls, p1top);
        drawLandmarks(overlay, *found);
        cv::imwrite(std::string(dir) + "/real-point1-top-landmarks.png", overlay);
    }
}
