// Extrinsic adjust against synthetic ground truth: render a random robot's pitch sweep, offset
// frames and a validation set, fit, and compare with the hidden truth. Tolerances follow from the
// noise: encoder 0.1 deg per reading, pixel noise of the renderer, and the spec of the issue.
#include "field_fixture.h"
#include "truth_lenses.h"
#include "hm/core/camera_offset.h"
#include "hm/core/distance_eval.h"
#include "hm/core/extrinsic_calibration.h"
#include "hm/core/extrinsic_fit.h"
#include "hm/core/line_scan.h"
#include "hm/core/pitch_profile.h"
#include "hm/core/profile_plot.h"
#include "hm/core/renderer.h"
#include "hm/core/robot_config.h"
#include "hm/core/simulated_camera_head.h"
#include "hm/core/simulation.h"
#include "hm/core/sweep_advice.h"
#include "hm/core/units.h"

#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <sstream>

#include <unistd.h>

using namespace hm;
namespace fs = std::filesystem;

namespace {

// The largest |fitted - true| angle correction of a camera over its swept range (0.25-degree
// grid), and the reading where it is.
struct ProfileMiss {
    double error_rad = 0.0;
    double at_rad = 0.0;
};

ProfileMiss worstProfileError(const PitchProfile &prof, const SimTruth &t, CameraId cam)
{
    ProfileMiss m;
    for (double q = prof.min_alpha_rad; q <= prof.max_alpha_rad; q += degToRad(0.25)) {
        const double e = std::abs(evaluateProfilePolynomial(prof, q) - t.trueCorrectionRad(cam, q));
        if (e > m.error_rad)
            m = {e, q};
    }
    return m;
}

using hmtest::spl2012;
using hmtest::trueLenses;

// What every fit of these tests runs with: a fixed tool version and date, so that provenance
// does not change between runs.
ExtrinsicRunOptions testRunOptions()
{
    ExtrinsicRunOptions ro;
    ro.tool_version = "test";
    ro.date_utc = "2026-01-01T00:00:00Z";
    return ro;
}

// One simulated robot, rendered once for the whole suite (rendering dominates the run time).
struct Scenario {
    SimTruth truth;
    fs::path dir;
    /// After an intrinsic calibration: the lens is known (here: the truth's).
    std::optional<ExtrinsicCalibration> calibration;
    /// With the nominal lens: the lens errors are absorbed by profile and placement.
    std::optional<ExtrinsicCalibration> nominal_lens;
    std::string error;
};

// The scenarios' folders go when the test process ends (each ctest case is a process of its own,
// and a scenario's frames are 350 MB).
struct ScenarioFolders {
    std::vector<fs::path> dirs;
    ~ScenarioFolders()
    {
        for (const fs::path &d : dirs) {
            std::error_code ec;
            fs::remove_all(d, ec);
        }
    }
};

Scenario &scenario(std::uint64_t seed = 5)
{
    static ScenarioFolders folders;
    static std::map<std::uint64_t, Scenario> cache;
    auto it = cache.find(seed);
    if (it != cache.end())
        return it->second;
    Scenario &s = cache[seed];
    s = [seed] {
        Scenario sc;
        const FieldModel field = spl2012();
        sc.truth = SimTruth::random(seed, field);
        sc.dir = fs::temp_directory_path() / ("hm_test_extrinsic_" + std::to_string(::getpid()) +
                                              "_" + std::to_string(seed));
        fs::remove_all(sc.dir);
        folders.dirs.push_back(sc.dir);
        SimulateOptions o;
        o.seed = seed;
        if (const char *draw = std::getenv("HM_TEST_DRAW")) // another noise draw of the same robots
            o.seed += static_cast<std::uint64_t>(std::atoll(draw));
        for (Plan p : {Plan::PitchSweep, Plan::Offset, Plan::Validation}) {
            auto r = simulateImageSet(sc.truth, p, (sc.dir / toString(p)).string(), o);
            if (!r) {
                sc.error = r.message();
                return sc;
            }
        }
        const ExtrinsicRunOptions ro = testRunOptions();
        const RobotConfig lens = trueLenses(sc.truth);
        const std::vector<std::string> sets = {(sc.dir / "pitch-sweep").string(),
                                               (sc.dir / "offset").string()};
        auto cal = calibrateExtrinsicFromSets(sets, &lens, ro);
        auto nom = calibrateExtrinsicFromSets(sets, nullptr, ro);
        if (!cal || !nom) {
            sc.error = !cal ? cal.message() : nom.message();
            return sc;
        }
        sc.calibration = *cal;
        sc.nominal_lens = *nom;
        return sc;
    }();
    return s;
}

// The sets of `plans` rendered with the robot put down at `station` (its put-down error as the
// truth has it) into a folder named `name` that goes when the test process ends. Empty on
// success, else what failed.
std::string renderPutDown(const SimTruth &robot, const Placement &station, const std::vector<Plan> &plans,
                          const std::string &name, fs::path &dir)
{
    static ScenarioFolders folders;
    dir = fs::temp_directory_path() / ("hm_test_extrinsic_" + name + "_" + std::to_string(::getpid()));
    fs::remove_all(dir);
    folders.dirs.push_back(dir);
    SimulateOptions o;
    o.put_downs = {station};
    for (Plan p : plans) {
        auto r = simulateImageSet(robot, p, (dir / toString(p)).string(), o);
        if (!r)
            return r.message();
    }
    return {};
}

// A robot put down at a station (pitch sweep and offset frames), fitted through the given lenses;
// `miss_mm` is the fitted placement's distance from the true one.
Result<ExtrinsicCalibration> fitPutDown(const SimTruth &robot, const Placement &station, const std::string &name,
                                        const RobotConfig &lens, double &miss_mm)
{
    fs::path dir;
    const std::string failed = renderPutDown(robot, station, {Plan::PitchSweep, Plan::Offset}, name, dir);
    if (!failed.empty())
        return makeError(failed);
    auto cal = calibrateExtrinsicFromSets({(dir / "pitch-sweep").string(), (dir / "offset").string()}, &lens,
                                          testRunOptions());
    if (cal) {
        const Placement &p = cal->fit.placements.front();
        const Placement truth = robot.putDownAt(station).placement;
        miss_mm = std::hypot(p.x_mm - truth.x_mm, p.y_mm - truth.y_mm);
    }
    return cal;
}

} // namespace

TEST(LineScan, FindsRenderedLinesOnTheCentreColumnToSubPixel)
{
    const FieldModel field = spl2012();
    const SimTruth truth = SimTruth::nominal(field);
    const Renderer renderer(field);
    RenderOptions opt;
    opt.degrade = false;
    const HeadAngles head{0.0, degToRad(-20.0)};
    const RenderedFrame f = renderer.render(truth, CameraId::Bottom, head, 1, opt);
    const CameraView view = truth.trueView(CameraId::Bottom, head);
    const double u0 = view.model().intrinsics().u0;
    const auto found = scanColumnForLines(f.bgr, u0);
    // Expected: each line crossing straight ahead projects to a row on the centre column.
    int matched = 0;
    for (const LineCrossing &c : field.crossingsAlongBearing(truth.placement, 0.0, 6000.0)) {
        auto px = view.groundToPixel({c.distance_mm, 0.0});
        auto next = view.groundToPixel({c.distance_mm + field.lineWidthMm(), 0.0});
        // Lines at least 3 px wide and clear of the image border must be found.
        if (!px || !next || !view.inImage(*px, 10.0) || std::abs(next->y() - px->y()) < 3.0)
            continue;
        double best = 1e9;
        for (const LineCrossingPx &l : found)
            best = std::min(best, std::abs(l.v_px - px->y()));
        EXPECT_LT(best, 0.3) << c.element << " at " << c.distance_mm << " mm";
        ++matched;
    }
    EXPECT_GE(matched, 2);
}

TEST(LineScan, RejectsAWhiteRobotStandingOnTheColumn)
{
    const FieldModel field = spl2012();
    SimTruth truth = SimTruth::nominal(field);
    truth.distractors = {{Distractor::Kind::Robot, truth.placement.toField({900.0, 0.0}), 280.0}};
    const Renderer renderer(field);
    RenderOptions opt;
    opt.labels = true;
    const HeadAngles head{0.0, degToRad(12.0)};
    const RenderedFrame f = renderer.render(truth, CameraId::Top, head, 1, opt);
    const double u0 = truth.top.intrinsics.u0;
    for (const LineCrossingPx &l : scanColumnForLines(f.bgr, u0)) {
        const int v = int(std::lround(l.v_px));
        EXPECT_NE(f.labels.at<std::uint8_t>(v, int(u0)), std::uint8_t(Label::Robot))
            << "a crossing at row " << l.v_px << " lies on the robot";
    }
}

TEST(ExtrinsicFit, RecoversPlacementProfileAndHeightOfARandomRobot)
{
    Scenario &s = scenario();
    ASSERT_TRUE(s.calibration.has_value()) << s.error;
    const ExtrinsicFit &fit = s.calibration->fit;
    const SimTruth &t = s.truth;
    // The search starts up to 150 mm / 5 degrees off; it must land close to the truth. The
    // heading absorbs the servo's yaw error (they rotate the view identically).
    const Placement &p = fit.placements.front();
    EXPECT_LT(std::hypot(p.x_mm - t.placement.x_mm, p.y_mm - t.placement.y_mm), 30.0);
    // The cameras' mount yaw errors rotate the view too; one heading serves both cameras.
    const double mount_yaw = 0.5 * (t.top.mount.yaw_rad + t.bottom.mount.yaw_rad);
    const double mount_spread = 0.5 * std::abs(t.top.mount.yaw_rad - t.bottom.mount.yaw_rad);
    EXPECT_LT(std::abs(p.heading_rad - t.placement.heading_rad - t.yaw_error_rad - mount_yaw),
              degToRad(0.3) + mount_spread);
    EXPECT_NEAR(fit.height_offset_mm, t.neck_height_mm - t.nominal_geometry.neck_height_mm, 5.0);
    // Standard errors of placement and height come with them. Over eight random robots in three
    // noise draws the errors ran 1.0-1.3 times the reported ones (RMS of z over x, y and height;
    // docs/extrinsic.md), at most 3.1.
    ASSERT_EQ(fit.placement_std.size(), 1u);
    const auto &sd = fit.placement_std.front();
    EXPECT_GT(sd[0], 0.1);
    EXPECT_LT(sd[0], 10.0);
    EXPECT_GT(sd[1], 0.1);
    EXPECT_LT(sd[1], 10.0);
    EXPECT_GT(radToDeg(sd[2]), 0.01);
    EXPECT_LT(radToDeg(sd[2]), 0.5);
    EXPECT_LT(std::abs(p.x_mm - t.placement.x_mm), 4.0 * sd[0]);
    EXPECT_LT(std::abs(p.y_mm - t.placement.y_mm), 4.0 * sd[1]);
    EXPECT_GT(fit.height_offset_std_mm, 0.05);
    EXPECT_LT(std::abs(fit.height_offset_mm - (t.neck_height_mm - t.nominal_geometry.neck_height_mm)),
              4.0 * fit.height_offset_std_mm);
    // The cameras' mount roll and the top's yaw relative to the bottom's (seen through lines met
    // obliquely). Over eight random robots the roll came within 2.8 of its standard errors (0.2
    // deg), the yaw within 0.25 deg (its standard error, 0.03-0.05 deg, is optimistic: the
    // bottom camera's yaw is taken into the heading, where it turns the view by a constant).
    for (CameraId cam : {CameraId::Bottom, CameraId::Top}) {
        const std::size_t c = cam == CameraId::Top ? 1 : 0;
        EXPECT_GT(radToDeg(fit.mount_roll_std_rad[c]), 0.02) << toString(cam);
        EXPECT_LT(radToDeg(fit.mount_roll_std_rad[c]), 0.6) << toString(cam);
        EXPECT_NEAR(fit.mount_roll_rad[c], t.mountError(cam).roll_rad, 4.0 * fit.mount_roll_std_rad[c]) << toString(cam);
    }
    EXPECT_EQ(fit.mount_yaw_rad[0], 0.0);
    EXPECT_GT(fit.mount_yaw_std_rad[1], 0.0);
    EXPECT_NEAR(radToDeg(fit.mount_yaw_rad[1]),
                radToDeg(t.mountError(CameraId::Top).yaw_rad - t.mountError(CameraId::Bottom).yaw_rad), 0.3);
    std::printf("[ measured ] mount roll bottom %.2f +- %.2f (true %.2f), top %.2f +- %.2f (true %.2f), "
                "top yaw %.2f +- %.2f (true %.2f) deg\n",
                radToDeg(fit.mount_roll_rad[0]), radToDeg(fit.mount_roll_std_rad[0]),
                radToDeg(t.mountError(CameraId::Bottom).roll_rad), radToDeg(fit.mount_roll_rad[1]),
                radToDeg(fit.mount_roll_std_rad[1]), radToDeg(t.mountError(CameraId::Top).roll_rad),
                radToDeg(fit.mount_yaw_rad[1]), radToDeg(fit.mount_yaw_std_rad[1]),
                radToDeg(t.mountError(CameraId::Top).yaw_rad - t.mountError(CameraId::Bottom).yaw_rad));
    std::printf("[ measured ] placement %.1f +- %.1f, %.1f +- %.1f mm off; height %.1f +- %.1f mm off\n",
                p.x_mm - t.placement.x_mm, sd[0], p.y_mm - t.placement.y_mm, sd[1],
                fit.height_offset_mm - (t.neck_height_mm - t.nominal_geometry.neck_height_mm),
                fit.height_offset_std_mm);
    // Profile: the servo error plus the camera's tilt error, over the swept range.
    for (CameraId cam : {CameraId::Bottom, CameraId::Top}) {
        const auto &prof = cam == CameraId::Top ? fit.top_angle : fit.bottom_angle;
        ASSERT_TRUE(prof.has_value());
        EXPECT_LT(radToDeg(worstProfileError(*prof, t, cam).error_rad), 0.2) << toString(cam);
        // The reported uncertainty is honest: the constant term's standard error is small but not
        // absurdly so for 0.1-degree encoder noise.
        EXPECT_GT(radToDeg(prof->std_errors.at(0)), 0.001);
        EXPECT_LT(radToDeg(prof->std_errors.at(0)), 0.1);
    }
    EXPECT_GT(fit.points, 200);
    EXPECT_FALSE(fit.stop_reason.empty());
    EXPECT_FALSE(fit.candidates.empty());
}

