// Intrinsic adjust (issue 4): L-corner detection, the radial fit against synthetic ground truth,
// the OpenCV chessboard peer on the same simulated camera, and the exports.
#include "radial_sweep_fixture.h"

#include "hm/core/chessboard_render.h"
#include "hm/core/corner_detector.h"
#include "hm/core/head_aiming.h"
#include "hm/core/opencv_export.h"
#include "hm/core/radial_fit.h"
#include "hm/core/radial_sweep.h"
#include "hm/core/renderer.h"
#include "hm/core/simulation.h"
#include "hm/core/units.h"

#include <gtest/gtest.h>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <sstream>
#include <string>
#include <unistd.h>

namespace hm {
namespace {

using hmtest::radialSweep;
using hmtest::secondRadialSweep;
using hmtest::spl2012;
using hmtest::Sweep;

// --- detection -------------------------------------------------------------------------------

TEST(CornerDetector, FindsAndClassifiesJunctionsOfRenderedSweepsWithSubPixelAccuracy)
{
    const FieldModel field = spl2012();
    const Renderer renderer(field);
    int visible = 0, found = 0, wrong = 0, extra = 0, l_count = 0;
    double l_sq = 0.0;
    for (std::uint64_t seed : {11u, 12u}) {
        const SimTruth t = *truthForPlan(Plan::RadialSweep, SimTruth::random(seed, field));
        auto shots = planShots(Plan::RadialSweep, t);
        ASSERT_TRUE(shots.ok());
        for (std::size_t i = 0; i < shots->size(); i += 3) {
            const PlannedShot &s = (*shots)[i];
            const RenderedFrame f = renderer.render(t, s.camera, s.command, 500 + i);
            const auto dets = detectJunctions(f.bgr);
            const CameraView view = t.trueView(s.camera, s.command);
            const VisibleElements vis = field.visibleFrom(view, t.placement);
            for (const auto &vj : vis.junctions) {
                if (!view.inImage(vj.pixel, 30.0))
                    continue;
                ++visible;
                const DetectedJunction *best = nullptr;
                double bd = 1e9;
                for (const DetectedJunction &d : dets)
                    if ((d.pixel - vj.pixel).norm() < bd) {
                        bd = (d.pixel - vj.pixel).norm();
                        best = &d;
                    }
                if (!best || bd > 4.0)
                    continue;
                ++found;
                if (best->type != vj.junction.type) {
                    ++wrong;
                    std::cout << "seed " << seed << " shot " << i << ": a " << toString(vj.junction.type)
                              << " at (" << vj.pixel.x() << ", " << vj.pixel.y() << ") detected as "
                              << toString(best->type) << " (" << best->arms.size() << " arms)\n";
                }
                if (vj.junction.type == JunctionType::L) {
                    l_sq += bd * bd;
                    ++l_count;
                }
            }
            for (const DetectedJunction &d : dets) {
                double bd = 1e9;
                for (const auto &vj : vis.junctions)
                    bd = std::min(bd, (d.pixel - vj.pixel).norm());
                extra += bd > 8.0 ? 1 : 0;
            }
        }
    }
    std::cout << "rendered sweeps: " << found << " of " << visible << " visible junctions found, "
              << wrong << " misclassified, " << extra << " extra\n";
    ASSERT_GT(visible, 30);
    // Junctions 30 px inside the image with their arms in view: nearly all found.
    EXPECT_GE(found, int(0.85 * visible)) << found << " of " << visible;
    EXPECT_LE(wrong, std::max(1, found / 50)) << "misclassified L/T/X";
    EXPECT_LE(extra, std::max(1, visible / 50)) << "detections where the field has no junction";
    // SimTruth assumes 0.5 px detection noise; the L corners must do at least that well.
    const double l_rms = std::sqrt(l_sq / std::max(1, l_count));
    EXPECT_LT(l_rms, 0.5) << "L corner RMS error " << l_rms << " px over " << l_count;
}

TEST(CornerDetector, FindsNothingOnBareCarpet)
{
    cv::Mat img(480, 640, CV_8UC3, cv::Scalar(40, 140, 40));
    cv::randn(img, cv::Scalar(40, 140, 40), cv::Scalar(4, 4, 4));
    EXPECT_TRUE(detectJunctions(img).empty());
}

TEST(CornerDetector, KeepsOnlyJunctionsOnTheCarpet)
{
    // The same white L painted on the carpet (lower half) and on a grey wall above the field's
    // boundary: only the one on the carpet is a field junction.
    cv::Mat img(480, 640, CV_8UC3, cv::Scalar(40, 140, 40));
    img(cv::Rect(0, 0, 640, 200)).setTo(cv::Scalar(150, 150, 150));
    auto drawL = [&](cv::Point c) {
        cv::line(img, c, c + cv::Point(150, 0), cv::Scalar(235, 235, 235), 7, cv::LINE_AA);
        cv::line(img, c, c + cv::Point(30, -120), cv::Scalar(235, 235, 235), 7, cv::LINE_AA);
    };
    drawL({100, 160});
    drawL({300, 400});
    cv::GaussianBlur(img, img, cv::Size(0, 0), 0.8);
    cv::Mat noise(img.size(), CV_8UC3);
    cv::randn(noise, cv::Scalar(0, 0, 0), cv::Scalar(3, 3, 3));
    img += noise;
    CornerDetectorOptions everywhere;
    everywhere.carpet_only = false;
    const auto all = detectJunctions(img, everywhere);
    const auto field = detectJunctions(img);
    auto near = [](const std::vector<DetectedJunction> &d, const Eigen::Vector2d &p) {
        return std::any_of(d.begin(), d.end(), [&](const DetectedJunction &j) {
            return j.type == JunctionType::L && (j.pixel - p).norm() < 3.0;
        });
    };
    // Without the carpet mask the wall's L is found too, so the mask is what rejects it.
    EXPECT_TRUE(near(all, {100, 160}));
    EXPECT_TRUE(near(all, {300, 400}));
    EXPECT_FALSE(near(field, {100, 160}));
    EXPECT_TRUE(near(field, {300, 400}));
}


TEST(CornerDetector, FindsWideJunctionsCutByTheImageBorder)
{
    // Two lines 26 and 32 px wide (a near line in the bottom camera) crossing or meeting 38-50 px
    // from the left border, at 52 deg: the border cuts the arms on its side before they can be
    // fitted. Both crossings (the halfway line over the centre circle) and T junctions whose
    // through line runs on out of the image are found from the long arms' fitted centre lines.
    for (int variant = 0; variant < 4; ++variant) {
        cv::Mat img(480, 640, CV_8UC3);
        cv::randn(img, cv::Scalar(40, 140, 40), cv::Scalar(4, 4, 4));
        const Eigen::Vector2d x(38 + 4 * variant, 250);
        const bool cross = variant % 2 == 0;
        auto line = [&](double deg, double from, int width) {
            const Eigen::Vector2d d(std::cos(degToRad(deg)), std::sin(degToRad(deg)));
            const Eigen::Vector2d a = x + from * d, b = x + 400.0 * d;
            cv::line(img, cv::Point(int(std::lround(a.x())), int(std::lround(a.y()))),
                     cv::Point(int(std::lround(b.x())), int(std::lround(b.y()))),
                     cv::Scalar(235, 235, 235), width, cv::LINE_AA);
        };
        line(-28.0, -200.0, 26);
        line(24.0, cross ? -200.0 : 0.0, 32); // for a T the stem ends on the first line
        cv::GaussianBlur(img, img, cv::Size(3, 3), 0.8);
        const std::vector<DetectedJunction> dets = detectJunctions(img);
        ASSERT_EQ(dets.size(), 1u) << "variant " << variant;
        EXPECT_EQ(dets[0].type, cross ? JunctionType::X : JunctionType::T) << "variant " << variant;
        EXPECT_EQ(dets[0].arms.size(), cross ? 4u : 3u);
        EXPECT_LT((dets[0].pixel - x).norm(), 2.0) << "variant " << variant;
    }
}

TEST(CornerDetector, FindsAThinFarLineRunningOnPastAWideOneToTheBorder)
{
    // A far touch line 1 px wide, too thin for the paint mask, across the whole view, and a
    // nearer halfway line 8 px wide ending on it 16 px from the right border, at 35 deg: a T whose
    // through line runs on only ~10 px past the wide line's paint before leaving the image. With
    // the thin line stopping at the wide one it is an L, and stays one.
    for (const bool runs_on : {true, false}) {
        cv::Mat img(480, 640, CV_8UC3);
        cv::randn(img, cv::Scalar(40, 140, 40), cv::Scalar(4, 4, 4));
        const Eigen::Vector2d x(624.0, 200.0);
        cv::line(img, cv::Point(0, 200), cv::Point(runs_on ? 639 : 624, 200), cv::Scalar(200, 200, 200), 1,
                 cv::LINE_AA);
        const Eigen::Vector2d d(-std::cos(degToRad(35.0)), std::sin(degToRad(35.0)));
        const Eigen::Vector2d b = x + 400.0 * d;
        cv::line(img, cv::Point(624, 200), cv::Point(int(std::lround(b.x())), int(std::lround(b.y()))),
                 cv::Scalar(235, 235, 235), 8, cv::LINE_AA);
        cv::GaussianBlur(img, img, cv::Size(3, 3), 0.8);
        const std::vector<DetectedJunction> dets = detectJunctions(img);
        ASSERT_EQ(dets.size(), 1u) << (runs_on ? "T" : "L");
        EXPECT_EQ(dets[0].type, runs_on ? JunctionType::T : JunctionType::L);
        EXPECT_EQ(dets[0].arms.size(), runs_on ? 3u : 2u);
        EXPECT_LT((dets[0].pixel - x).norm(), 2.0) << (runs_on ? "T" : "L");
    }
}

TEST(CornerDetector, RejectsAGoalPostStandingOnItsBaseBar)
{
    // A goal seen from the field: a post 8 px wide standing on the base bar (3 px) that runs along
    // the carpet, with the net and the room behind them in shade, dark and faintly green, as the
    // carpet is in shade (point1 top of the real frames). The field's boundary takes that for
    // carpet, so the post's foot is on the carpet by the boundary alone; but a field line has the
    // carpet's clear green on both sides and the post and the bar have not. The same shape
    // painted on the carpet is an L.
    cv::Mat img(480, 640, CV_8UC3);
    cv::randn(img, cv::Scalar(40, 140, 40), cv::Scalar(4, 4, 4));
    cv::Mat room = img(cv::Rect(0, 0, 640, 150));
    cv::randn(room, cv::Scalar(70, 70, 70), cv::Scalar(4, 4, 4));
    cv::Mat net = img(cv::Rect(300, 150, 200, 94));
    cv::randn(net, cv::Scalar(22, 42, 36), cv::Scalar(2, 2, 2));
    const cv::Scalar white(235, 235, 235);
    cv::line(img, cv::Point(500, 60), cv::Point(500, 245), white, 8, cv::LINE_AA);
    cv::line(img, cv::Point(300, 245), cv::Point(500, 245), white, 3, cv::LINE_AA);
    cv::line(img, cv::Point(200, 420), cv::Point(200, 300), white, 8, cv::LINE_AA);
    cv::line(img, cv::Point(40, 420), cv::Point(200, 420), white, 3, cv::LINE_AA);
    cv::GaussianBlur(img, img, cv::Size(3, 3), 0.8);
    const std::vector<DetectedJunction> dets = detectJunctions(img);
    auto near = [&](const Eigen::Vector2d &p) {
        return std::any_of(dets.begin(), dets.end(), [&](const DetectedJunction &j) { return (j.pixel - p).norm() < 6.0; });
    };
    EXPECT_FALSE(near({500, 245})) << "the goal post's foot";
    EXPECT_TRUE(near({200, 420})) << "the same shape painted on the carpet";
}

TEST(CornerDetector, TracksTheSweepCornerThroughRenderedViews)
{
    const FieldModel field = spl2012();
    const Renderer renderer(field);
    const Sweep s = radialSweep(13, field, CameraId::Bottom);
    const CameraModel nominal(naoV6NominalIntrinsics());
    std::vector<std::vector<DetectedJunction>> dets;
    std::vector<CornerPrediction> preds;
    std::vector<Eigen::Vector2d> truth_px;
    for (std::size_t i = 0; i < s.commands.size(); ++i) {
        const RenderedFrame f = renderer.render(s.truth, CameraId::Bottom, s.commands[i], 900 + i);
        dets.push_back(detectJunctions(f.bgr));
        const CameraView nominal_view(nominal, robotFromCamera(s.truth.nominal_geometry,
                                                               CameraId::Bottom, s.commands[i]));
        preds.push_back(predictCorner(nominal_view, s.truth.nominal_placement, s.corner));
        auto px = s.truth.trueView(CameraId::Bottom, s.commands[i])
                      .groundToPixel(s.truth.placement.toRobot(s.corner.position));
        truth_px.push_back(px ? *px : Eigen::Vector2d(-1e9, -1e9));
    }
    const std::vector<int> match = trackCorner(dets, preds);
    int matched = 0, in_view = 0;
    for (std::size_t i = 0; i < match.size(); ++i) {
        const bool inside = truth_px[i].x() > 40 && truth_px[i].y() > 40 && truth_px[i].x() < 600 &&
                            truth_px[i].y() < 440;
        in_view += inside ? 1 : 0;
        if (match[i] < 0)
            continue;
        ++matched;
        // A match is the sweep's corner, never a neighbouring junction.
        EXPECT_LT((dets[i][std::size_t(match[i])].pixel - truth_px[i]).norm(), 3.0) << "view " << i;
    }
    EXPECT_GE(matched, int(0.85 * in_view));
}

// Hand labels of the real frames' junctions (tests/core/data/real_junctions.csv).
struct RealLabel {
    int point = 0;
    std::string camera;
    Eigen::Vector2d pixel = Eigen::Vector2d::Zero();
    char type = '?'; ///< L, T, X; '?' = neither a hit nor a false detection
    std::string note;
};

std::vector<RealLabel> readRealLabels(const std::filesystem::path &csv)
{
    std::vector<RealLabel> labels;
    std::ifstream in(csv);
    std::string line;
    bool header = true;
    while (std::getline(in, line)) {
        if (line.empty() || line[0] == '#')
            continue;
        if (header) {
            header = false;
            continue;
        }
        std::vector<std::string> cells;
        std::stringstream ss(line);
        for (std::string cell; cells.size() < 5 && std::getline(ss, cell, ',');)
            cells.push_back(cell);
        std::string note;
        std::getline(ss, note);
        if (cells.size() < 5 || cells[4].empty())
            continue;
        labels.push_back({std::stoi(cells[0]), cells[1],
                          Eigen::Vector2d(std::stod(cells[2]), std::stod(cells[3])), cells[4][0],
                          note});
    }
    return labels;
}

TEST(CornerDetector, FindsTheLabelledJunctionsOfRealNaoFrames)
{
    const std::filesystem::path dir = std::filesystem::path(HM_TEST_DATA_DIR) / "nao-v6-uva";
    ASSERT_TRUE(std::filesystem::exists(dir)) << "real frames missing at " << dir;
    const std::vector<RealLabel> labels =
        readRealLabels(std::filesystem::path(HM_SOURCE_DIR) / "tests/core/data/real_junctions.csv");
    ASSERT_FALSE(labels.empty());
    constexpr double kHitPx = 6.0;    // the labels' own accuracy
    constexpr double kIgnorePx = 12.0; // around a '?' label a detection is not counted
    const char *overlay_dir = std::getenv("HM_OVERLAY_DIR");
    auto xy = [](const Eigen::Vector2d &p) {
        return "(" + std::to_string(int(std::lround(p.x()))) + "," +
               std::to_string(int(std::lround(p.y()))) + ")";
    };
    int labelled = 0, found = 0, right_type = 0, detections = 0, false_dets = 0, frames = 0;
    for (int p = 1; p <= 5; ++p)
        for (const char *cam : {"top", "bottom"}) {
            const auto file = dir / ("point" + std::to_string(p)) / (std::string("image") + cam + ".jpg");
            const cv::Mat img = cv::imread(file.string());
            ASSERT_FALSE(img.empty()) << file;
            ++frames;
            const std::vector<DetectedJunction> dets = detectJunctions(img);
            std::ostringstream msg;
            msg << "point" << p << " " << cam << ":";
            std::vector<bool> explained(dets.size(), false);
            for (const RealLabel &l : labels) {
                if (l.point != p || l.camera != cam)
                    continue;
                int best = -1;
                double bd = 1e9;
                for (std::size_t i = 0; i < dets.size(); ++i) {
                    const double d = (dets[i].pixel - l.pixel).norm();
                    if (d < bd) {
                        bd = d;
                        best = int(i);
                    }
                }
                if (l.type == '?') {
                    for (std::size_t i = 0; i < dets.size(); ++i)
                        explained[i] = explained[i] || (dets[i].pixel - l.pixel).norm() < kIgnorePx;
                    continue;
                }
                ++labelled;
                if (best >= 0 && bd <= kHitPx) {
                    ++found;
                    explained[std::size_t(best)] = true;
                    const char t = toString(dets[std::size_t(best)].type)[0];
                    right_type += t == l.type ? 1 : 0;
                    msg << " " << l.type << xy(l.pixel) << " found as " << t << " at "
                        << std::fixed << std::setprecision(1) << bd << " px;";
                } else {
                    msg << " " << l.type << xy(l.pixel) << " MISSED;";
                }
            }
            for (std::size_t i = 0; i < dets.size(); ++i) {
                EXPECT_TRUE(std::isfinite(dets[i].pixel.x()) && std::isfinite(dets[i].pixel.y()));
                EXPECT_GE(dets[i].arms.size(), 2u);
                ++detections;
                if (!explained[i]) {
                    ++false_dets;
                    msg << " FALSE " << toString(dets[i].type) << " at " << xy(dets[i].pixel) << ";";
                }
            }
            std::cout << msg.str() << "\n";
            if (overlay_dir) {
                // Detections as drawJunctions draws them, the hand labels as small yellow crosses
                // (grey: '?').
                cv::Mat overlay = drawJunctions(img, dets);
                for (const RealLabel &l : labels)
                    if (l.point == p && l.camera == cam)
                        cv::drawMarker(overlay, cv::Point(int(l.pixel.x()), int(l.pixel.y())),
                                       l.type == '?' ? cv::Scalar(160, 160, 160)
                                                     : cv::Scalar(0, 255, 255),
                                       cv::MARKER_CROSS, 9, 1);
                cv::imwrite(std::string(overlay_dir) + "/real-point" + std::to_string(p) + "-" + cam +
                                "-junctions.png",
                            overlay);
            }
        }
    EXPECT_EQ(frames, 10);
    std::cout << "real frames: " << labelled << " labelled junctions, " << found << " found within "
              << kHitPx << " px, " << right_type << " with the right type; " << detections
              << " detections, " << false_dets << " false\n";
    // Measured: 9 of 9 found with the right type, 0 false (docs/intrinsic.md).
    ASSERT_EQ(labelled, 9);
    EXPECT_EQ(right_type, 9) << "labelled junctions found within " << kHitPx << " px, right type";
    EXPECT_EQ(false_dets, 0) << "detections where no junction is labelled";
}

// --- planner and coverage ----------------------------------------------------------------------

TEST(RadialSweepPlan, CentresFirstThenReachesOuterRadii)
{
    const HeadGeometry g = HeadGeometry::naoNominal();
    const CameraModel model(naoV6NominalIntrinsics());
    const Eigen::Vector3d corner(1800.0, 300.0, 0.0);
    auto plan = planRadialSweep(g, model, CameraId::Bottom, corner);
    ASSERT_TRUE(plan.ok()) << plan.message();
    std::vector<Eigen::Vector2d> px;
    for (const HeadAngles &a : *plan) {
        auto p = CameraView(model, robotFromCamera(g, CameraId::Bottom, a))
                     .robotToPixel(corner);
        ASSERT_TRUE(p.has_value());
        px.push_back(*p);
    }
    const Intrinsics &in = model.intrinsics();
    EXPECT_LT((px.front() - Eigen::Vector2d(in.u0, in.v0)).norm(), 1e-3);
    const RadialCoverage c = radialCoverage(px, in);
    // Rings reach 92 % of the half-size along each direction; the outer ring of the score (beyond
    // 78 % of the corner radius) is reached only on the diagonals.
    EXPECT_GT(c.max_radius_fraction, 0.75);
    EXPECT_GT(c.score, 0.6);
    EXPECT_TRUE(c.warnings.empty());
}

TEST(RadialSweepPlan, SimulatorPlanBringsTheCornerToTheImageEdgesDespiteTheRobotsErrors)
{
    // The plan knows only the nominal robot; the corner lands tens of pixels from where it aims.
    // Whatever the shift, views must reach the left, right and top edges, where r^4 and r^8 show.
    const FieldModel field = spl2012();
    for (std::uint64_t seed : {31u, 32u, 33u}) {
        const Sweep s = radialSweep(seed, field, CameraId::Bottom);
        const auto obs = simulateRadialObservations(s.truth, field, CameraId::Bottom, s.corner,
                                                    s.commands, 0.0, seed);
        ASSERT_GE(obs.size(), 30u) << "seed " << seed;
        double u_min = 1e9, u_max = -1e9, v_min = 1e9;
        std::vector<Eigen::Vector2d> px;
        for (const RadialObservation &o : obs) {
            u_min = std::min(u_min, o.corner_px.x());
            u_max = std::max(u_max, o.corner_px.x());
            v_min = std::min(v_min, o.corner_px.y());
            px.push_back(o.corner_px);
        }
        const Intrinsics in = s.truth.bottom.intrinsics;
        EXPECT_LT(u_min, 0.12 * in.width) << "seed " << seed;
        EXPECT_GT(u_max, 0.88 * in.width) << "seed " << seed;
        EXPECT_LT(v_min, 0.12 * in.height) << "seed " << seed;
        const RadialCoverage c = radialCoverage(px, in);
        EXPECT_GT(c.max_radius_fraction, 0.8) << "seed " << seed;
        EXPECT_GE(c.outer_views, 8) << "seed " << seed;
    }
}

TEST(RadialSweepPlan, BothCamerasTakeTheRowsBetweenAndTheTopCameraAlsoTheColumnsBetween)
{
    // With the grid's rows alone the bottom camera saw the corner in 48-67 views and the top
    // camera, which the pitch limit keeps from a near corner's upper rows, in two thirds of that;
    // at 0.5 px noise their field errors reached 0.41 and 0.45 px (docs/intrinsic.md). With the
    // rows halfway between each camera sees it in about twice as many (the top camera 68-90).
    // The top camera also takes the columns halfway between, so that it sees the corner in more
    // views than the bottom camera, not a third fewer.
    const FieldModel field = spl2012();
    for (std::uint64_t seed : {31u, 32u, 33u}) {
        std::array<std::size_t, 2> views{};
        for (CameraId cam : {CameraId::Bottom, CameraId::Top}) {
            const Sweep s = radialSweep(seed, field, cam);
            views[cam == CameraId::Top] =
                simulateRadialObservations(s.truth, field, cam, s.corner, s.commands, 0.0, seed).size();
        }
        std::printf("[ measured ] seed %u: bottom %zu views, top %zu\n", unsigned(seed), views[0], views[1]);
        EXPECT_GE(views[0], 90u) << "seed " << seed;
        EXPECT_GE(views[1], 120u) << "seed " << seed;
        EXPECT_GT(views[1], views[0]) << "seed " << seed;
    }
}

TEST(RadialSweepPlan, WarnsWhenOnlyTheCentreIsCovered)
{
    const Intrinsics in = naoV6NominalIntrinsics();
    std::vector<Eigen::Vector2d> px;
    for (int i = 0; i < 20; ++i)
        px.emplace_back(in.u0 + 30.0 * std::cos(i), in.v0 + 30.0 * std::sin(i));
    const RadialCoverage c = radialCoverage(px, in);
    EXPECT_LT(c.score, 0.3);
    bool centre_warning = false;
    for (const auto &w : c.warnings)
        centre_warning = centre_warning || w.find("only near the centre") != std::string::npos;
    EXPECT_TRUE(centre_warning);
}

// --- the fit -----------------------------------------------------------------------------------

TEST(RadialFit, RecoversTheTrueLensFromNoiseFreeObservations)
{
    // Consistency: with exact pixels the only errors left are the robot's (placement, servo,
    // mounts, encoder noise), which the jointly estimated pose terms must absorb completely.
    const FieldModel field = spl2012();
    const Sweep s = radialSweep(1, field, CameraId::Bottom);
    const auto obs = simulateRadialObservations(s.truth, field, CameraId::Bottom, s.corner,
                                                s.commands, 0.0, 1);
    RadialFitOptions o;
    o.camera = CameraId::Bottom;
    o.initial = naoV6NominalIntrinsics();
    auto fit = fitRadialDistortion(obs, o);
    ASSERT_TRUE(fit.ok()) << fit.message();
    const FieldError e = distortionFieldError(fit->cameraModel(), s.truth.bottom.model());
    EXPECT_LT(e.rms_px, 0.1);
    EXPECT_LT(e.max_px, 0.4);
    EXPECT_NEAR(fit->intrinsics.fx, s.truth.bottom.intrinsics.fx, 1.0);
    EXPECT_NEAR(fit->intrinsics.u0, s.truth.bottom.intrinsics.u0, 1.5);
    EXPECT_GE(fit->alternation_iterations, 1);
    EXPECT_GE(fit->lm_gain, 1.0); // the joint refinement never makes it worse
}

TEST(RadialFit, DistortionFieldErrorAtHalfPixelNoiseOnRandomRobots)
{
    const FieldModel field = spl2012();
    double sum_sq = 0.0;
    int n = 0;
    for (std::uint64_t seed : {1u, 2u, 3u}) {
        const Sweep s = radialSweep(seed, field, CameraId::Bottom);
        const auto obs = simulateRadialObservations(s.truth, field, CameraId::Bottom, s.corner,
                                                    s.commands, 0.5, seed);
        RadialFitOptions o;
        o.camera = CameraId::Bottom;
        o.initial = naoV6NominalIntrinsics();
        auto fit = fitRadialDistortion(obs, o);
        ASSERT_TRUE(fit.ok()) << fit.message();
        const FieldError e = distortionFieldError(fit->cameraModel(), s.truth.bottom.model());
        const FieldError before =
            distortionFieldError(CameraModel(naoV6NominalIntrinsics()), s.truth.bottom.model());
        // The residual matches the noise: the model explains the data.
        EXPECT_NEAR(fit->arm_rms_px, 0.5, 0.1);
        EXPECT_LT(e.rms_px, std::max(0.5, 0.2 * before.rms_px)) << "seed " << seed;
        EXPECT_GT(fit->k_u_std[0], 0.0);
        sum_sq += e.rms_px * e.rms_px;
        ++n;
    }
    // Issue 4's target is 0.3 px; see docs/intrinsic.md for the per-seed numbers.
    EXPECT_LT(std::sqrt(sum_sq / n), 0.3);
}

TEST(RadialFit, MisplacedLandmarksAreRejected)
{
    // Now and then the junction taken for a landmark is another one, or one the border cut: a
    // rendered sweep of robot 7's bottom camera from (-2140, 770) had one 24 px off. The detector
    // gives a junction's standard error from two long lines intersected, a few hundredths of a
    // pixel, so it pulled u0 10 px off and the field error to 0.78 px (0.06 px without it).
    // Here: exact observations at 0.5 px noise, every landmark claiming 0.04 px as the detector's
    // do, and the first landmark of three views 11-22 px off. The fit must come within a little of
    // the same sweep's fit without them, reject every misplaced landmark (and few others) and say
    // so.
    const FieldModel field = spl2012();
    for (std::uint64_t seed : {1u, 7u}) {
        const Sweep s = radialSweep(seed, field, CameraId::Bottom);
        auto clean = simulateRadialObservations(s.truth, field, CameraId::Bottom, s.corner,
                                                s.commands, 0.5, seed);
        int landmarks = 0, misplaced = 0;
        for (RadialObservation &o : clean)
            for (RadialLandmark &l : o.landmarks) {
                l.sigma_px = 0.04;
                ++landmarks;
            }
        auto bad = clean;
        for (std::size_t v = 0; v < bad.size(); ++v) {
            if (misplaced < 3 && v % 7 == 3 && !bad[v].landmarks.empty()) {
                bad[v].landmarks.front().px += Eigen::Vector2d(-22.0, 9.0) * (0.5 + 0.25 * misplaced);
                ++misplaced;
            }
        }
        ASSERT_GT(landmarks, 10) << "seed " << seed << ": the sweep should see other junctions";
        ASSERT_EQ(misplaced, 3);
        RadialFitOptions o;
        o.camera = CameraId::Bottom;
        o.initial = naoV6NominalIntrinsics();
        auto a = fitRadialDistortion(clean, o);
        auto b = fitRadialDistortion(bad, o);
        ASSERT_TRUE(a.ok()) << a.message();
        ASSERT_TRUE(b.ok()) << b.message();
        const double ea = distortionFieldError(a->cameraModel(), s.truth.bottom.model()).rms_px;
        const double eb = distortionFieldError(b->cameraModel(), s.truth.bottom.model()).rms_px;
        std::printf("[ measured ] robot %d bottom camera, %d landmarks, %d misplaced: clean %.3f px, "
                    "three misplaced %.3f px, u0 %+.2f -> %+.2f px off\n",
                    int(seed), landmarks, misplaced, ea, eb, a->intrinsics.u0 - s.truth.bottom.intrinsics.u0,
                    b->intrinsics.u0 - s.truth.bottom.intrinsics.u0);
        EXPECT_LT(eb, ea + 0.05) << "seed " << seed;
        // Every misplaced one rejected, and few honest ones with them.
        int rejected = 0;
        for (const std::string &w : b->warnings)
            if (w.find(" landmark junctions rejected") != std::string::npos)
                rejected = std::stoi(w);
        EXPECT_GE(rejected, misplaced) << "seed " << seed;
        EXPECT_LE(rejected, misplaced + landmarks / 20) << "seed " << seed;
    }
}

TEST(RadialFit, TwoSweepsFromTwoPlacementsMeetTheTargetOnBothCameras)
{
    // One sweep leaves the top camera of robot 24 at 0.37 px (docs/intrinsic.md): a second sweep
    // of another corner from another spot brings new views and decorrelates what one placement's
    // views share. Issue 4's target, 0.3 px at 0.5 px noise, for each camera of each robot.
    const FieldModel field = spl2012();
    for (std::uint64_t seed : {1u, 24u}) {
        for (CameraId cam : {CameraId::Bottom, CameraId::Top}) {
            const Sweep a = radialSweep(seed, field, cam);
            const Sweep b = secondRadialSweep(seed, field, cam);
            ASSERT_GT((a.corner.position - b.corner.position).norm(), 500.0);
            auto obs = simulateRadialObservations(a.truth, field, cam, a.corner, a.commands, 0.5, seed);
            auto more = simulateRadialObservations(b.truth, field, cam, b.corner, b.commands, 0.5, seed + 777);
            for (RadialObservation &o : more)
                o.sweep = 1;
            RadialFitOptions o;
            o.camera = cam;
            o.initial = naoV6NominalIntrinsics();
            auto one = fitRadialDistortion(obs, o);
            obs.insert(obs.end(), more.begin(), more.end());
            auto both = fitRadialDistortion(obs, o);
            ASSERT_TRUE(one.ok()) << one.message();
            ASSERT_TRUE(both.ok()) << both.message();
            const double e1 = distortionFieldError(one->cameraModel(), a.truth.camera(cam).model()).rms_px;
            const double e2 = distortionFieldError(both->cameraModel(), a.truth.camera(cam).model()).rms_px;
            std::printf("[ measured ] robot %d %s camera: one sweep %.3f px, two %.3f px\n", int(seed),
                        toString(cam).c_str(), e1, e2);
            EXPECT_LT(e2, 0.3) << "robot " << seed << " " << toString(cam) << " (one sweep: " << e1 << ")";
        }
    }
}

TEST(RadialFit, CrossValidationPrefersThePerAxisModelWhenTheAxesDiffer)
{
    // A lens whose v axis bends 40 % more than its u axis: one Brown polynomial for both axes
    // cannot follow it, and the held-out views say so.
    const FieldModel field = spl2012();
    Sweep s = radialSweep(3, field, CameraId::Bottom);
    Distortion &d = s.truth.bottom.distortion;
    d = Distortion::perAxis(d.k_u, {1.4 * d.k_u[0], d.k_u[1], d.k_u[2]});
    ASSERT_TRUE(s.truth.bottom.model().monotonicOverImage());
    const auto obs = simulateRadialObservations(s.truth, field, CameraId::Bottom, s.corner,
                                                s.commands, 0.5, 3);
    RadialFitOptions o;
    o.camera = CameraId::Bottom;
    o.initial = naoV6NominalIntrinsics();
    auto choice = fitRadialChoosingModel(obs, o, 3);
    ASSERT_TRUE(choice.ok()) << choice.message();
    // Both are reported, each with its held-out residual.
    EXPECT_EQ(choice->per_axis.model, DistortionModel::PerAxisRadial);
    EXPECT_EQ(choice->brown.model, DistortionModel::Brown);
    ASSERT_GT(choice->per_axis.cv_rms_px, 0.0);
    ASSERT_GT(choice->brown.cv_rms_px, 0.0);
    EXPECT_LT(choice->per_axis.cv_rms_px, choice->brown.cv_rms_px) << choice->per_axis.cv_rms_px << " " << choice->brown.cv_rms_px;
    EXPECT_EQ(choice->chosen.model, DistortionModel::PerAxisRadial);
    // Held out, the views cannot fit better than the noise allows: never far below the
    // in-sample arm residual (each held-out view only gets its own head corrections).
    EXPECT_GT(choice->per_axis.cv_rms_px, 0.8 * choice->per_axis.arm_rms_px);
    EXPECT_LT(distortionFieldError(choice->chosen.cameraModel(), s.truth.bottom.model()).rms_px, 0.5);
}

TEST(RadialFit, RefusesTooFewViews)
{
    const FieldModel field = spl2012();
    const Sweep s = radialSweep(2, field, CameraId::Bottom);
    auto obs = simulateRadialObservations(s.truth, field, CameraId::Bottom, s.corner, s.commands,
                                          0.5, 2);
    obs.resize(5);
    RadialFitOptions o;
    o.initial = naoV6NominalIntrinsics();
    auto fit = fitRadialDistortion(obs, o);
    ASSERT_FALSE(fit.ok());
    EXPECT_NE(fit.message().find("5 views"), std::string::npos) << fit.message();
}

TEST(RadialSweep, AFailedFitSaysWhyTheFramesGaveNoViews)
{
    // A sweep whose frames show bare carpet (the corner never in sight): the error names the
    // camera, the missing views and what happened in the frames, with the first one.
    namespace fs = std::filesystem;
    const fs::path dir = fs::temp_directory_path() / ("hm_test_lost_corner_" + std::to_string(::getpid()));
    fs::remove_all(dir);
    SimulateOptions o;
    o.seed = 4;
    auto set = simulateImageSet(SimTruth::random(4, spl2012()), Plan::RadialSweep, dir.string(), o);
    ASSERT_TRUE(set.ok()) << set.message();
    const cv::Mat carpet(480, 640, CV_8UC3, cv::Scalar(40, 140, 50));
    for (const FrameInfo &f : set->frames)
        ASSERT_TRUE(cv::imwrite((dir / f.file).string(), carpet));
    auto cal = calibrateIntrinsics({dir.string()}, std::nullopt, {}, CameraId::Bottom);
    fs::remove_all(dir);
    ASSERT_FALSE(cal.ok());
    const std::string &why = cal.message();
    EXPECT_NE(why.find("bottom camera"), std::string::npos) << why;
    EXPECT_NE(why.find("0 views"), std::string::npos) << why;
    EXPECT_NE(why.find("lost the L corner"), std::string::npos) << why;
    EXPECT_NE(why.find("(no L junction near"), std::string::npos) << why;
    EXPECT_NE(why.find("frames/0000.png"), std::string::npos) << why;
}

TEST(RadialSweep, TheSweptCornerIsTheOneTheSweepKeepsInViewNotAnotherPassingTheCentre)
{
    // A radial sweep of the top camera, plus one view that puts another L corner of the field
    // exactly on the image centre, nearer than any view puts the swept corner (encoder noise
    // keeps those a pixel or so off). Taking the corner nearest the centre in any view swept the
    // wrong corner and lost nearly every view; the sweep keeps its own corner in view.
    namespace fs = std::filesystem;
    const fs::path dir = fs::temp_directory_path() / ("hm_test_swept_corner_" + std::to_string(::getpid()));
    fs::remove_all(dir);
    auto field = FieldModel::preset("spl2020");
    ASSERT_TRUE(field.ok());
    SimulateOptions o;
    o.seed = 2;
    auto set = simulateImageSet(SimTruth::random(1, *field), Plan::RadialSweep, dir.string(), o);
    ASSERT_TRUE(set.ok()) << set.message();
    const Intrinsics nominal = naoV6NominalIntrinsics();
    auto before = measureRadialSweep(*set, CameraId::Top, *field, 0, nominal);
    ASSERT_TRUE(before.ok()) << before.message();
    const Junction swept = before->corner;
    ASSERT_GT(before->views.size(), 40u);

    // The other corner: the nearest L the top camera can centre from the sweep's spot.
    const auto first = std::find_if(set->frames.begin(), set->frames.end(), [](const FrameInfo &f) {
        return f.camera == CameraId::Top && f.purpose == Purpose::RadialSweep;
    });
    ASSERT_NE(first, set->frames.end());
    const Placement at = first->placement->placement;
    std::optional<HeadAngles> aim;
    double best_mm = 1e18;
    for (const Junction &j : field->junctions()) {
        const double d = (j.position - swept.position).norm();
        if (j.type != JunctionType::L || d < 1.0 || d > best_mm)
            continue;
        const Eigen::Vector2d r = at.toRobot(j.position);
        auto a = aimCamera(HeadGeometry::naoNominal(), CameraModel(nominal), CameraId::Top,
                           Eigen::Vector3d(r.x(), r.y(), 0.0), Eigen::Vector2d(nominal.u0, nominal.v0),
                           first->head);
        if (a) {
            aim = *a;
            best_mm = d;
        }
    }
    ASSERT_TRUE(aim.has_value()) << "no other L corner in reach of the top camera";
    FrameInfo extra = *first;
    extra.head = *aim;
    set->frames.push_back(extra);

    auto after = measureRadialSweep(*set, CameraId::Top, *field, 0, nominal);
    fs::remove_all(dir);
    ASSERT_TRUE(after.ok()) << after.message();
    EXPECT_LT((after->corner.position - swept.position).norm(), 1.0)
        << "swept the corner at " << after->corner.position.transpose() << " instead of "
        << swept.position.transpose();
    EXPECT_GE(after->views.size(), before->views.size());
}

TEST(RadialSweep, EachPutDownIsASweepOfItsOwnEvenAtASpotSweptBefore)
{
    // Frames of a session: bottom and top radial sweeps from A, a pitch sweep from P, sweeps from
    // B, then A again (the robot put down there a second time, with a put-down error of its own),
    // a top frame recording no other spot between two bottom frames at B.
    const Placement A{-1340.0, 40.0, degToRad(135.0)}, B{-2140.0, 770.0, degToRad(125.0)},
        P{-1200.0, 0.0, 0.0};
    ImageSet set;
    set.dir = "session";
    auto add = [&](CameraId c, Purpose p, const Placement &at) {
        FrameInfo f;
        f.file = "frames/" + std::to_string(set.frames.size()) + ".png";
        f.camera = c;
        f.purpose = p;
        f.placement = FramePlacement{at, PlacementKind::Nominal};
        set.frames.push_back(f);
    };
    add(CameraId::Bottom, Purpose::RadialSweep, A); // 0
    add(CameraId::Bottom, Purpose::RadialSweep, A); // 1
    add(CameraId::Top, Purpose::RadialSweep, A);    // 2
    add(CameraId::Bottom, Purpose::PitchSweep, P);  // 3
    add(CameraId::Bottom, Purpose::RadialSweep, B); // 4
    add(CameraId::Top, Purpose::RadialSweep, B);    // 5
    add(CameraId::Bottom, Purpose::RadialSweep, B); // 6
    add(CameraId::Bottom, Purpose::RadialSweep, A); // 7
    add(CameraId::Top, Purpose::RadialSweep, A);    // 8
    auto bottom = radialSweeps(set, CameraId::Bottom);
    ASSERT_TRUE(bottom.ok()) << bottom.message();
    ASSERT_EQ(bottom->size(), 3u);
    EXPECT_EQ((*bottom)[0].frames, (std::vector<std::size_t>{0, 1}));
    EXPECT_EQ((*bottom)[1].frames, (std::vector<std::size_t>{4, 6}));
    EXPECT_EQ((*bottom)[2].frames, (std::vector<std::size_t>{7}));
    EXPECT_EQ((*bottom)[2].placement.x_mm, A.x_mm);
    auto top = radialSweeps(set, CameraId::Top);
    ASSERT_TRUE(top.ok()) << top.message();
    ASSERT_EQ(top->size(), 3u);
    EXPECT_EQ((*top)[1].frames, (std::vector<std::size_t>{5}));
    // A placement rounded in the manifest is the same put-down.
    set.frames[1].placement->placement.x_mm += 0.4;
    EXPECT_EQ(radialSweeps(set, CameraId::Bottom)->size(), 3u);
    // A radial-sweep frame without a placement is named.
    set.frames[6].placement.reset();
    auto bad = radialSweeps(set, CameraId::Bottom);
    ASSERT_FALSE(bad.ok());
    EXPECT_NE(bad.message().find("session/frames/6.png"), std::string::npos) << bad.message();
}

// --- the peer and the exports ------------------------------------------------------------------

TEST(IntrinsicPeer, OursFromLCornersVersusOpenCvFromAChessboardOnTheSameCamera)
{
    const FieldModel field = spl2012();
    const Sweep s = radialSweep(1, field, CameraId::Bottom);
    const CameraModel truth = s.truth.bottom.model();
    const auto obs = simulateRadialObservations(s.truth, field, CameraId::Bottom, s.corner,
                                                s.commands, 0.5, 1);
    RadialFitOptions o;
    o.initial = naoV6NominalIntrinsics();
    auto ours = fitRadialDistortion(obs, o);
    ASSERT_TRUE(ours.ok()) << ours.message();
    const FieldError e_ours = distortionFieldError(ours->cameraModel(), truth);

    const ChessboardSpec spec;
    const auto poses = chessboardPoses(truth, spec, 15, 1);
    const auto views = renderChessboardViews(truth, poses, spec, s.truth.imaging.blur_sigma_px,
                                             s.truth.imaging.noise_sigma, 1);
    auto cv = calibrateWithOpenCv(views, spec, cv::Size(640, 480));
    ASSERT_TRUE(cv.ok()) << cv.message();
    EXPECT_EQ(cv->views, 15);
    EXPECT_LT(cv->reprojection_rms_px, 0.2);
    const FieldErrorOpenCv e_cv = openCvFieldError(*cv, truth);
    RecordProperty("ours_field_rms_px", std::to_string(e_ours.rms_px));
    RecordProperty("opencv_field_rms_px", std::to_string(e_cv.rms_px));
    // The 0.3 px is met on average over robots (RadialFit test above, docs/intrinsic.md);
    // for one robot and one noise draw the error scatters by about +-0.05 px around it.
    EXPECT_LT(e_ours.rms_px, 0.35);
    EXPECT_LT(e_ours.rms_px, 1.5 * e_cv.rms_px)
        << "ours " << e_ours.rms_px << " px, OpenCV " << e_cv.rms_px << " px";
}

TEST(OpenCvExport, WritesFileStorageThatOpenCvReadsBack)
{
    const Intrinsics in = naoV6NominalIntrinsics();
    const CameraModel cam(in, Distortion::perAxis({-0.1, 0.02, 0.0}, {-0.08, 0.01, 0.0}));
    const std::string path =
        (std::filesystem::temp_directory_path() / "hm_test_opencv_export.yml").string();
    ASSERT_TRUE(writeOpenCvCalibration(path, cam).ok());
    cv::FileStorage fs(path, cv::FileStorage::READ);
    ASSERT_TRUE(fs.isOpened());
    cv::Mat K, D;
    int w = 0, h = 0;
    double approx = -1.0;
    fs["camera_matrix"] >> K;
    fs["distortion_coefficients"] >> D;
    fs["image_width"] >> w;
    fs["image_height"] >> h;
    fs["brown_approximation_rms_px"] >> approx;
    EXPECT_EQ(w, 640);
    EXPECT_EQ(h, 480);
    EXPECT_DOUBLE_EQ(K.at<double>(0, 0), in.fx);
    EXPECT_DOUBLE_EQ(K.at<double>(1, 2), in.v0);
    ASSERT_EQ(D.total(), 5u);
    EXPECT_LT(D.at<double>(0, 0), 0.0);
    // Axes differing by 20 % in k1 cannot be one Brown polynomial: the error is stated, not zero.
    EXPECT_GT(approx, 0.01);
    EXPECT_LT(approx, 2.0);
    std::filesystem::remove(path);
}

TEST(OpenCvExport, NearestBrownOfABrownLensIsExact)
{
    const CameraModel cam(naoV6NominalIntrinsics(), Distortion::brown(-0.12, 0.03, -0.01));
    auto b = nearestBrown(cam);
    ASSERT_TRUE(b.ok());
    EXPECT_LT(b->rms_px, 1e-9);
}

} // namespace
} // namespace hm
