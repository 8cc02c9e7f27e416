// The top/bottom offset from views of one field mark (docs/extrinsic.md): views that are not centred
// count as centred ones, and views of another blob are set aside.
#include "hm/core/camera_offset.h"

#include "field_fixture.h"

#include "hm/core/field_model.h"
#include "hm/core/imageset.h"
#include "hm/core/renderer.h"
#include "hm/core/sim_truth.h"
#include "hm/core/simulation.h"
#include "hm/core/units.h"

#include <gtest/gtest.h>

#include <unistd.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <string>

namespace hm {
namespace {

namespace fs = std::filesystem;

const FieldModel &field()
{
    static const FieldModel f = hmtest::spl2012();
    return f;
}

// Views of a mark on a grid of pixels around (u, v) of each camera, with errors that follow a
// mount's roll: depression error = tilt + roll * right, bearing error = yaw - roll * down (right
// and down in tangent units from the principal point).
struct ViewGrid {
    OffsetModel model;
    double tilt[2] = {degToRad(0.8), degToRad(-0.4)};  // bottom, top
    double roll[2] = {degToRad(2.0), degToRad(-1.5)};
    double yaw[2] = {degToRad(0.3), degToRad(-0.2)};

    ViewGrid()
    {
        const Intrinsics in = naoV6NominalIntrinsics(640, 480);
        model.top_lens = CameraModel(in);
        model.bottom_lens = CameraModel(in);
    }