// The mount roll goes into the configuration, and where pixels become ground points it turns
// them: away from the centre column (where the roll shows most) the ground points of a frame
// come out nearer the truth with it than without.
TEST(ExtrinsicFit, TheMountRollInTheConfigurationImprovesOffCentrePixels)
{
    Scenario &s = scenario();
    ASSERT_TRUE(s.calibration.has_value()) << s.error;
    const RobotConfig &cfg = s.calibration->config;
    const SimTruth &t = s.truth;
    // Through the nominal lens the roll takes up the lens's errors: not written, and said so.
    ASSERT_TRUE(s.nominal_lens.has_value());
    EXPECT_FALSE(s.nominal_lens->config.bottom.mount.has_value());
    EXPECT_FALSE(s.nominal_lens->config.top.mount.has_value());
    EXPECT_TRUE(std::any_of(s.nominal_lens->warnings.begin(), s.nominal_lens->warnings.end(),
                            [](const std::string &w) { return w.find("mount roll") != std::string::npos; }));
    const RobotConfig back = *RobotConfig::parse(cfg.toXml(), "test");
    for (CameraId cam : {CameraId::Bottom, CameraId::Top}) {
        ASSERT_TRUE(back.camera(cam).mount.has_value()) << toString(cam);
        EXPECT_EQ(back.camera(cam).mount->roll_rad, cfg.camera(cam).mount->roll_rad);
        EXPECT_GT(back.camera(cam).mount->roll_std_rad, 0.0);
        const PitchProfile &prof = *cfg.camera(cam).pitch_profile;
        const CameraModel lens = t.camera(cam).model();
        const HeadAngles reading{0.0, 0.5 * (prof.min_alpha_rad + prof.max_alpha_rad)};
        const CameraView truth_view = t.trueView(cam, reading);
        double ss_with = 0.0, ss_without = 0.0;
        int n = 0;
        for (double u : {40.0, 100.0, 540.0, 600.0})
            for (double v = 60.0; v <= 420.0; v += 40.0) {
                const GroundPoint truth_point = truth_view.pixelToGround({u, v});
                if (!truth_point.onGround() || truth_point.distance_mm > 4000.0)
                    continue;
                const GroundPoint with = triangulate(t.nominal_geometry, cam, reading, lens, prof, {u, v},
                                                     MountCorrection{cfg.camera(cam).mount->roll_rad, 0.0});
                const GroundPoint without = triangulate(t.nominal_geometry, cam, reading, lens, prof, {u, v});
                ASSERT_TRUE(with.onGround() && without.onGround());
                // Relative to the distance, as the evaluation weighs errors.
                ss_with += (with.robot_xy_mm - truth_point.robot_xy_mm).squaredNorm() /
                           (truth_point.distance_mm * truth_point.distance_mm);
                ss_without += (without.robot_xy_mm - truth_point.robot_xy_mm).squaredNorm() /
                              (truth_point.distance_mm * truth_point.distance_mm);
                ++n;
            }
        ASSERT_GT(n, 10) << toString(cam);
        const double rms_with = 100.0 * std::sqrt(ss_with / n), rms_without = 100.0 * std::sqrt(ss_without / n);
        std::printf("[ measured ] %s camera, %d off-centre pixels: ground point error %.2f %% RMS with the mount roll "
                    "(%.2f deg, truth %.2f), %.2f %% without\n",
                    toString(cam).c_str(), n, rms_with, radToDeg(cfg.camera(cam).mount->roll_rad),
                    radToDeg(t.mountError(cam).roll_rad), rms_without);
        EXPECT_LT(rms_with, rms_without) << toString(cam);
    }
}

TEST(ExtrinsicFit, EachCameraGetsTheDegreeItsHeldOutFramesPredictBest)
{
    Scenario &s = scenario();
    ASSERT_TRUE(s.calibration.has_value()) << s.error;
    const ExtrinsicFit &fit = s.calibration->fit;
    for (int c = 0; c < 2; ++c) {
        const auto &prof = c == 1 ? fit.top_angle : fit.bottom_angle;
        ASSERT_TRUE(prof.has_value());
        int best = -1;
        double best_rms = 1e9;
        for (const ProfileCandidate &cand : fit.candidates) {
            if (cand.form != PitchProfile::Form::AngleCorrection) {
                EXPECT_LT(cand.cv_rms_deg[std::size_t(c)], 0.0) << "the polynomial form has no angle residual";
                continue;
            }
            // Held-out residuals cannot beat the 0.1-degree encoder noise of their own frames.
            EXPECT_GT(cand.cv_rms_deg[std::size_t(c)], 0.05);
            if (cand.cv_rms_deg[std::size_t(c)] < best_rms) {
                best_rms = cand.cv_rms_deg[std::size_t(c)];
                best = cand.degree;
            }
        }
        EXPECT_EQ(prof->degree, best) << (c == 1 ? "top" : "bottom");
    }
    // The headline degree is the bottom camera's.
    ASSERT_TRUE(fit.bottom.has_value());
    EXPECT_EQ(fit.degree, fit.bottom->degree);
}

TEST(ExtrinsicFit, OneServoTiesTheCamerasProfilesWhereTheirSweepsOverlap)
{
    // The same sets with the cameras' profiles fitted independently: the true corrections of the
    // two cameras differ by a constant (one servo, two tilts), so where the sweeps overlap the
    // tied slopes must agree better, and the top camera's frames must narrow the bottom
    // camera's correction at its steep end, where it looks at the robot's feet.
    Scenario &s = scenario();
    ASSERT_TRUE(s.calibration.has_value()) << s.error;
    const RobotConfig lens = trueLenses(s.truth);
    ExtrinsicRunOptions ro;
    ro.date_utc = "2026-01-01T00:00:00Z";
    ro.fit.servo_tie_slope_std = 0.0;
    auto loose = calibrateExtrinsicFromSets({(s.dir / "pitch-sweep").string(), (s.dir / "offset").string()},
                                            &lens, ro);
    ASSERT_TRUE(loose.ok()) << loose.message();
    const ExtrinsicFit &tied = s.calibration->fit, &free = loose->fit;
    ASSERT_TRUE(tied.bottom_angle && tied.top_angle && free.bottom_angle && free.top_angle);
    const double lo = std::max(tied.bottom_angle->min_alpha_rad, tied.top_angle->min_alpha_rad);
    const double hi = std::min(tied.bottom_angle->max_alpha_rad, tied.top_angle->max_alpha_rad);
    ASSERT_GT(hi - lo, degToRad(5.0)) << "the sweeps should overlap by several degrees";
    const auto worstSlopeGap = [&](const ExtrinsicFit &f) {
        double worst = 0.0;
        const double h = degToRad(0.25);
        for (double q = lo + h; q <= hi - h; q += degToRad(0.5)) {
            const auto slope = [&](const PitchProfile &p) {
                return (evaluateProfilePolynomial(p, q + h) - evaluateProfilePolynomial(p, q - h)) / (2 * h);
            };
            worst = std::max(worst, std::abs(slope(*f.bottom_angle) - slope(*f.top_angle)));
        }
        return worst;
    };
    std::printf("slopes' largest gap over %.1f..%.1f deg: %.4f independent, %.4f tied; bottom std at %.1f deg: "
                "%.3f -> %.3f deg\n",
                radToDeg(lo), radToDeg(hi), worstSlopeGap(free), worstSlopeGap(tied), radToDeg(hi),
                radToDeg(angleProfileStdRad(free, CameraId::Bottom, hi)),
                radToDeg(angleProfileStdRad(tied, CameraId::Bottom, hi)));
    EXPECT_LT(worstSlopeGap(tied), 0.5 * worstSlopeGap(free));
    EXPECT_LT(worstSlopeGap(tied), 3.0 * ExtrinsicOptions{}.servo_tie_slope_std);
    EXPECT_LT(angleProfileStdRad(tied, CameraId::Bottom, hi), angleProfileStdRad(free, CameraId::Bottom, hi));
    ro.fit.servo_tie_slope_std = -1.0;
    auto bad = calibrateExtrinsicFromSets({(s.dir / "pitch-sweep").string()}, &lens, ro);
    ASSERT_FALSE(bad.ok());
    EXPECT_NE(bad.message().find("servo tie"), std::string::npos) << bad.message();
}

// A set of the scenario's own in a folder beside it: `frames` (taken from one of the scenario's
// sets, `from`) with their files copied there. Tests that need a changed set start from it.
fs::path copyOfScenarioSet(const Scenario &s, const std::string &from, const std::string &to,
                           const std::vector<FrameInfo> &frames)
{
    auto source = ImageSet::read((s.dir / from).string());
    EXPECT_TRUE(source.ok()) << source.message();
    const fs::path dir = s.dir / to;
    fs::remove_all(dir);
    fs::create_directories(dir / "frames");
    ImageSet copy = *source;
    copy.dir = dir.string();
    copy.frames = frames;
    for (const FrameInfo &f : frames)
        fs::copy_file(s.dir / from / f.file, dir / f.file);
    EXPECT_TRUE(copy.writeManifest().ok());
    return dir;
}

TEST(ExtrinsicFit, OffsetFramesThatGiveNoOffsetLeaveTheProfilesAndTheSweepsOffset)
{
    // Another robot 0.5 m ahead hid the mark from the bottom camera in every offset view (random
    // robot 42): the offset frames cannot give the offset, but the sweep still gives the
    // profiles, and its own offset (the cameras' profiles where they overlap) takes the frames'
    // place, with a warning that says why.
    Scenario &s = scenario();
    ASSERT_TRUE(s.calibration.has_value()) << s.error;
    auto offset = ImageSet::read((s.dir / "offset").string());
    ASSERT_TRUE(offset.ok()) << offset.message();
    std::vector<FrameInfo> top_frames;
    for (const FrameInfo &f : offset->frames)
        if (f.camera == CameraId::Top)
            top_frames.push_back(f);
    const fs::path top_only = copyOfScenarioSet(s, "offset", "offset-top-only", top_frames);
    const RobotConfig lens = trueLenses(s.truth);
    ExtrinsicRunOptions ro;
    ro.date_utc = "2026-01-01T00:00:00Z";
    auto cal = calibrateExtrinsicFromSets({(s.dir / "pitch-sweep").string(), top_only.string()}, &lens, ro);
    ASSERT_TRUE(cal.ok()) << cal.message();
    EXPECT_FALSE(cal->offset.has_value());
    ASSERT_TRUE(cal->fit.offset_pitch_rad.has_value());
    ASSERT_TRUE(cal->config.offset.has_value());
    EXPECT_EQ(cal->config.offset->pitch_rad, *cal->fit.offset_pitch_rad);
    EXPECT_EQ(cal->fit.bottom_angle->coefficients, s.calibration->fit.bottom_angle->coefficients);
    bool said = false;
    for (const std::string &w : cal->warnings)
        said = said || (w.find("the offset frames gave no offset") != std::string::npos &&
                        w.find("top camera only") != std::string::npos);
    EXPECT_TRUE(said) << "no warning names the failed offset";
    fs::remove_all(top_only);
}

TEST(ExtrinsicFit, ASweepWhoseViewIsBlockedIsAClearError)
{
    // Random robot 42 had another robot 0.5 m in front: 397 of 451 frames showed no line, and the
    // fit wrote a profile known to +-5 deg. Here 40 frames of the scenario's sweep, 30 of them
    // bare carpet.
    Scenario &s = scenario();
    ASSERT_TRUE(s.calibration.has_value()) << s.error;
    auto sweep = ImageSet::read((s.dir / "pitch-sweep").string());
    ASSERT_TRUE(sweep.ok()) << sweep.message();
    const std::vector<FrameInfo> first(sweep->frames.begin(), sweep->frames.begin() + 40);
    const fs::path blind = copyOfScenarioSet(s, "pitch-sweep", "pitch-sweep-blocked", first);
    const cv::Mat carpet(480, 640, CV_8UC3, cv::Scalar(40, 140, 50));
    for (std::size_t i = 0; i < first.size(); ++i) {
        if (i % 4 != 0) {
            ASSERT_TRUE(cv::imwrite((blind / first[i].file).string(), carpet));
        }
    }
    const SweepLenses lenses{s.truth.top.model(), s.truth.bottom.model()};
    auto m = measurePitchSweep(*ImageSet::read(blind.string()), lenses, s.truth.nominal_geometry);
    fs::remove_all(blind);
    ASSERT_FALSE(m.ok());
    EXPECT_NE(m.message().find("30 of 40 pitch-sweep frames show no field line"), std::string::npos) << m.message();
    EXPECT_NE(m.message().find("blocked"), std::string::npos) << m.message();
    EXPECT_NE(m.message().find("pitch-sweep-blocked"), std::string::npos) << m.message();
}

TEST(ExtrinsicFit, TheSameSetsGiveBitIdenticalResults)
{
    Scenario &s = scenario();
    ASSERT_TRUE(s.nominal_lens.has_value()) << s.error;
    const ExtrinsicRunOptions ro = testRunOptions();
    // The scenario's nominal-lens calibration, run again on the same sets.
    auto again = calibrateExtrinsicFromSets(
        {(s.dir / "pitch-sweep").string(), (s.dir / "offset").string()}, nullptr, ro);
    ASSERT_TRUE(again.ok()) << again.message();
    const ExtrinsicFit &a = again->fit, &b = s.nominal_lens->fit;
    EXPECT_EQ(a.placements.front().x_mm, b.placements.front().x_mm);
    EXPECT_EQ(a.placements.front().y_mm, b.placements.front().y_mm);
    EXPECT_EQ(a.placements.front().heading_rad, b.placements.front().heading_rad);
    EXPECT_EQ(a.height_offset_mm, b.height_offset_mm);
    ASSERT_TRUE(a.bottom_angle && b.bottom_angle);
    EXPECT_EQ(a.bottom_angle->coefficients, b.bottom_angle->coefficients);
    EXPECT_EQ(a.rms_residual_mm, b.rms_residual_mm);
    EXPECT_EQ(a.outliers, b.outliers);
}

TEST(ExtrinsicFit, ProfileStandardErrorsMatchTheSpreadBetweenTwoNoiseDraws)
{
    // The same robot swept twice (another draw of encoder and pixel noise, same placement): the
    // two fits may differ only by what their standard errors allow. The lines of one frame share
    // its encoder error, which errors that treat every line as independent hide.
    Scenario &s = scenario();
    ASSERT_TRUE(s.calibration.has_value()) << s.error;
    const fs::path dir = s.dir.string() + "_redraw";
    fs::remove_all(dir);
    SimulateOptions o;
    o.seed = 105;
    for (Plan p : {Plan::PitchSweep, Plan::Offset}) {
        auto r = simulateImageSet(s.truth, p, (dir / toString(p)).string(), o);
        ASSERT_TRUE(r.ok()) << r.message();
    }
    const RobotConfig lens = trueLenses(s.truth);
    ExtrinsicRunOptions ro;
    ro.date_utc = "2026-01-01T00:00:00Z";
    auto again = calibrateExtrinsicFromSets({(dir / "pitch-sweep").string(), (dir / "offset").string()},
                                            &lens, ro);
    fs::remove_all(dir);
    ASSERT_TRUE(again.ok()) << again.message();
    for (CameraId cam : {CameraId::Bottom, CameraId::Top}) {
        const auto &a = cam == CameraId::Top ? s.calibration->fit.top_angle : s.calibration->fit.bottom_angle;
        const auto &b = cam == CameraId::Top ? again->fit.top_angle : again->fit.bottom_angle;
        ASSERT_TRUE(a && b);
        // The correction at the middle of the swept range (the constant term when both fits
        // have the same centre) and its standard error.
        const double q = 0.5 * (a->min_alpha_rad + a->max_alpha_rad);
        const double diff = evaluateProfilePolynomial(*a, q) - evaluateProfilePolynomial(*b, q);
        const double se = std::hypot(profileStdErrorAt(*a, q), profileStdErrorAt(*b, q));
        std::printf("%s: correction moved %.4f deg, combined standard error %.4f deg (z %.2f)\n",
                    toString(cam).c_str(), radToDeg(diff), radToDeg(se), diff / se);
        EXPECT_LT(std::abs(diff), 4.0 * se) << toString(cam);
        EXPECT_LT(radToDeg(se), 0.1) << toString(cam) << ": honest, not uselessly wide";
        // Over the whole common range, ends included (where few lines are seen and the
        // coefficients' correlations matter most), with the full covariance of each fit.
        const double lo = std::max(a->min_alpha_rad, b->min_alpha_rad);
        const double hi = std::min(a->max_alpha_rad, b->max_alpha_rad);
        double worst_z = 0.0, worst_at = lo;
        for (int k = 0; k <= 20; ++k) {
            const double qk = lo + (hi - lo) * k / 20.0;
            const double sa = angleProfileStdRad(s.calibration->fit, cam, qk);
            const double sb = angleProfileStdRad(again->fit, cam, qk);
            ASSERT_GT(sa, 0.0) << toString(cam) << " at " << radToDeg(qk);
            ASSERT_GT(sb, 0.0) << toString(cam) << " at " << radToDeg(qk);
            const double z = std::abs(evaluateProfilePolynomial(*a, qk) - evaluateProfilePolynomial(*b, qk)) /
                             std::hypot(sa, sb);
            if (z > worst_z) {
                worst_z = z;
                worst_at = qk;
            }
        }
        const auto wa = angleProfileWorstStd(s.calibration->fit, cam);
        ASSERT_TRUE(wa.has_value());
        std::printf("%s: largest difference %.2f combined standard errors (at %.1f deg); largest standard "
                    "error %.3f deg at %.1f deg\n",
                    toString(cam).c_str(), worst_z, radToDeg(worst_at), radToDeg(wa->max_std_rad),
                    radToDeg(wa->at_reading_rad));
        const int ci = cam == CameraId::Top ? 1 : 0;
        std::printf("  degrees %d / %d, rivals %zu / %zu, std at worst %.3f / %.3f, values %.3f / %.3f\n", a->degree, b->degree,
                    s.calibration->fit.angle_profile_rivals[ci].size(), again->fit.angle_profile_rivals[ci].size(),
                    radToDeg(angleProfileStdRad(s.calibration->fit, cam, worst_at)), radToDeg(angleProfileStdRad(again->fit, cam, worst_at)),
                    radToDeg(evaluateProfilePolynomial(*a, worst_at)), radToDeg(evaluateProfilePolynomial(*b, worst_at)));
        EXPECT_LT(worst_z, 4.0) << toString(cam) << " at " << radToDeg(worst_at) << " deg";
    }
}

TEST(ExtrinsicFit, TheConfigurationKeepsTheProfilesCovariance)
{
    // The configuration's profile carries the coefficients' covariance, so that a later reader
    // (refit --against, history) gets the fit's own error at every angle, not the standard
    // errors' overstatement at the range's ends, where the coefficients correlate most.
    Scenario &s = scenario();
    ASSERT_TRUE(s.calibration.has_value()) << s.error;
    const fs::path file = s.dir / "covariance-check.xml";
    ASSERT_TRUE(s.calibration->config.write(file.string()).ok());
    auto back = RobotConfig::read(file.string());
    ASSERT_TRUE(back.ok()) << back.message();
    double most = 0.0;
    for (CameraId cam : {CameraId::Bottom, CameraId::Top}) {
        const auto &p = back->camera(cam).pitch_profile;
        ASSERT_TRUE(p.has_value());
        const std::size_t n = p->coefficients.size();
        ASSERT_EQ(p->covariance.size(), n * (n + 1) / 2) << toString(cam);
        const Eigen::MatrixXd &cov = s.calibration->fit.angle_profile_covariance[cam == CameraId::Top ? 1 : 0];
        ASSERT_EQ(std::size_t(cov.rows()), n);
        double worst_ratio = 0.0;
        for (double f : {0.0, 0.5, 1.0}) {
            const double q = p->min_alpha_rad + f * (p->max_alpha_rad - p->min_alpha_rad);
            const Eigen::VectorXd b = profileBasis(*p, q);
            const double expected = std::sqrt(b.dot(cov * b));
            EXPECT_NEAR(profileStdErrorAt(*p, q), expected, 1e-6 * expected) << toString(cam) << " at " << f;
            PitchProfile diagonal = *p;
            diagonal.covariance.clear();
            worst_ratio = std::max(worst_ratio, profileStdErrorAt(diagonal, q) / expected);
        }
        std::printf("%s: the standard errors alone overstate the profile's error up to %.1fx\n",
                    toString(cam).c_str(), worst_ratio);
        EXPECT_GT(worst_ratio, 1.2) << toString(cam) << ": the correlations matter";
        most = std::max(most, worst_ratio);
    }
    EXPECT_GT(most, 2.0) << "measured 3.1x (bottom) and 1.6x (top)";
}

TEST(ExtrinsicFit, TheLensUncertaintyReachesTheProfileAndTheOffset)
{
    // The same sets through the same lenses, once exact and once known only to 2 px in fy and
    // 1 px in v0 (what an L-corner sweep gives). The estimates stay; the standard errors grow by
    // what those errors move the result by: a principal point 1 px off turns every ray by 1 / fy,
    // which the profile takes up, and the offset frames see both cameras' shifts.
    Scenario &s = scenario();
    ASSERT_TRUE(s.calibration.has_value()) << s.error;
    RobotConfig known = trueLenses(s.truth);
    for (CameraId cam : {CameraId::Bottom, CameraId::Top})
        known.camera(cam).lens->intrinsics_std = {0.5, 2.0, 0.5, 1.0};
    ExtrinsicRunOptions ro;
    ro.date_utc = "2026-01-01T00:00:00Z";
    ro.fit.refine_lens_fy = false; // the lens's fy as given (the next test refines it)
    auto cal = calibrateExtrinsicFromSets({(s.dir / "pitch-sweep").string(), (s.dir / "offset").string()},
                                          &known, ro);
    ASSERT_TRUE(cal.ok()) << cal.message();
    const ExtrinsicFit &exact = s.calibration->fit, &fuzzy = cal->fit;
    for (CameraId cam : {CameraId::Bottom, CameraId::Top}) {
        const auto &a = cam == CameraId::Top ? exact.top_angle : exact.bottom_angle;
        const auto &b = cam == CameraId::Top ? fuzzy.top_angle : fuzzy.bottom_angle;
        ASSERT_TRUE(a && b);
        EXPECT_EQ(a->coefficients, b->coefficients) << toString(cam) << ": the estimate is the same";
        const double fy = s.truth.camera(cam).intrinsics.fy;
        for (double f : {0.1, 0.5, 0.9}) {
            const double q = a->min_alpha_rad + f * (a->max_alpha_rad - a->min_alpha_rad);
            const double s0 = angleProfileStdRad(exact, cam, q), s1 = angleProfileStdRad(fuzzy, cam, q);
            const double added = std::sqrt(std::max(0.0, s1 * s1 - s0 * s0));
            std::printf("%s at %.1f deg: standard error %.3f -> %.3f deg (the lens adds %.3f; 1 px / fy is %.3f)\n",
                        toString(cam).c_str(), radToDeg(q), radToDeg(s0), radToDeg(s1), radToDeg(added),
                        radToDeg(1.0 / fy));
            // v0's pixel alone is about 1 / fy everywhere. fy's 2 px add most at the range's ends,
            // where the lines are seen on one side of the image only and the placement and
            // height trade against the scale of the rows (measured up to 1.1 / fy).
            EXPECT_GT(added, 0.85 / fy) << toString(cam) << " at " << radToDeg(q);
            EXPECT_LT(added, 2.5 / fy) << toString(cam) << " at " << radToDeg(q);
        }
    }
    // u0's half pixel in each camera samples a column 0.5 / fx sideways: the top camera's yaw
    // relative to the bottom's (whose yaw the heading carries) takes up both.
    EXPECT_EQ(exact.mount_yaw_rad[1], fuzzy.mount_yaw_rad[1]);
    const double yaw_added = std::sqrt(std::max(0.0, std::pow(fuzzy.mount_yaw_std_rad[1], 2) -
                                                         std::pow(exact.mount_yaw_std_rad[1], 2)));
    const double u0_part = std::hypot(0.5 / s.truth.top.intrinsics.fx, 0.5 / s.truth.bottom.intrinsics.fx);
    std::printf("top mount yaw: standard error %.3f -> %.3f deg (the lens adds %.3f; both u0 errors over fx %.3f)\n",
                radToDeg(exact.mount_yaw_std_rad[1]), radToDeg(fuzzy.mount_yaw_std_rad[1]), radToDeg(yaw_added),
                radToDeg(u0_part));
    EXPECT_GT(yaw_added, 0.5 * u0_part);
    EXPECT_LT(yaw_added, 2.0 * u0_part);
    ASSERT_TRUE(s.calibration->config.offset && cal->config.offset);
    const CameraOffset &o0 = *s.calibration->config.offset, &o1 = *cal->config.offset;
    EXPECT_EQ(o0.pitch_rad, o1.pitch_rad);
    // The pitch offset differences the bottom profile between the cameras' readings, so it has
    // that change's error (which the lens's fy widens) besides the principal points' part.
    const double lens_part = std::hypot(1.0 / s.truth.bottom.intrinsics.fy, 1.0 / s.truth.top.intrinsics.fy);
    const auto &at = cal->offset->centred_readings;
    const auto change = [&](const ExtrinsicFit &f) {
        return angleProfileChangeStdRad(f, CameraId::Bottom, at[0].pitch_rad, at[1].pitch_rad);
    };
    EXPECT_GT(change(exact), 0.0);
    EXPECT_GT(change(fuzzy), change(exact));
    EXPECT_GE(o0.pitch_std_rad, change(exact));
    EXPECT_NEAR(o1.pitch_std_rad * o1.pitch_std_rad,
                o0.pitch_std_rad * o0.pitch_std_rad + lens_part * lens_part +
                    change(fuzzy) * change(fuzzy) - change(exact) * change(exact),
                1e-12);
    EXPECT_NEAR(o1.yaw_std_rad,
                std::hypot(o0.yaw_std_rad, 0.5 / s.truth.bottom.intrinsics.fx, 0.5 / s.truth.top.intrinsics.fx), 1e-9);
}