    // A 5 x 5 grid 40 px apart centred at (u, v), the head reading following the view's row.
    std::vector<OffsetSample> samples(double u, double v) const
    {
        std::vector<OffsetSample> out;
        for (CameraId cam : {CameraId::Bottom, CameraId::Top}) {
            const std::size_t c = cam == CameraId::Top ? 1 : 0;
            const Intrinsics &in = model.lens(cam).intrinsics();
            for (int j = -2; j <= 2; ++j)
                for (int i = -2; i <= 2; ++i) {
                    OffsetSample s;
                    s.camera = cam;
                    s.pixel = {u + 40.0 * i, v + 40.0 * j};
                    const double right = (s.pixel.x() - in.u0) / in.fx;
                    const double down = (s.pixel.y() - in.v0) / in.fy;
                    s.reading = {degToRad(2.0 * i), degToRad(c ? 11.0 : -28.0) - down};
                    s.pitch_error_rad = tilt[c] + roll[c] * right;
                    s.yaw_error_rad = yaw[c] - roll[c] * down;
                    out.push_back(s);
                }
        }
        return out;
    }
    double offsetPitch() const
    {
        return model.nominal.bottom.tilt_rad - model.nominal.top.tilt_rad + tilt[0] - tilt[1];
    }
};

TEST(CameraOffset, ViewsOffTheCentreCountAsACentredMarkDespiteTheMountsRoll)
{
    const ViewGrid g;
    // The mark lands 60 px right of and 45 px below the centre on average: a plain mean would
    // carry each camera's roll times that, 0.37 deg in pitch.
    auto r = combineOffsetSamples(g.model, g.samples(380.0, 285.0));
    ASSERT_TRUE(r.ok()) << r.message();
    EXPECT_NEAR(r->pitch_rad, g.offsetPitch(), 1e-9);
    EXPECT_NEAR(r->yaw_rad, g.yaw[0] - g.yaw[1], 1e-9);
    // The readings where a centred mark would be: the middle row's, less the row's offset.
    const Intrinsics &in = g.model.bottom_lens.intrinsics();
    EXPECT_NEAR(r->centred_readings[0].pitch_rad, degToRad(-28.0), 1e-9);
    EXPECT_NEAR(r->centred_readings[1].pitch_rad, degToRad(11.0), 1e-9);
    EXPECT_NEAR(r->centred_readings[0].yaw_rad, degToRad(-2.0 * (380.0 - in.u0) / 40.0), 1e-9);
}

TEST(CameraOffset, ViewsOutsideTheBottomProfilesRangeAreNamedOnce)
{
    // A sweep whose bottom camera saw lines only up to -5 deg of head pitch: the top camera's
    // views (-2..15 deg) take the profile extrapolated, which the fit says once, with how many
    // views and where, not once a view.
    ViewGrid g;
    PitchProfile p;
    p.form = PitchProfile::Form::AngleCorrection;
    p.degree = 0;
    p.coefficients = {0.0};
    p.min_alpha_rad = degToRad(-45.0);
    p.max_alpha_rad = degToRad(-5.0);
    g.model.bottom_profile = p;
    auto r = combineOffsetSamples(g.model, g.samples(380.0, 285.0));
    ASSERT_TRUE(r.ok()) << r.message();
    EXPECT_NEAR(r->pitch_rad, g.offsetPitch(), 1e-9);
    int named = 0;
    for (const std::string &w : r->warnings)
        if (w.find("outside the bottom profile's swept range") != std::string::npos) {
            ++named;
            EXPECT_NE(w.find("25 of 50 offset views"), std::string::npos) << w;
            EXPECT_NE(w.find("(-45.0..-5.0 deg)"), std::string::npos) << w;
        }
    EXPECT_EQ(named, 1);
    // Within the range: nothing to say.
    g.model.bottom_profile->max_alpha_rad = degToRad(20.0);
    auto inside = combineOffsetSamples(g.model, g.samples(380.0, 285.0));
    ASSERT_TRUE(inside.ok()) << inside.message();
    for (const std::string &w : inside->warnings)
        EXPECT_EQ(w.find("swept range"), std::string::npos) << w;
}

TEST(CameraOffset, ViewsOfAnotherBlobAreSetAsideAndCounted)
{
    const ViewGrid g;
    auto samples = g.samples(350.0, 260.0);
    // Three top views found a line's piece 40 px above the mark: 3-4 deg off in depression (in
    // the mean they would move the offset by 0.4 deg).
    for (std::size_t i : {27u, 31u, 40u}) {
        ASSERT_EQ(samples[i].camera, CameraId::Top);
        samples[i].pitch_error_rad += degToRad(3.7);
        samples[i].yaw_error_rad += degToRad(0.4);
    }
    // And small, realistic scatter on every view (encoder noise ~0.1 deg).
    for (std::size_t i = 0; i < samples.size(); ++i)
        samples[i].pitch_error_rad += degToRad(0.1) * std::sin(1.7 * double(i));
    auto r = combineOffsetSamples(g.model, samples);
    ASSERT_TRUE(r.ok()) << r.message();
    EXPECT_NEAR(radToDeg(r->pitch_rad), radToDeg(g.offsetPitch()), 0.05);
    EXPECT_NEAR(radToDeg(r->yaw_rad), radToDeg(g.yaw[0] - g.yaw[1]), 1e-6);
    EXPECT_EQ(r->samples.size(), samples.size());
    EXPECT_EQ(r->usedSamples(), int(samples.size()) - 3);
    for (std::size_t i : {27u, 31u, 40u})
        EXPECT_FALSE(r->samples[i].used) << i;
    bool counted = false;
    for (const std::string &w : r->warnings)
        counted = counted || w.find("3 of 50 offset views set aside") != std::string::npos;
    EXPECT_TRUE(counted);
}

TEST(CameraOffset, ViewsAtOnePixelAreAveraged)
{
    const ViewGrid g;
    std::vector<OffsetSample> samples;
    for (const OffsetSample &s : g.samples(380.0, 285.0))
        if (s.pixel == Eigen::Vector2d(380.0, 285.0))
            for (int k = 0; k < 4; ++k)
                samples.push_back(s);
    ASSERT_EQ(samples.size(), 8u);
    auto r = combineOffsetSamples(g.model, samples);
    ASSERT_TRUE(r.ok()) << r.message();
    // No spread, no slope: the views' own errors, roll and all.
    const Intrinsics &in = g.model.bottom_lens.intrinsics();
    EXPECT_NEAR(r->pitch_rad, g.offsetPitch() + (g.roll[0] - g.roll[1]) * (380.0 - in.u0) / in.fx, 1e-9);
    EXPECT_NEAR(r->pitch_std_rad, 0.0, 1e-12);
}

TEST(CameraOffset, ARolledMountDoesNotBiasTheOffsetFromRenderedFrames)
{
    // A robot put down 150 mm to the side of where the team meant, so the planned views land well
    // right of the centre, with both mounts rolled and tilted off their nominal and no servo error.
    SimTruth t = SimTruth::nominal(field());
    t.placement.y_mm += 150.0;
    t.bottom.mount.roll_rad += degToRad(2.0);
    t.top.mount.roll_rad -= degToRad(1.5);
    t.bottom.mount.tilt_rad += degToRad(0.8);
    t.top.mount.tilt_rad -= degToRad(0.4);
    t.imaging.noise_sigma = 2.0;
    const fs::path dir = fs::temp_directory_path() / ("hm_offset_test_" + std::to_string(::getpid()));
    fs::remove_all(dir);
    SimulateOptions o;
    o.overwrite = true;
    auto set = simulateImageSet(t, Plan::Offset, dir.string(), o);
    ASSERT_TRUE(set.ok()) << set.message();

    OffsetModel m;
    m.nominal = t.nominal_geometry;
    m.top_lens = t.top.model();
    m.bottom_lens = t.bottom.model();
    m.placement = t.placement;
    auto r = offsetFromImageSet(*set, field(), m);
    fs::remove_all(dir);
    ASSERT_TRUE(r.ok()) << r.message();
    // The views' mean column is tens of pixels right of the centre.
    double right = 0.0;
    for (const OffsetSample &s : r->samples)
        right += (s.pixel.x() - m.lens(s.camera).intrinsics().u0) / double(r->samples.size());
    std::printf("mean column %.1f px right of the centre; offset error %.4f deg, yaw %.4f deg\n", right,
                radToDeg(r->pitch_rad - t.offsetPitchRad()),
                radToDeg(r->yaw_rad - t.offsetYawRad(r->centred_readings[0], r->centred_readings[1])));
    EXPECT_GT(right, 20.0);
    // Rendered without encoder noise: what is left is the mark's detection, hundredths of a pixel.
    EXPECT_NEAR(radToDeg(r->pitch_rad), radToDeg(t.offsetPitchRad()), 0.02);
    EXPECT_NEAR(radToDeg(r->yaw_rad),
                radToDeg(t.offsetYawRad(r->centred_readings[0], r->centred_readings[1])), 0.02);
    EXPECT_LT(r->pitch_std_rad, degToRad(0.02));
}

TEST(CameraOffset, AMarkPaintedAcrossALineIsNotTheTarget)
{
    // spl2020's centre mark lies on the centre line: no blob of its own, and from (-500, -1000)
    // facing it the bottom camera never found it, so the offset failed. The target is then the
    // next mark 1-3.5 m ahead, or none.
    auto spl2020 = FieldModel::preset("spl2020");
    ASSERT_TRUE(spl2020.ok()) << spl2020.message();
    const Placement facing_centre{-500.0, -1000.0, degToRad(30.0)};
    EXPECT_FALSE(offsetTargetMark(*spl2020, facing_centre).has_value());
    // The penalty mark, clear of the lines, is taken.
    const auto penalty = offsetTargetMark(*spl2020, {-2000.0, -500.0, kPi});
    ASSERT_TRUE(penalty.has_value());
    EXPECT_LT(penalty->x(), -3000.0);
}

TEST(CameraOffset, AFaintLineNearerThePredictionIsNotTakenForTheMark)
{
    // Random robot 38 looks at the opponent penalty mark 2.5 m ahead. Its top camera's mount is
    // tilted 2.6 degrees from the bottom's beyond the nominal, so through the bottom profile the
    // mark was predicted 25-50 px above where it appears, near the far goal line and goal-area
    // line. Those are thinner than a pixel there and cross the detector's threshold only in
    // compact pieces: 17 of the 27 top views took one for the mark, and the offset came out 4.9
    // degrees off. Here each top view of the plan, predicted 35 px above the mark.
    const SimTruth t = SimTruth::random(38, field());
    auto shots = planShots(Plan::Offset, t);
    ASSERT_TRUE(shots.ok()) << shots.message();
    const auto target = offsetTargetMark(field(), t.nominal_placement);
    ASSERT_TRUE(target.has_value());
    const Renderer renderer(field());
    int views = 0, found = 0;
    for (const PlannedShot &shot : *shots) {
        if (shot.camera != CameraId::Top)
            continue;
        const CameraView truth_view = t.trueView(CameraId::Top, shot.command);
        const auto mark_px = truth_view.groundToPixel(t.placement.toRobot(*target));
        ASSERT_TRUE(mark_px.has_value());
        ++views;
        const cv::Mat bgr = renderer.render(t, CameraId::Top, shot.command, 100 + views).bgr;
        const auto det = detectMark(bgr, *mark_px - Eigen::Vector2d(0.0, 35.0), 150.0, 90.0);
        if (det && (det->pixel - *mark_px).norm() < 1.5)
            ++found;
        else if (det)
            ADD_FAILURE() << "view " << views << ": took (" << det->pixel.x() << ", " << det->pixel.y()
                          << ") for the mark at (" << mark_px->x() << ", " << mark_px->y() << ")";
    }
    EXPECT_EQ(views, 27);
    EXPECT_EQ(found, views);
}

} // namespace
} // namespace hm