TEST(ExtrinsicFit, TheMountsTiltsDifferenceComesFromWhereTheProfilesOverlap)
{
    // One servo turns both cameras, so where their readings overlap their corrections differ by
    // their mounts' tilts alone: each camera's tilt is +-half that difference (their common part
    // is not seen apart from the servo's error), and the camera turns by it about its own centre.
    Scenario &s = scenario();
    ASSERT_TRUE(s.calibration.has_value()) << s.error;
    const ExtrinsicFit &f = s.calibration->fit;
    const double truth = s.truth.mountError(CameraId::Bottom).tilt_rad - s.truth.mountError(CameraId::Top).tilt_rad;
    const double fitted = f.mount_tilt_rad[0] - f.mount_tilt_rad[1];
    std::printf("tilts: bottom %.3f, top %.3f deg (truth %.3f, %.3f): difference %.3f deg, truth %.3f\n",
                radToDeg(f.mount_tilt_rad[0]), radToDeg(f.mount_tilt_rad[1]),
                radToDeg(s.truth.mountError(CameraId::Bottom).tilt_rad),
                radToDeg(s.truth.mountError(CameraId::Top).tilt_rad), radToDeg(fitted), radToDeg(truth));
    EXPECT_NEAR(fitted, truth, degToRad(0.1));
    EXPECT_NEAR(f.mount_tilt_rad[0] + f.mount_tilt_rad[1], 0.0, 1e-12);
    for (CameraId cam : {CameraId::Bottom, CameraId::Top}) {
        const std::size_t c = cam == CameraId::Top ? 1 : 0;
        EXPECT_NEAR(f.mount_tilt_std_rad[c], degToRad(1.0) / std::sqrt(2.0), 1e-12);
        const auto &mount = s.calibration->config.camera(cam).mount;
        ASSERT_TRUE(mount.has_value());
        EXPECT_EQ(mount->tilt_rad, f.mount_tilt_rad[c]);
        // The configured camera: the optical axis turned by the whole correction, the centre
        // moved by the correction less the tilt.
        const PitchProfile &p = *s.calibration->config.camera(cam).pitch_profile;
        const HeadAngles reading{0.1, 0.2};
        const Intrinsics &in = s.truth.camera(cam).intrinsics;
        const CameraView with = calibratedView(s.calibration->config, cam, reading, in.width, in.height);
        RobotConfig untilted = s.calibration->config;
        untilted.camera(cam).mount->tilt_rad = 0.0;
        const CameraView without = calibratedView(untilted, cam, reading, in.width, in.height);
        const Eigen::Vector3d axis(0.0, 0.0, 1.0);
        EXPECT_LT((with.robotFromCamera().linear() * axis - without.robotFromCamera().linear() * axis).norm(), 1e-12);
        HeadGeometry g = HeadGeometry::naoNominal();
        g.neck_height_mm += p.height_offset_mm;
        const HeadAngles servo{reading.yaw_rad, correctedPitchRad(p, reading.pitch_rad) - mount->tilt_rad};
        EXPECT_LT((with.robotFromCamera().translation() - robotFromCamera(g, cam, servo).translation()).norm(), 1e-9);
    }
    // Without the split the tilts stay 0 and the whole correction turns the camera about the neck.
    const RobotConfig lens = trueLenses(s.truth);
    ExtrinsicRunOptions ro;
    ro.date_utc = "2026-01-01T00:00:00Z";
    ro.fit.split_mount_tilts = false;
    auto whole = calibrateExtrinsicFromSets({(s.dir / "pitch-sweep").string(), (s.dir / "offset").string()}, &lens, ro);
    ASSERT_TRUE(whole.ok()) << whole.message();
    EXPECT_EQ(whole->fit.mount_tilt_rad[0], 0.0);
    EXPECT_EQ(whole->config.bottom.mount->tilt_rad, 0.0);
}

TEST(ExtrinsicFit, ThePitchSweepRefinesTheLensesFy)
{
    // The true lenses with fy put 3 px off, the way an L-corner sweep leaves it (stated 2 px).
    // The sweep's rows, several at known distances in each frame, see fy on their own: within
    // their standard error of the truth. Combined with the lens's by their variances, the fy in
    // use is within its own. The sweep sees both cameras through one placement and height, so
    // its two fy go together, and the combination is one linear system. (That this brings the profile nearer the truth through fitted lenses
    // is measured over many robots in docs/extrinsic.md; on one robot the degree the
    // cross-validation picks moves it as much.)
    Scenario &s = scenario();
    ASSERT_TRUE(s.calibration.has_value()) << s.error;
    RobotConfig given = trueLenses(s.truth);
    const std::array<double, 2> fy_error{3.0, -3.0}; // bottom, top
    const double lens_std = 2.0;
    for (CameraId cam : {CameraId::Bottom, CameraId::Top}) {
        LensCalibration &l = *given.camera(cam).lens;
        l.intrinsics.fy += fy_error[cam == CameraId::Top];
        l.intrinsics_std = {0.5, lens_std, 0.5, 0.5};
    }
    const std::vector<std::string> sets = {(s.dir / "pitch-sweep").string(), (s.dir / "offset").string()};
    ExtrinsicRunOptions ro;
    ro.date_utc = "2026-01-01T00:00:00Z";
    auto refined = calibrateExtrinsicFromSets(sets, &given, ro);
    ASSERT_TRUE(refined.ok()) << refined.message();
    const ExtrinsicFit &f = refined->fit;
    const Eigen::Matrix2d L = Eigen::Vector2d(lens_std * lens_std, lens_std * lens_std).asDiagonal();
    Eigen::Matrix2d S;
    S << f.lens_fy_sweep_std_px[0] * f.lens_fy_sweep_std_px[0], f.lens_fy_sweep_cov_px2,
        f.lens_fy_sweep_cov_px2, f.lens_fy_sweep_std_px[1] * f.lens_fy_sweep_std_px[1];
    const double rho = f.lens_fy_sweep_cov_px2 / (f.lens_fy_sweep_std_px[0] * f.lens_fy_sweep_std_px[1]);
    std::printf("the sweep's two fy: correlation %.3f\n", rho);
    EXPECT_GT(rho, 0.5);
    const Eigen::Matrix2d gain = L * (L + S).inverse();
    const Eigen::Vector2d combined = gain * Eigen::Vector2d(f.lens_fy_sweep_px[0], f.lens_fy_sweep_px[1]);
    const Eigen::Matrix2d combined_cov = L - gain * L;
    for (CameraId cam : {CameraId::Bottom, CameraId::Top}) {
        const std::size_t c = cam == CameraId::Top ? 1 : 0;
        const LensCalibration &in_config = *refined->config.camera(cam).lens;
        ASSERT_TRUE(in_config.sweep_fy.has_value()) << toString(cam);
        const double sweep_error = fy_error[c] + f.lens_fy_sweep_px[c];
        const double used_error = in_config.inUse().fy - s.truth.camera(cam).intrinsics.fy;
        const double sweep_std = f.lens_fy_sweep_std_px[c], used_std = in_config.sweep_fy->fy_std_px;
        std::printf("%s fy: given %+.2f +- %.2f px off; the sweep alone %+.2f +- %.2f; in use %+.2f +- %.2f\n",
                    toString(cam).c_str(), fy_error[c], lens_std, sweep_error, sweep_std, used_error, used_std);
        ASSERT_GT(sweep_std, 0.0) << toString(cam);
        EXPECT_LT(std::abs(sweep_error), 3.0 * sweep_std) << toString(cam);
        EXPECT_NEAR(f.lens_fy_px[c], combined(Eigen::Index(c)), 1e-9) << toString(cam);
        EXPECT_NEAR(used_std, std::sqrt(combined_cov(Eigen::Index(c), Eigen::Index(c))), 1e-9) << toString(cam);
        // Tied to the other camera, the sweep tells more than it would alone.
        EXPECT_LT(used_std, 1.0 / std::sqrt(1.0 / (lens_std * lens_std) + 1.0 / (sweep_std * sweep_std)));
        EXPECT_LT(std::abs(used_error), 3.0 * used_std) << toString(cam);
        // The configuration keeps the intrinsic fit's fy beside the fy in use.
        EXPECT_EQ(in_config.intrinsics.fy, given.camera(cam).lens->intrinsics.fy);
        EXPECT_DOUBLE_EQ(in_config.sweep_fy->fy_px, in_config.intrinsics.fy + f.lens_fy_px[c]);
    }
    // Fitted again from its own output, the fit starts from the intrinsic fit's fy, not from the
    // sweep's: the same sweep is not counted twice.
    auto again = calibrateExtrinsicFromSets(sets, &refined->config, ro);
    ASSERT_TRUE(again.ok()) << again.message();
    for (CameraId cam : {CameraId::Bottom, CameraId::Top}) {
        const LensCalibration &a = *refined->config.camera(cam).lens, &b = *again->config.camera(cam).lens;
        ASSERT_TRUE(b.sweep_fy.has_value());
        EXPECT_NEAR(b.sweep_fy->fy_px, a.sweep_fy->fy_px, 1e-9) << toString(cam);
        EXPECT_NEAR(b.sweep_fy->fy_std_px, a.sweep_fy->fy_std_px, 1e-9) << toString(cam);
    }
    // Without the refinement the lens's fy is taken as given, and an earlier refinement goes.
    ro.fit.refine_lens_fy = false;
    auto as_given = calibrateExtrinsicFromSets(sets, &refined->config, ro);
    ASSERT_TRUE(as_given.ok()) << as_given.message();
    for (CameraId cam : {CameraId::Bottom, CameraId::Top}) {
        EXPECT_FALSE(as_given->config.camera(cam).lens->sweep_fy.has_value()) << toString(cam);
        EXPECT_EQ(as_given->fit.lens_fy_std_px[cam == CameraId::Top], 0.0);
    }
    // A lens file whose fy is far off what it claims (another camera's, say) is named.
    RobotConfig wrong = trueLenses(s.truth);
    wrong.bottom.lens->intrinsics.fy += 25.0;
    for (CameraId cam : {CameraId::Bottom, CameraId::Top})
        wrong.camera(cam).lens->intrinsics_std = {0.5, 1.0, 0.5, 0.5};
    ro.fit.refine_lens_fy = true;
    auto off = calibrateExtrinsicFromSets(sets, &wrong, ro);
    ASSERT_TRUE(off.ok()) << off.message();
    const auto named = [&](const std::string &cam) {
        return std::any_of(off->warnings.begin(), off->warnings.end(), [&](const std::string &w) {
            return w.rfind(cam + " camera: the pitch sweep puts the lens's fy", 0) == 0;
        });
    };
    EXPECT_TRUE(named("bottom"));
    EXPECT_FALSE(named("top"));
    EXPECT_LT(off->fit.lens_fy_sweep_px[0], -25.0 + 3.0 * off->fit.lens_fy_sweep_std_px[0]);
    // Under five standard errors apart (this one 4.9) the two are combined by their errors.
    EXPECT_LT(off->fit.lens_fy_px[0], -1.0);
    // Further apart the fit cannot tell which of the two is wrong, and a combination by errors
    // that do not hold would move a good lens's fy by px (docs/extrinsic.md): the lens
    // calibration's fy stays, for both cameras, and the warning says so.
    wrong.bottom.lens->intrinsics.fy += 35.0;
    auto far = calibrateExtrinsicFromSets(sets, &wrong, ro);
    ASSERT_TRUE(far.ok()) << far.message();
    EXPECT_EQ(far->fit.lens_fy_px[0], 0.0);
    EXPECT_EQ(far->fit.lens_fy_px[1], 0.0);
    EXPECT_EQ(far->config.bottom.lens->inUse().fy, wrong.bottom.lens->intrinsics.fy);
    EXPECT_GT(std::abs(far->fit.lens_fy_sweep_px[0]), 5.0 * std::hypot(1.0, far->fit.lens_fy_sweep_frames_std_px[0]));
    // The sweep's lines disagree about as widely (its linearised fy is far out): the standard
    // error it reports says so, and it is not what the rule weighs.
    EXPECT_GE(far->fit.lens_fy_sweep_std_px[0], far->fit.lens_fy_sweep_frames_std_px[0]);
    EXPECT_TRUE(std::any_of(far->warnings.begin(), far->warnings.end(), [](const std::string &w) {
        return w.find("bottom camera: the pitch sweep puts the lens's fy") == 0 &&
               w.find("The lens calibration's fy is kept") != std::string::npos;
    }));
}

// Robot 5 put down beside the spl2020 centre line, inside the circle, facing 30 degrees off it:
// every line but one puts the sweep's fy about 5 px off the truth, at a standard error of 1 px
// from the frames' scatter alone, which knows nothing of what all frames of a line share. The
// lines are left out in turn as well (a jackknife over the field's elements), and the standard
// error covers the error.
TEST(ExtrinsicFit, TheSweepsFyStandardErrorCoversWhatTheLinesDisagreeOn)
{
    auto field = FieldModel::preset("spl2020");
    ASSERT_TRUE(field.ok()) << field.message();
    const Placement station{-500.0, 0.0, degToRad(30.0)};
    const SimTruth robot = SimTruth::random(5, *field);
    fs::path dir;
    const std::string failed = renderPutDown(robot, station, {Plan::PitchSweep}, "fy_lines", dir);
    ASSERT_TRUE(failed.empty()) << failed;
    RobotConfig lens = trueLenses(robot.putDownAt(station));
    for (CameraId cam : {CameraId::Bottom, CameraId::Top})
        lens.camera(cam).lens->intrinsics_std = {0.5, 1.0, 0.5, 0.5};
    auto cal = calibrateExtrinsicFromSets({(dir / "pitch-sweep").string()}, &lens, testRunOptions());
    ASSERT_TRUE(cal.ok()) << cal.message();
    const ExtrinsicFit &f = cal->fit;
    for (std::size_t c = 0; c < 2; ++c) {
        ASSERT_GT(f.lens_fy_sweep_std_px[c], 0.0) << c;
        std::printf("[ measured ] %s: the sweep's fy %+.2f +- %.2f px off the truth\n", c ? "top" : "bottom",
                    f.lens_fy_sweep_px[c], f.lens_fy_sweep_std_px[c]);
        EXPECT_LT(std::abs(f.lens_fy_sweep_px[c]), 3.0 * f.lens_fy_sweep_std_px[c]) << (c ? "top" : "bottom");
    }
}

TEST(ProfilePlot, DrawsTheCorrectionWithItsStandardErrorBand)
{
    Scenario &s = scenario();
    ASSERT_TRUE(s.calibration.has_value()) << s.error;
    for (CameraId cam : {CameraId::Bottom, CameraId::Top}) {
        const cv::Mat img = plotPitchProfile(s.calibration->fit, cam, 900, 900);
        ASSERT_EQ(img.rows, 900);
        // Panel (c), the lowest quarter: the band's pale green.
        int band = 0;
        for (int y = 3 * img.rows / 4; y < img.rows; ++y)
            for (int x = 0; x < img.cols; ++x)
                band += img.at<cv::Vec3b>(y, x) == cv::Vec3b(190, 230, 190) ? 1 : 0;
        EXPECT_GT(band, 2000) << toString(cam) << ": no standard-error band";
    }
    // Without the uncertainty (a fit made elsewhere), panels (a) and (b) alone.
    ExtrinsicFit bare = s.calibration->fit;
    bare.angle_profile_covariance = {};
    const cv::Mat img = plotPitchProfile(bare, CameraId::Bottom, 900, 900);
    int band = 0;
    for (int y = 0; y < img.rows; ++y)
        for (int x = 0; x < img.cols; ++x)
            band += img.at<cv::Vec3b>(y, x) == cv::Vec3b(190, 230, 190) ? 1 : 0;
    EXPECT_EQ(band, 0);
}

// The issue's chain on random robots the method was not tuned on (12-15): simulate, fit with the
// lens known, evaluate on the held-out validation set. Measured in two noise draws each: profile
// within 0.1 deg on both cameras 5 times of 8, at worst 0.129 deg (bottom camera of robot 13);
// offset within 0.064 deg; adjusted samples within 4.2 %. The profile is pinned at 0.15 deg, the
// rest at the issue's targets.
TEST(ExtrinsicFit, MeetsTheAccuracyTargetsOnFourRandomRobots)
{
    const FieldModel field = spl2012();
    for (std::uint64_t seed : {12, 13, 14, 15}) {
        Scenario &s = scenario(seed);
        ASSERT_TRUE(s.calibration.has_value()) << "robot " << seed << ": " << s.error;
        const ExtrinsicFit &fit = s.calibration->fit;
        for (CameraId cam : {CameraId::Bottom, CameraId::Top}) {
            const auto &prof = cam == CameraId::Top ? fit.top_angle : fit.bottom_angle;
            ASSERT_TRUE(prof.has_value());
            const ProfileMiss miss = worstProfileError(*prof, s.truth, cam);
            EXPECT_LT(radToDeg(miss.error_rad), 0.1) // issue 3's target (measured: 0.020-0.082)
                << "robot " << seed << " " << toString(cam) << " at " << radToDeg(miss.at_rad) << " deg";
        }
        ASSERT_TRUE(s.calibration->offset.has_value()) << "robot " << seed;
        EXPECT_NEAR(radToDeg(s.calibration->offset->pitch_rad), radToDeg(s.truth.offsetPitchRad()), 0.1)
            << "robot " << seed;
        auto set = ImageSet::read((s.dir / "validation").string());
        ASSERT_TRUE(set.ok()) << set.message();
        auto ev = evaluateDistances(*set, field, s.calibration->config);
        ASSERT_TRUE(ev.ok()) << ev.message();
        EXPECT_LE(ev->adjusted_mean_pct, 2.0) << "robot " << seed;
        EXPECT_LE(ev->adjusted_max_pct, 5.0) << "robot " << seed;
        EXPECT_GT(ev->raw_mean_pct, 2.0 * ev->adjusted_mean_pct) << "robot " << seed;
        std::printf("[ measured ] robot %llu: profile %.3f / %.3f deg, offset %.3f deg off, adjusted %.2f / %.2f %%, "
                    "raw %.2f / %.2f %%\n",
                    static_cast<unsigned long long>(seed),
                    radToDeg(worstProfileError(*fit.bottom_angle, s.truth, CameraId::Bottom).error_rad),
                    radToDeg(worstProfileError(*fit.top_angle, s.truth, CameraId::Top).error_rad),
                    radToDeg(s.calibration->offset->pitch_rad - s.truth.offsetPitchRad()), ev->adjusted_mean_pct,
                    ev->adjusted_max_pct, ev->raw_mean_pct, ev->raw_max_pct);
    }
}

// Robot 32 put down inside the spl2012 centre circle facing the opponent goal: its lateral offset
// and heading trade against each other through the circle, and a second basin 20 mm to the side
// costs a little more. The coarse subsample finds the right one; refining on every point must not
// widen the loss scale again and slide into the other (it did: placement 21 mm off, the offset
// 0.30 degrees, the top mount's yaw 0.9 degrees).
TEST(ExtrinsicFit, RefiningOnEveryPointKeepsTheBasinTheSubsampleFound)
{
    const FieldModel field = spl2012();
    const Placement station{-500.0, 0.0, 0.0};
    const SimTruth robot = SimTruth::random(32, field);
    const SimTruth truth = robot.putDownAt(station);
    double miss_mm = 0.0;
    auto cal = fitPutDown(robot, station, "basin", trueLenses(truth), miss_mm);
    ASSERT_TRUE(cal.ok()) << cal.message();
    EXPECT_LT(miss_mm, 8.0) << "fitted (" << cal->fit.placements.front().x_mm << ", "
                            << cal->fit.placements.front().y_mm << "), truth (" << truth.placement.x_mm << ", "
                            << truth.placement.y_mm << ")";
    ASSERT_TRUE(cal->offset.has_value());
    EXPECT_NEAR(radToDeg(cal->offset->pitch_rad), radToDeg(truth.offsetPitchRad()), 0.1);
    std::printf("[ measured ] robot 32 at (-500, 0, 0): placement %.1f mm off, offset %.3f deg off\n", miss_mm,
                radToDeg(cal->offset->pitch_rad - truth.offsetPitchRad()));
}

TEST(ExtrinsicFit, TwoPaintsTooCloseAlongTheRayAreLeftOut)
{
    // Robot 38 put down at (-500, 0, 0) stands at (-633, -10, 3.3 deg): the side view to the
    // left meets the centre line a few centimetres of carpet before the centre circle, near where
    // they cross, and the line scan reports the two as one crossing between them. Fitted with
    // those points, the placement came out 2.2 mm off, the height 1.9 mm and the sweep's own fy
    // 13 px on both cameras (at 1.75 px); left out, 0.5 mm, -0.15 mm and 2.5 +- 3 px.
    const FieldModel field = spl2012();
    const Placement station{-500.0, 0.0, 0.0};
    const SimTruth robot = SimTruth::random(38, field);
    const SimTruth truth = robot.putDownAt(station);
    RobotConfig lens = trueLenses(truth);
    for (CameraId cam : {CameraId::Bottom, CameraId::Top})
        lens.camera(cam).lens->intrinsics_std = {0.5, 1.0, 0.5, 0.5};
    fs::path dir;
    const std::string failed = renderPutDown(robot, station, {Plan::PitchSweep}, "crowded", dir);
    ASSERT_TRUE(failed.empty()) << failed;
    auto cal = calibrateExtrinsicFromSets({(dir / "pitch-sweep").string()}, &lens, testRunOptions());
    ASSERT_TRUE(cal.ok()) << cal.message();
    const ExtrinsicFit &f = cal->fit;
    EXPECT_GT(f.crowded_points, 0);
    const Placement &p = f.placements.front();
    const double miss_mm = std::hypot(p.x_mm - truth.placement.x_mm, p.y_mm - truth.placement.y_mm);
    const double dh_error = f.height_offset_mm - (truth.neck_height_mm - truth.nominal_geometry.neck_height_mm);
    EXPECT_LT(miss_mm, 1.2);
    EXPECT_LT(std::abs(dh_error), 1.0);
    for (std::size_t c = 0; c < 2; ++c) {
        ASSERT_GT(f.lens_fy_sweep_std_px[c], 0.0) << c;
        EXPECT_LT(std::abs(f.lens_fy_sweep_px[c]), 3.0 * f.lens_fy_sweep_std_px[c]) << (c ? "top" : "bottom");
    }
    std::printf("[ measured ] robot 38 at (-500, 0, 0): %d crowded points left out, placement %.2f mm off, "
                "height %+.2f mm, the sweep's fy %+.2f +- %.2f / %+.2f +- %.2f px\n",
                f.crowded_points, miss_mm, dh_error, f.lens_fy_sweep_px[0], f.lens_fy_sweep_std_px[0],
                f.lens_fy_sweep_px[1], f.lens_fy_sweep_std_px[1]);
}

TEST(ExtrinsicFit, ANarrowContinuationFindsTheBasinTheWideScaleSmoothsAway)
{
    // Robot 31 at (1000, -500, 150 deg) through the lenses its two radial sweeps gave
    // (tests/core/data/sim31_radial_lens.xml, `fit intrinsic` of the radial plan's sets): every
    // start annealed from 1.5 degrees settled 70 mm and 3 degrees to the side, where lateral
    // offset and heading trade; the continuation from 0.4 degrees finds the true basin, at the
    // lower cost on every point.
    const FieldModel field = spl2012();
    const Placement station{1000.0, -500.0, degToRad(150.0)};
    const SimTruth robot = SimTruth::random(31, field);
    auto lens = RobotConfig::read((fs::path(HM_SOURCE_DIR) / "tests/core/data/sim31_radial_lens.xml").string());
    ASSERT_TRUE(lens.ok()) << lens.message();
    double miss_mm = 0.0;
    auto cal = fitPutDown(robot, station, "narrow", *lens, miss_mm);
    ASSERT_TRUE(cal.ok()) << cal.message();
    EXPECT_LT(miss_mm, 15.0) << "fitted (" << cal->fit.placements.front().x_mm << ", "
                             << cal->fit.placements.front().y_mm << ")";
    std::printf("[ measured ] robot 31 at (1000, -500, 150): placement %.1f mm off\n", miss_mm);
}

TEST(ExtrinsicFit, MeasuresTheTopBottomOffsetFromOffsetFrames)
{
    Scenario &s = scenario();
    ASSERT_TRUE(s.calibration.has_value()) << s.error;
    ASSERT_TRUE(s.calibration->offset.has_value());
    const SimTruth &t = s.truth;
    EXPECT_NEAR(radToDeg(s.calibration->offset->pitch_rad), radToDeg(t.offsetPitchRad()), 0.1);
    // The yaw a perfect loop reaches with the mark centred (each mount's yaw turned by the head's
    // pitch there).
    const auto &at = s.calibration->offset->centred_readings;
    EXPECT_NEAR(radToDeg(s.calibration->offset->yaw_rad), radToDeg(t.offsetYawRad(at[0], at[1])), 0.1);
    ASSERT_TRUE(s.calibration->config.offset.has_value());
}

TEST(ExtrinsicFit, ClosedLoopCentringMeasuresTheOffset)
{
    Scenario &s = scenario();
    ASSERT_TRUE(s.calibration.has_value()) << s.error;
    const FieldModel field = spl2012();
    SimulatedCameraHead robot(s.truth, field, 77);
    OffsetModel model;
    model.top_lens = s.truth.top.model();
    model.bottom_lens = s.truth.bottom.model();
    model.bottom_profile = s.calibration->fit.bottom_angle;
    model.placement = s.calibration->fit.placements.front();
    auto target = offsetTargetMark(field, model.placement);
    ASSERT_TRUE(target.has_value());
    auto r = centreAndMeasureOffset(robot, field, model, *target);
    ASSERT_TRUE(r.ok()) << r.message();
    EXPECT_NEAR(radToDeg(r->pitch_rad), radToDeg(s.truth.offsetPitchRad()), 0.1);
    EXPECT_NEAR(radToDeg(r->yaw_rad),
                radToDeg(s.truth.offsetYawRad(r->centred_readings[0], r->centred_readings[1])), 0.1);
    EXPECT_GE(r->loop_iterations_bottom, 1);
    EXPECT_LE(r->loop_iterations_bottom, 12);
}

TEST(DistanceEvaluation, AdjustedDistancesMeetTheTargetOnHeldOutFrames)
{
    Scenario &s = scenario();
    ASSERT_TRUE(s.calibration.has_value()) << s.error;
    auto set = ImageSet::read((s.dir / "validation").string());
    ASSERT_TRUE(set.ok()) << set.message();
    // With the lens known (as after an intrinsic calibration) the issue's bounds hold; with the
    // nominal pinhole the profile absorbs the lens's errors, the mean still holds and single
    // samples far off-centre get worse.
    for (const ExtrinsicCalibration *cal : {&*s.calibration, &*s.nominal_lens}) {
    const double max_bound = cal == &*s.calibration ? 5.0 : 8.0;
    auto ev = evaluateDistances(*set, spl2012(), cal->config);
    ASSERT_TRUE(ev.ok()) << ev.message();
    EXPECT_GT(ev->samples.size(), 100u);
    EXPECT_LE(ev->adjusted_mean_pct, 2.0);
    EXPECT_LE(ev->adjusted_max_pct, max_bound);
    // Raw triangulation from the servo readings is much worse on the same frames.
    EXPECT_GT(ev->raw_mean_pct, 2.0 * ev->adjusted_mean_pct);
    // Every distance bin of the paper's figure is populated.
    std::set<double> bins;
    for (const DistanceBin &b : ev->bins)
        bins.insert(b.distance_mm);
    EXPECT_GE(bins.size(), 5u);
    }
}

// Further random robots, lens known: the issue's bounds on held-out frames and the offset.
// Robot 11 has a larger servo error (raw mean about 11 %). Robot 13's validation station looks at
// the X where the centre line meets the circle with the ray passing just outside the circle's
// centre line: the circle's paint and the line's image as one band (7.7 % off before the
// evaluation compared paint, not only centre-line crossings).
TEST(DistanceEvaluation, AdjustedDistancesMeetTheTargetOnFurtherRobots)
{
    for (std::uint64_t seed : {11u, 13u}) {
        SCOPED_TRACE("robot " + std::to_string(seed));
        Scenario &s = scenario(seed);
        ASSERT_TRUE(s.calibration.has_value()) << s.error;
        auto set = ImageSet::read((s.dir / "validation").string());
        ASSERT_TRUE(set.ok()) << set.message();
        auto ev = evaluateDistances(*set, spl2012(), s.calibration->config);
        ASSERT_TRUE(ev.ok()) << ev.message();
        EXPECT_GT(ev->samples.size(), 100u);
        EXPECT_LE(ev->adjusted_mean_pct, 2.0);
        EXPECT_LE(ev->adjusted_max_pct, 5.0);
        EXPECT_GT(ev->raw_mean_pct, 2.0 * ev->adjusted_mean_pct);
        EXPECT_NEAR(radToDeg(s.calibration->offset->pitch_rad), radToDeg(s.truth.offsetPitchRad()), 0.1);
    }
}

// A sample's truth is the distance along the camera's bearing to its line, and the bearing is
// known to about a degree (tape, head yaw offset, mount yaw). Samples whose truth a degree of
// bearing moves by more than 2 % are left out: lines met at a shallow angle, such as the centre
// circle seen from the side, came out several percent off with a profile within 0.1 degrees.
TEST(DistanceEvaluation, ADegreeOfHeadingErrorMovesNoSamplesTruthByMoreThanTwoPercent)
{
    Scenario &s = scenario();
    ASSERT_TRUE(s.calibration.has_value()) << s.error;
    auto set = ImageSet::read((s.dir / "validation").string());
    ASSERT_TRUE(set.ok()) << set.message();
    auto ev = evaluateDistances(*set, spl2012(), s.calibration->config);
    ASSERT_TRUE(ev.ok()) << ev.message();
    for (double turn : {-1.0, 1.0}) {
        ImageSet turned = *set;
        for (FrameInfo &f : turned.frames)
            if (f.placement)
                f.placement->placement.heading_rad += degToRad(turn);
        auto tv = evaluateDistances(turned, spl2012(), s.calibration->config);
        ASSERT_TRUE(tv.ok()) << tv.message();
        int compared = 0;
        for (const DistanceSample &a : ev->samples)
            for (const DistanceSample &b : tv->samples)
                if (a.frame == b.frame && a.v_px == b.v_px && a.element == b.element) {
                    EXPECT_LE(100.0 * std::abs(b.true_mm - a.true_mm) / a.true_mm, 2.0 + 1e-6)
                        << "frame " << a.frame << " row " << a.v_px << ", " << a.element << " at " << a.true_mm
                        << " mm, turned " << turn << " deg";
                    ++compared;
                }
        EXPECT_GT(compared, 100);
    }
}

TEST(DistanceEvaluation, PaintWithinTheBearingsUncertaintyNearerTheEstimateMakesTheSampleAmbiguous)
{
    // A ray that passes 30 mm outside the centre circle's centre line (5 mm beyond its paint)
    // along its tangent, 180 mm before it crosses the centre line: a pixel whose adjusted
    // distance is the tangent point's shows the circle's band, though the ray as measured
    // misses it (random robot 48: 7.8 % off, associated with the centre line). The ray is known
    // to a degree only, and a degree turns it through the paint.
    const FieldModel field = spl2012();
    const double R = 600.0 + 30.0;
    const double heading = std::atan2(-180.0, R);
    const Eigen::Vector2d u(std::cos(heading), std::sin(heading)), n(std::sin(heading), -std::cos(heading));
    const Eigen::Vector2d tangent = R * n;
    const Eigen::Vector2d foot = tangent - 2150.0 * u;
    const Placement ray{foot.x(), foot.y(), heading};
    EXPECT_FALSE(lineAtEstimate(field, ray, 2150.0).has_value());
    EXPECT_FALSE(lineAtEstimate(field, ray, 2330.0).has_value());
    // The same ray 300 mm further out: the centre line alone, at 2150 + 180 / cos... mm.
    const Eigen::Vector2d far_foot = foot + 270.0 * n;
    const auto clear = lineAtEstimate(field, {far_foot.x(), far_foot.y(), heading}, 2300.0);
    ASSERT_TRUE(clear.has_value());
    EXPECT_EQ(clear->element, "centre-line");
    // A line met squarely with nothing near it.
    const auto square = lineAtEstimate(field, {-2000.0, -1500.0, 0.0}, 2030.0);
    ASSERT_TRUE(square.has_value());
    EXPECT_EQ(square->element, "centre-line");
    EXPECT_NEAR(square->distance_mm, 2000.0, 1e-6);
    // Too far from the estimate to be the line it shows.
    EXPECT_FALSE(lineAtEstimate(field, {-2000.0, -1500.0, 0.0}, 2300.0).has_value());
}

TEST(DistanceEvaluation, RefusesASetWithoutMeasuredPlacement)
{
    Scenario &s = scenario();
    ASSERT_TRUE(s.calibration.has_value()) << s.error;
    auto set = ImageSet::read((s.dir / "pitch-sweep").string());
    ASSERT_TRUE(set.ok());
    auto ev = evaluateDistances(*set, spl2012(), s.calibration->config);
    ASSERT_FALSE(ev.ok());
    EXPECT_NE(ev.message().find("measured placement"), std::string::npos);
}

TEST(ExtrinsicFit, TooFewPointsAndNoAngleSpreadAreClearErrors)
{
    const FieldModel field = spl2012();
    const HeadGeometry g = HeadGeometry::naoNominal();
    SweepMeasurement m;
    m.nominal_placement = SimTruth::nominal(field).nominal_placement;
    for (int i = 0; i < 3; ++i) {
        SweepFrame f;
        f.frame = i;
        f.reading = {0.0, degToRad(-10.0 + i)};
        f.camera_height_mm = 480.0;
        f.v_px = {200.0};
        f.pixel_angle_rad = {0.0};
        m.frames.push_back(f);
    }
    auto few = fitExtrinsic({m}, field, g);
    ASSERT_FALSE(few.ok());
    EXPECT_NE(few.message().find("line points"), std::string::npos) << few.message();

    // Enough points but all at one head pitch.
    for (int i = 0; i < 40; ++i) {
        SweepFrame f = m.frames.front();
        f.v_px = {100.0, 200.0, 300.0};
        f.pixel_angle_rad = {-0.2, 0.0, 0.2};
        m.frames.push_back(f);
    }
    auto flat = fitExtrinsic({m}, field, g);
    ASSERT_FALSE(flat.ok());
    EXPECT_NE(flat.message().find("spans only"), std::string::npos) << flat.message();
    EXPECT_FALSE(fitExtrinsic({}, field, g).ok());
}

TEST(ExtrinsicFit, ManyPointsThatFitNoLineAreWarnedOf)
{
    Scenario &s = scenario();
    ASSERT_TRUE(s.calibration.has_value()) << s.error;
    auto left_out = [](const ExtrinsicFit &fit, const std::string &camera) {
        for (const std::string &w : fit.warnings)
            if (w.rfind(camera + " camera:", 0) == 0 && w.find("were left out") != std::string::npos)
                return true;
        return false;
    };
    EXPECT_FALSE(left_out(s.calibration->fit, "bottom"));
    EXPECT_FALSE(left_out(s.calibration->fit, "top"));

    // The same sweep with a spurious crossing 4 degrees beside the first real one in every
    // bottom-camera frame (clutter the line finder took for paint): about a third of the camera's
    // points fit no line.
    auto set = ImageSet::read((s.dir / "pitch-sweep").string());
    ASSERT_TRUE(set.ok()) << set.message();
    const RobotConfig lens = trueLenses(s.truth);
    const SweepLenses lenses{CameraModel(lens.top.lens->intrinsics, lens.top.lens->distortion),
                             CameraModel(lens.bottom.lens->intrinsics, lens.bottom.lens->distortion)};
    auto m = measurePitchSweep(*set, lenses, s.truth.nominal_geometry);
    ASSERT_TRUE(m.ok()) << m.message();
    int added = 0;
    for (SweepFrame &f : m->frames) {
        if (f.camera != CameraId::Bottom || f.v_px.empty())
            continue;
        const double a = f.pixel_angle_rad.front() + degToRad(f.pixel_angle_rad.front() > 0 ? -4.0 : 4.0);
        f.v_px.push_back(f.v_px.front());
        f.pixel_angle_rad.push_back(a);
        ++added;
    }
    ASSERT_GT(added, 30);
    auto fit = fitExtrinsic({*m}, spl2012(), s.truth.nominal_geometry);
    ASSERT_TRUE(fit.ok()) << fit.message();
    EXPECT_TRUE(left_out(*fit, "bottom")) << "outliers " << fit->outliers << " of " << fit->points + fit->outliers;
}

TEST(ExtrinsicFit, SetsWithoutPitchSweepAreRefused)
{
    Scenario &s = scenario();
    ASSERT_TRUE(s.calibration.has_value()) << s.error;
    ExtrinsicRunOptions ro;
    auto r = calibrateExtrinsicFromSets({(s.dir / "offset").string()}, nullptr, ro);
    ASSERT_FALSE(r.ok());
    EXPECT_NE(r.message().find("pitch-sweep"), std::string::npos) << r.message();
}

TEST(SweepAdvice, RanksPlacementsThatSeeManyLinesFirst)
{
    const FieldModel field = spl2012();
    const auto advice = adviseSweepPlacements(field, HeadGeometry::naoNominal(), naoV6NominalIntrinsics(), 3);
    ASSERT_EQ(advice.size(), 3u);
    EXPECT_GE(advice[0].score, advice[1].score);
    EXPECT_GE(advice[1].score, advice[2].score);
    EXPECT_GE(advice[0].crossings, 4);
    EXPECT_LT(advice[0].bottom_min_pitch_rad, advice[0].bottom_max_pitch_rad);
    for (const SweepAdvice &a : advice) {
        EXPECT_TRUE(a.offset_mark);
        // The returned placements carry the prediction, as advice at one placement does.
        ASSERT_TRUE(a.predicted.ok);
        const SweepAccuracy at = adviseSweepAt(field, HeadGeometry::naoNominal(), naoV6NominalIntrinsics(),
                                               a.placement).predicted;
        EXPECT_DOUBLE_EQ(a.predicted.worstRayStdRad(), at.worstRayStdRad());
    }
}

TEST(SweepAdvice, RankingPutsAMarkForTheOffsetFirstThenCoverage)
{
    auto entry = [](double score, double ray_deg, bool mark) {
        SweepAdvice a;
        a.score = score;
        a.crossings = 5;
        a.offset_mark = mark;
        a.predicted.ok = true;
        a.predicted.bottom_ray_std_rad = a.predicted.top_ray_std_rad = degToRad(ray_deg);
        return a;
    };
    // A mark ahead for the offset first, then the coverage; the prediction does not rank.
    const auto ranked = rankSweepAdvice({entry(28.5, 0.22, true), entry(25.2, 0.08, true),
                                         entry(10.0, 0.01, true), entry(27.0, 0.02, false),
                                         entry(12.0, 0.05, true)});
    ASSERT_EQ(ranked.size(), 5u);
    EXPECT_DOUBLE_EQ(ranked[0].score, 28.5);
    EXPECT_DOUBLE_EQ(ranked[1].score, 25.2);
    EXPECT_DOUBLE_EQ(ranked[2].score, 12.0);
    EXPECT_DOUBLE_EQ(ranked[3].score, 10.0);
    EXPECT_DOUBLE_EQ(ranked[4].score, 27.0); // no mark for the offset
}

// The prediction of what a sweep can tell, on spl2020's stations whose rendered sweeps were
// studied (docs/extrinsic.md): facing the own goal from 2.4 m, the goal, goal area and penalty
// area lines squarely; from (-2500, -1000) at 150 deg, more lines but all 30 deg off square,
// where the fit's heading and mount roll traded with the distances (robot f3's roll 3.2 deg off);
// from (-1500, 0) facing the goal, nothing for the bottom camera between its feet and the
// penalty area 1.35 m ahead.
TEST(SweepAdvice, AnOffsetTheBottomCameraCannotCarryGetsASecondStation)
{
    const HeadGeometry g = HeadGeometry::naoNominal();
    const Intrinsics camera = naoV6NominalIntrinsics();
    // spl2020's first station faces the own goal from 2 m: the top camera centres the penalty
    // mark 1.2 m ahead at about 21 deg of head pitch, where the bottom camera looks at its feet
    // and no line lies (the penalty area's 0.85 m ahead leaves its view at about 12 deg).
    auto spl2020 = FieldModel::preset("spl2020");
    ASSERT_TRUE(spl2020.ok());
    const SweepAdvice first = adviseSweepPlacements(*spl2020, g, camera, 1).front();
    ASSERT_TRUE(first.offset_mark);
    ASSERT_TRUE(first.predicted.ok);
    EXPECT_LT(first.predicted.bottom_lines_max_pitch_rad, first.predicted.offset_top_pitch_rad);
    EXPECT_GT(first.predicted.offset_std_rad, degToRad(0.05));
    const auto second = adviseOffsetSweep(*spl2020, g, camera, first);
    ASSERT_TRUE(second.has_value());
    EXPECT_GE(second->predicted.bottom_lines_max_pitch_rad,
              std::min(first.predicted.offset_top_pitch_rad, first.predicted.bottom_sweep_max_pitch_rad));
    EXPECT_GT(second->crossings, 0);
    // spl2012's first sees the centre line 0.5 m ahead to the top of the bottom camera's sweep.
    const FieldModel field = spl2012();
    const SweepAdvice first12 = adviseSweepPlacements(field, g, camera, 1).front();
    EXPECT_GE(first12.predicted.bottom_lines_max_pitch_rad, first12.predicted.offset_top_pitch_rad);
    EXPECT_FALSE(adviseOffsetSweep(field, g, camera, first12).has_value());
    // Without a mark there is no offset to carry.
    SweepAdvice no_mark = first;
    no_mark.offset_mark = false;
    EXPECT_FALSE(adviseOffsetSweep(*spl2020, g, camera, no_mark).has_value());
}

TEST(SweepAccuracy, ObliqueLinesLeaveTheRollAndTheRaysWorseThanSquareOnes)
{
    auto field = FieldModel::preset("spl2020");
    ASSERT_TRUE(field.ok());
    const HeadGeometry g = HeadGeometry::naoNominal();
    const Intrinsics camera = naoV6NominalIntrinsics();
    const SweepAccuracy square = predictSweepAccuracy(*field, g, camera, {-2100.0, 0.0, kPi});
    const SweepAccuracy oblique = predictSweepAccuracy(*field, g, camera, {-2500.0, -1000.0, degToRad(150.0)});
    ASSERT_TRUE(square.ok);
    ASSERT_TRUE(oblique.ok);
    EXPECT_GT(oblique.crossings, 100);
    EXPECT_GT(oblique.worstRayStdRad(), 1.5 * square.worstRayStdRad());
    EXPECT_GT(oblique.bottom_roll_std_rad, 1.5 * square.bottom_roll_std_rad);
    EXPECT_GT(oblique.top_roll_std_rad, 1.5 * square.top_roll_std_rad);
    // Both well under the priors: the sweep does fix them.
    EXPECT_LT(square.worstRayStdRad(), degToRad(0.2));
    EXPECT_LT(square.heading_std_rad, degToRad(0.2));
}

TEST(SweepAccuracy, ACameraSeeingNoLineOverPartOfItsRangeHasItsProfileThereExtrapolated)
{
    auto field = FieldModel::preset("spl2020");
    ASSERT_TRUE(field.ok());
    const SweepAccuracy a = predictSweepAccuracy(*field, HeadGeometry::naoNominal(),
                                                 naoV6NominalIntrinsics(), {-1500.0, 0.0, kPi});
    ASSERT_TRUE(a.ok);
    EXPECT_GT(a.bottom_profile_std_rad, degToRad(0.2));
    EXPECT_GT(a.bottom_profile_std_rad, 4.0 * a.top_profile_std_rad);
    EXPECT_GE(a.bottom_ray_std_rad, a.bottom_profile_std_rad);
}

TEST(SweepAccuracy, NoLineInViewIsNoPrediction)
{
    // In the field's corner facing out over the carpet's border.
    const SweepAccuracy a = predictSweepAccuracy(spl2012(), HeadGeometry::naoNominal(),
                                                 naoV6NominalIntrinsics(), {-2900.0, 1900.0, degToRad(135.0)});
    EXPECT_FALSE(a.ok);
    EXPECT_EQ(a.crossings, 0);
}

TEST(SweepAdvice, APoorStationIsNamedWithTheFieldsBest)
{
    const HeadGeometry g = HeadGeometry::naoNominal();
    const Intrinsics camera = naoV6NominalIntrinsics();
    auto spl2020 = FieldModel::preset("spl2020");
    ASSERT_TRUE(spl2020.ok());
    // spl2020's own penalty mark: lines ahead only at 0.35 m and 2.4-4 m.
    auto poor = poorSweepStation(*spl2020, g, camera, SimTruth::nominal(*spl2020).nominal_placement);
    ASSERT_TRUE(poor.has_value());
    EXPECT_NE(poor->find("few field lines"), std::string::npos) << *poor;
    const SweepAdvice best = adviseSweepPlacements(*spl2020, g, camera, 1).front();
    EXPECT_FALSE(poorSweepStation(*spl2020, g, camera, best.placement).has_value());
    // spl2012's penalty mark fits well (the tests above) and is not flagged.
    const FieldModel field = spl2012();
    EXPECT_FALSE(poorSweepStation(field, g, camera, SimTruth::nominal(field).nominal_placement).has_value());
}

// Not part of the suite (a few minutes of rendering): the table of docs/extrinsic.md, "Over
// random robots". Run with
//   HMANAGER_RESOURCES=resources build/tests/test_core_extrinsic
//     --gtest_also_run_disabled_tests --gtest_filter='*DISABLED_ProfileAccuracyOverRandomRobots'
// HM_STUDY_SEEDS="1 2 3" picks the robots; HM_STUDY_DIR keeps the rendered sets for a re-run;
// HM_TEST_DRAW=100 takes another noise draw (here and in every scenario of this file);
// HM_STUDY_PROFILE=1 prints each camera's profile error and its points per 2 degrees of reading,
// HM_STUDY_CANDIDATES=1 the held-out errors of every degree and form; HM_STUDY_STATION="x,y,deg"
// puts every robot down at another station for all its sets; HM_STUDY_NO_NOISE=1 renders without
// encoder and picture noise, HM_STUDY_NO_TILT / NO_ROLL / NO_YAW without a mount error (below);
// HM_STUDY_RESIDUALS=1 prints the correction the points imply, by line.
TEST(ExtrinsicStudy, DISABLED_ProfileAccuracyOverRandomRobots)
{
    std::vector<std::uint64_t> seeds = {1, 2, 3, 4, 6, 7, 8, 9};
    if (const char *env = std::getenv("HM_STUDY_SEEDS")) {
        seeds.clear();
        std::istringstream in(env);
        for (std::uint64_t s; in >> s;)
            seeds.push_back(s);
    }
    const char *keep = std::getenv("HM_STUDY_DIR");
    const fs::path root = keep ? fs::path(keep)
                               : fs::temp_directory_path() /
                                     ("hm_study_extrinsic_" + std::to_string(::getpid()));
    const FieldModel field = spl2012();
    std::printf("| seed | degree bottom / top | bottom profile max err deg (at reading deg) | top | height offset err mm | "
                "placement err mm | offset err deg | adjusted mean / max %% |\n");
    std::optional<Placement> station; // HM_STUDY_STATION="x,y,heading_deg": sweep from there
    if (const char *env = std::getenv("HM_STUDY_STATION")) {
        double x = 0, y = 0, h = 0;
        ASSERT_EQ(std::sscanf(env, "%lf,%lf,%lf", &x, &y, &h), 3) << env;
        station = Placement{x, y, degToRad(h)};
    }
    for (std::uint64_t seed : seeds) {
        SimTruth t = station ? SimTruth::random(seed, field).putDownAt(*station) : SimTruth::random(seed, field);
        // What the profile model leaves out, one at a time: HM_STUDY_NO_ROLL=1 / HM_STUDY_NO_TILT=1 /
        // HM_STUDY_NO_YAW=1 render the robot with its cameras' nominal mount roll / tilt / yaw.
        for (CameraId cam : {CameraId::Top, CameraId::Bottom}) {
            CameraMount &m = cam == CameraId::Top ? t.top.mount : t.bottom.mount;
            if (std::getenv("HM_STUDY_NO_ROLL"))
                m.roll_rad = t.nominal_geometry.mount(cam).roll_rad;
            if (std::getenv("HM_STUDY_NO_TILT"))
                m.tilt_rad = t.nominal_geometry.mount(cam).tilt_rad;
            if (std::getenv("HM_STUDY_NO_YAW"))
                m.yaw_rad = t.nominal_geometry.mount(cam).yaw_rad;
        }
        if (std::getenv("HM_STUDY_NO_TEXTURE")) // the carpet's texture is the same in every frame
            t.imaging.carpet_texture = 0.0;
        if (std::getenv("HM_STUDY_NO_NOISE")) { // no encoder noise and no picture noise: what is left is bias
            t.encoder_noise_rad = 0.0;
            t.imaging.noise_sigma = 0.0;
            t.imaging.carpet_texture = 0.0;
        }
        const fs::path dir = root / std::to_string(seed);
        SimulateOptions o;
        o.seed = seed;
        if (const char *draw = std::getenv("HM_TEST_DRAW")) // another noise draw of the same robots
            o.seed += static_cast<std::uint64_t>(std::atoll(draw));
        for (Plan p : {Plan::PitchSweep, Plan::Offset, Plan::Validation})
            if (!fs::exists(dir / toString(p) / "manifest.xml")) {
                fs::remove_all(dir / toString(p));
                auto r = simulateImageSet(t, p, (dir / toString(p)).string(), o);
                ASSERT_TRUE(r.ok()) << r.message();
            }
        const RobotConfig lens = trueLenses(t);
        ExtrinsicRunOptions ro;
        ro.tool_version = "study";
        if (const char *d = std::getenv("HM_STUDY_DEGREE"))
            ro.fit.degree = std::atoi(d);
        ro.date_utc = "2026-01-01T00:00:00Z";
        auto cal = calibrateExtrinsicFromSets({(dir / "pitch-sweep").string(), (dir / "offset").string()},
                                              &lens, ro);
        ASSERT_TRUE(cal.ok()) << cal.message();
        const ExtrinsicFit &fit = cal->fit;
        double worst[2] = {0, 0}, at[2] = {0, 0}, worst_z[2] = {0, 0};
        for (CameraId cam : {CameraId::Bottom, CameraId::Top}) {
            const auto &prof = cam == CameraId::Top ? fit.top_angle : fit.bottom_angle;
            ASSERT_TRUE(prof.has_value());
            const int c = cam == CameraId::Top ? 1 : 0;
            const ProfileMiss miss = worstProfileError(*prof, t, cam);
            worst[c] = miss.error_rad;
            at[c] = miss.at_rad;
            for (double q = prof->min_alpha_rad; q <= prof->max_alpha_rad; q += degToRad(0.25))
                worst_z[c] = std::max(worst_z[c], std::abs(evaluateProfilePolynomial(*prof, q) -
                                                           t.trueCorrectionRad(cam, q)) /
                                                      angleProfileStdRad(fit, cam, q));
        }
        auto set = ImageSet::read((dir / "validation").string());
        ASSERT_TRUE(set.ok());
        auto ev = evaluateDistances(*set, field, cal->config);
        ASSERT_TRUE(ev.ok()) << ev.message();
        const Placement &p = fit.placements.front();
        std::printf("| %llu | %d / %d | %.3f (%.0f) | %.3f (%.0f) | %.1f | %.1f | %.3f | %.2f / %.2f |\n",
                    static_cast<unsigned long long>(seed), fit.bottom_angle->degree, fit.top_angle->degree,
                    radToDeg(worst[0]), radToDeg(at[0]),
                    radToDeg(worst[1]), radToDeg(at[1]),
                    fit.height_offset_mm - (t.neck_height_mm - t.nominal_geometry.neck_height_mm),
                    std::hypot(p.x_mm - t.placement.x_mm, p.y_mm - t.placement.y_mm),
                    cal->offset ? radToDeg(cal->offset->pitch_rad - t.offsetPitchRad()) : 0.0,
                    ev->adjusted_mean_pct, ev->adjusted_max_pct);
        const DistanceSample *worst_sample = nullptr;
        for (const DistanceSample &ds : ev->samples)
            if (!worst_sample || ds.adjustedErrorPct() > worst_sample->adjustedErrorPct())
                worst_sample = &ds;
        if (worst_sample)
            std::printf("    worst sample: frame %d %s %s v %.0f px, %s at %.0f mm, adjusted %.0f mm (%.2f %%)\n",
                        worst_sample->frame, toString(worst_sample->camera).c_str(),
                        toString(worst_sample->position).c_str(), worst_sample->v_px, worst_sample->element.c_str(),
                        worst_sample->true_mm, worst_sample->adjusted_mm, worst_sample->adjustedErrorPct());
        for (CameraId cam : {CameraId::Bottom, CameraId::Top}) { // the profile's reported error
            const int c = cam == CameraId::Top ? 1 : 0;
            const auto w = angleProfileWorstStd(fit, cam);
            std::printf("    %s profile: worst error %.3f deg at %.1f is %.1f of its std %.3f; largest std %.3f deg at %.1f; "
                        "largest error / std %.1f\n",
                        toString(cam).c_str(), radToDeg(worst[c]), radToDeg(at[c]),
                        worst[c] / angleProfileStdRad(fit, cam, at[c]), radToDeg(angleProfileStdRad(fit, cam, at[c])),
                        w ? radToDeg(w->max_std_rad) : 0.0, w ? radToDeg(w->at_reading_rad) : 0.0, worst_z[c]);
        }
        if (fit.offset_pitch_rad) // the offset from the sweep alone (used where a set has no offset frames)
            std::printf("    sweep offset: err %.3f deg, std %.3f deg, z %.1f\n",
                        radToDeg(*fit.offset_pitch_rad - t.offsetPitchRad()), radToDeg(fit.offset_pitch_std_rad),
                        (*fit.offset_pitch_rad - t.offsetPitchRad()) / fit.offset_pitch_std_rad);
        std::printf("    placement z: x %.1f y %.1f heading %.1f height %.1f (std %.1f mm, %.1f mm, %.2f deg, %.1f mm)\n",
                    (p.x_mm - t.placement.x_mm) / fit.placement_std.front()[0],
                    (p.y_mm - t.placement.y_mm) / fit.placement_std.front()[1],
                    // the fitted heading carries the servo's yaw error and the bottom camera's mount yaw
                    (p.heading_rad - t.placement.heading_rad - t.yaw_error_rad - t.mountError(CameraId::Bottom).yaw_rad) /
                        fit.placement_std.front()[2],
                    (fit.height_offset_mm - (t.neck_height_mm - t.nominal_geometry.neck_height_mm)) /
                        fit.height_offset_std_mm,
                    fit.placement_std.front()[0], fit.placement_std.front()[1],
                    radToDeg(fit.placement_std.front()[2]), fit.height_offset_std_mm);
        std::printf("    mount: roll bottom %+.2f (true %+.2f +- %.2f), top %+.2f (true %+.2f +- %.2f); "
                    "top yaw %+.2f (true %+.2f +- %.2f) deg\n",
                    radToDeg(fit.mount_roll_rad[0]), radToDeg(t.mountError(CameraId::Bottom).roll_rad),
                    radToDeg(fit.mount_roll_std_rad[0]), radToDeg(fit.mount_roll_rad[1]),
                    radToDeg(t.mountError(CameraId::Top).roll_rad), radToDeg(fit.mount_roll_std_rad[1]),
                    radToDeg(fit.mount_yaw_rad[1]),
                    radToDeg(t.mountError(CameraId::Top).yaw_rad - t.mountError(CameraId::Bottom).yaw_rad),
                    radToDeg(fit.mount_yaw_std_rad[1]));
        if (std::getenv("HM_STUDY_PROFILE"))
            for (CameraId cam : {CameraId::Bottom, CameraId::Top}) {
                const auto &prof = cam == CameraId::Top ? fit.top_angle : fit.bottom_angle;
                std::printf("    %s:", toString(cam).c_str());
                for (double q = prof->min_alpha_rad; q <= prof->max_alpha_rad + 1e-9; q += degToRad(2.0)) {
                    int n = 0, out = 0;
                    double sr = 0;
                    for (const SweepResidual &r : fit.residuals)
                        if (r.camera == cam && std::abs(r.reading_pitch_rad - q) < degToRad(1.0)) {
                            if (r.outlier) { ++out; continue; }
                            ++n;
                            sr += r.fitted_distance_mm - r.true_distance_mm;
                        }
                    std::printf(" [%.0f: %+.3f n%d o%d]", radToDeg(q),
                                radToDeg(evaluateProfilePolynomial(*prof, q) - t.trueCorrectionRad(cam, q)), n, out);
                }
                std::printf("\n");
            }
        // HM_STUDY_DUMP=DIR: per robot a CSV of every line point (camera, frame, reading, the
        // correction it implies under the fit, outlier) and one of the true correction over the
        // readings, for fitting the profile by other means offline.
        if (const char *dump = std::getenv("HM_STUDY_DUMP")) {
            fs::create_directories(dump);
            std::ofstream pts(fs::path(dump) / (std::to_string(seed) + "-points.csv"));
            pts << "camera,frame,reading_deg,implied_deg,outlier\n";
            for (const SweepResidual &r : fit.residuals) {
                const auto &prof = r.camera == CameraId::Top ? fit.top_angle : fit.bottom_angle;
                pts << toString(r.camera) << ',' << r.frame << ',' << radToDeg(r.reading_pitch_rad) << ','
                    << radToDeg(evaluateProfilePolynomial(*prof, r.reading_pitch_rad) + r.residual_rad) << ','
                    << int(r.outlier) << '\n';
            }
            std::ofstream tru(fs::path(dump) / (std::to_string(seed) + "-truth.csv"));
            tru << "camera,reading_deg,truth_deg,fit_deg,lo_deg,hi_deg\n";
            for (CameraId cam : {CameraId::Bottom, CameraId::Top}) {
                const auto &prof = cam == CameraId::Top ? fit.top_angle : fit.bottom_angle;
                for (double q = prof->min_alpha_rad; q <= prof->max_alpha_rad; q += degToRad(0.25))
                    tru << toString(cam) << ',' << radToDeg(q) << ',' << radToDeg(t.trueCorrectionRad(cam, q)) << ','
                        << radToDeg(evaluateProfilePolynomial(*prof, q)) << ',' << radToDeg(prof->min_alpha_rad)
                        << ',' << radToDeg(prof->max_alpha_rad) << '\n';
            }
        }
        // HM_STUDY_RESIDUALS=1: per camera, 2 degrees of reading and line, the correction each point
        // implies. It leaves out the camera centre's motion with the correction, so both columns
        // carry an offset that grows with the correction (~0.1-0.2 deg): compare lines within a bin.
        if (std::getenv("HM_STUDY_RESIDUALS"))
            for (CameraId cam : {CameraId::Bottom, CameraId::Top}) {
                const auto &prof = cam == CameraId::Top ? fit.top_angle : fit.bottom_angle;
                std::map<std::pair<int, std::string>, std::array<double, 3>> by; // n, sum(implied - truth), sum(implied - fit)
                for (const SweepResidual &r : fit.residuals) {
                    if (r.camera != cam || r.outlier || r.true_distance_mm <= 0)
                        continue;
                    const double fitted = evaluateProfilePolynomial(*prof, r.reading_pitch_rad);
                    const double H = r.fitted_distance_mm * std::tan(r.alpha_rad + fitted);
                    const double implied = std::atan2(H, r.true_distance_mm) - r.alpha_rad;
                    const double truth = t.trueCorrectionRad(cam, r.reading_pitch_rad);
                    auto &slot = by[{int(std::floor(radToDeg(r.reading_pitch_rad) / 2.0)), r.element + "@" + std::to_string(r.set)}];
                    slot[0] += 1;
                    slot[1] += implied - truth;
                    slot[2] += implied - fitted;
                }
                for (const auto &[key, v] : by)
                    std::printf("    res %s [%d, %d) %-28s n%2.0f data-truth %+.3f data-fit %+.3f deg\n", toString(cam).c_str(),
                                2 * key.first, 2 * key.first + 2, key.second.c_str(), v[0], radToDeg(v[1] / v[0]),
                                radToDeg(v[2] / v[0]));
            }
        if (std::getenv("HM_STUDY_CANDIDATES"))
            for (const ProfileCandidate &c : fit.candidates)
                std::printf("    %s %d: %.3f %% / bottom %.4f top %.4f deg\n", toString(c.form).c_str(), c.degree,
                            c.cv_mean_pct, c.cv_rms_deg[0], c.cv_rms_deg[1]);
        std::fflush(stdout);
    }
    if (!keep)
        fs::remove_all(root);
}
