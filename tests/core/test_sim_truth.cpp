#include "hm/core/sim_truth.h"

#include "hm/core/units.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <sstream>
#include <string>

namespace hm {
namespace {

namespace fs = std::filesystem;

const double kPitchMinRad = degToRad(-38.5);
const double kPitchMaxRad = degToRad(29.5);

const FieldModel &field()
{
    static const Result<FieldModel> f = FieldModel::preset("spl2012");
    if (!f.ok()) {
        ADD_FAILURE() << "cannot load the spl2012 field: " << f.message();
        std::abort();
    }
    return f.value();
}

// A fresh directory per test, removed afterwards.
class TempDir
{
public:
    TempDir()
    {
        std::string templ = (fs::temp_directory_path() / "hm_truth_XXXXXX").string();
        if (!::mkdtemp(templ.data()))
            std::abort();
        m_path = templ;
    }
    ~TempDir()
    {
        std::error_code ec;
        fs::remove_all(m_path, ec);
    }
    std::string file(const std::string &name) const { return (m_path / name).string(); }
    const fs::path &path() const { return m_path; }

private:
    fs::path m_path;
};

std::string readText(const std::string &path)
{
    std::ifstream in(path, std::ios::binary);
    return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

void writeText(const std::string &path, const std::string &text)
{
    std::ofstream out(path, std::ios::binary);
    out << text;
}

// 1-based line of the first occurrence of needle.
int lineOf(const std::string &text, const std::string &needle)
{
    const auto pos = text.find(needle);
    if (pos == std::string::npos)
        return -1;
    return 1 + static_cast<int>(std::count(text.begin(), text.begin() + pos, '\n'));
}

// Empty when the two truths are bit-for-bit equal, else the first field that differs.
std::string firstDifference(const SimTruth &a, const SimTruth &b)
{
    std::ostringstream d;
    auto num = [&](const char *what, double x, double y) {
        // Compare bits, not values: -0 vs 0 or a changed NaN would also be a lossy round trip.
        if (d.tellp() == 0 && std::memcmp(&x, &y, sizeof x) != 0) {
            d.precision(17);
            d << what << ": " << x << " vs " << y;
        }
    };
    auto str = [&](const char *what, const std::string &x, const std::string &y) {
        if (d.tellp() == 0 && x != y)
            d << what << ": '" << x << "' vs '" << y << "'";
    };
    auto placement = [&](const char *what, const Placement &x, const Placement &y) {
        num(what, x.x_mm, y.x_mm);
        num(what, x.y_mm, y.y_mm);
        num(what, x.heading_rad, y.heading_rad);
    };
    auto mount = [&](const char *what, const CameraMount &x, const CameraMount &y) {
        for (int i = 0; i < 3; ++i)
            num(what, x.offset_mm[i], y.offset_mm[i]);
        num(what, x.tilt_rad, y.tilt_rad);
        num(what, x.roll_rad, y.roll_rad);
        num(what, x.yaw_rad, y.yaw_rad);
    };
    auto camera = [&](const char *what, const CameraTruth &x, const CameraTruth &y) {
        num(what, x.intrinsics.width, y.intrinsics.width);
        num(what, x.intrinsics.height, y.intrinsics.height);
        num(what, x.intrinsics.fx, y.intrinsics.fx);
        num(what, x.intrinsics.fy, y.intrinsics.fy);
        num(what, x.intrinsics.u0, y.intrinsics.u0);
        num(what, x.intrinsics.v0, y.intrinsics.v0);
        if (d.tellp() == 0 && x.distortion.model != y.distortion.model)
            d << what << ": distortion model differs";
        for (int i = 0; i < 3; ++i) {
            num(what, x.distortion.k_u[i], y.distortion.k_u[i]);
            num(what, x.distortion.k_v[i], y.distortion.k_v[i]);
        }
        mount(what, x.mount, y.mount);
    };
    str("robot_id", a.robot_id, b.robot_id);
    str("field_preset", a.field_preset, b.field_preset);
    placement("placement", a.placement, b.placement);
    placement("nominal_placement", a.nominal_placement, b.nominal_placement);
    num("nominal neck", a.nominal_geometry.neck_height_mm, b.nominal_geometry.neck_height_mm);
    mount("nominal top mount", a.nominal_geometry.top, b.nominal_geometry.top);
    mount("nominal bottom mount", a.nominal_geometry.bottom, b.nominal_geometry.bottom);
    num("neck_height_mm", a.neck_height_mm, b.neck_height_mm);
    num("pitch centre", a.pitch_error.centre_rad, b.pitch_error.centre_rad);
    if (d.tellp() == 0 && a.pitch_error.poly_rad.size() != b.pitch_error.poly_rad.size())
        d << "pitch polynomial degree differs";
    for (std::size_t i = 0; d.tellp() == 0 && i < a.pitch_error.poly_rad.size(); ++i)
        num("pitch poly", a.pitch_error.poly_rad[i], b.pitch_error.poly_rad[i]);
    num("sine amplitude", a.pitch_error.sine_amplitude_rad, b.pitch_error.sine_amplitude_rad);
    num("sine period", a.pitch_error.sine_period_rad, b.pitch_error.sine_period_rad);
    num("sine phase", a.pitch_error.sine_phase_rad, b.pitch_error.sine_phase_rad);
    num("yaw_error_rad", a.yaw_error_rad, b.yaw_error_rad);
    num("encoder_noise_rad", a.encoder_noise_rad, b.encoder_noise_rad);
    num("pixel_noise_sigma_px", a.pixel_noise_sigma_px, b.pixel_noise_sigma_px);
    camera("top", a.top, b.top);
    camera("bottom", a.bottom, b.bottom);
    num("noise", a.imaging.noise_sigma, b.imaging.noise_sigma);
    num("blur", a.imaging.blur_sigma_px, b.imaging.blur_sigma_px);
    num("gradient", a.imaging.lighting_gradient, b.imaging.lighting_gradient);
    num("gradient angle", a.imaging.lighting_angle_rad, b.imaging.lighting_angle_rad);
    num("vignetting", a.imaging.vignetting, b.imaging.vignetting);
    num("texture", a.imaging.carpet_texture, b.imaging.carpet_texture);
    if (d.tellp() == 0 && a.distractors.size() != b.distractors.size())
        d << "distractor count differs";
    for (std::size_t i = 0; d.tellp() == 0 && i < a.distractors.size(); ++i) {
        if (a.distractors[i].kind != b.distractors[i].kind)
            d << "distractor kind differs";
        num("distractor x", a.distractors[i].field_xy_mm.x(), b.distractors[i].field_xy_mm.x());
        num("distractor y", a.distractors[i].field_xy_mm.y(), b.distractors[i].field_xy_mm.y());
        num("distractor size", a.distractors[i].size_mm, b.distractors[i].size_mm);
    }
    return d.str();
}

double maxAbsPitchError(const PitchErrorProfile &p)
{
    // A grid unlike the generator's, so the bound is not only met where it was checked.
    double worst = 0.0;
    for (int i = 0; i <= 1237; ++i)
        worst = std::max(worst, std::abs(p.errorRad(kPitchMinRad + (kPitchMaxRad - kPitchMinRad) * i / 1237.0)));
    return worst;
}

// ---------------------------------------------------------------------------------------------

TEST(PitchErrorProfile, EvaluatesPolynomialAndSine)
{
    PitchErrorProfile p;
    EXPECT_EQ(p.errorRad(0.3), 0.0); // empty polynomial, no sine: no error

    p.centre_rad = 0.1;
    p.poly_rad = {0.01, -0.02, 0.5};
    p.sine_amplitude_rad = 0.003;
    p.sine_period_rad = 0.4;
    p.sine_phase_rad = 0.7;
    for (double q : {-0.6, -0.1, 0.1, 0.25, 0.5}) {
        const double d = q - 0.1;
        const double expected = 0.01 - 0.02 * d + 0.5 * d * d
                                + 0.003 * std::sin(2.0 * kPi * d / 0.4 + 0.7);
        EXPECT_NEAR(p.errorRad(q), expected, 1e-15) << q;
    }
}

TEST(SimTruth, NominalHasNoErrors)
{
    const SimTruth t = SimTruth::nominal(field());
    EXPECT_EQ(t.field_preset, field().name());
    EXPECT_NEAR(t.offsetPitchRad(), degToRad(38.5), 1e-9);
    EXPECT_EQ(t.yaw_error_rad, 0.0);
    EXPECT_EQ(t.encoder_noise_rad, 0.0);
    EXPECT_EQ(t.pixel_noise_sigma_px, 0.0);
    EXPECT_EQ(t.imaging.noise_sigma, 0.0);
    EXPECT_TRUE(t.distractors.empty());
    for (double q = kPitchMinRad; q <= kPitchMaxRad; q += 0.01)
        EXPECT_EQ(t.pitch_error.errorRad(q), 0.0);

    const HeadGeometry nominal = HeadGeometry::naoNominal();
    EXPECT_EQ(t.neck_height_mm, nominal.neck_height_mm);
    EXPECT_EQ(firstDifference(t, t), "");
    for (CameraId id : {CameraId::Top, CameraId::Bottom}) {
        const CameraTruth &cam = t.camera(id);
        EXPECT_EQ(cam.intrinsics.width, 640);
        EXPECT_EQ(cam.intrinsics.height, 480);
        EXPECT_NEAR(radToDeg(cam.intrinsics.hfovRad()), 56.3, 1e-9);
        EXPECT_NEAR(radToDeg(cam.intrinsics.vfovRad()), 43.7, 1e-9);
        EXPECT_EQ(cam.distortion.model, DistortionModel::None);
        EXPECT_EQ(cam.mount.tilt_rad, nominal.mount(id).tilt_rad);
        EXPECT_EQ(cam.mount.roll_rad, 0.0);
        EXPECT_EQ(cam.mount.yaw_rad, 0.0);
        EXPECT_EQ(cam.mount.offset_mm, nominal.mount(id).offset_mm);
    }
    const HeadAngles q{0.2, -0.3};
    const HeadAngles a = t.trueAngles(q);
    EXPECT_EQ(a.yaw_rad, q.yaw_rad);
    EXPECT_EQ(a.pitch_rad, q.pitch_rad);
    EXPECT_EQ(t.trueGeometry().neck_height_mm, nominal.neck_height_mm);
}

TEST(SimTruth, NominalStandsOnTheOwnPenaltyMark)
{
    const SimTruth t = SimTruth::nominal(field());
    // The own penalty mark: the mark in the own half nearest the own goal line.
    const FieldMark *own = nullptr;
    for (const FieldMark &m : field().marks())
        if (m.centre.x() < 0.0 && (!own || m.centre.x() < own->centre.x()))
            own = &m;
    ASSERT_NE(own, nullptr) << "the spl2012 field has no mark in the own half";
    EXPECT_EQ(t.placement.x_mm, own->centre.x());
    EXPECT_EQ(t.placement.y_mm, own->centre.y());
    EXPECT_EQ(t.placement.heading_rad, 0.0);
    EXPECT_LT(t.placement.x_mm, 0.0);
    EXPECT_GT(t.placement.x_mm, -0.5 * field().lengthMm());
    EXPECT_EQ(firstDifference(SimTruth{t}, t), "");
    EXPECT_EQ(t.nominal_placement.x_mm, t.placement.x_mm);
    EXPECT_EQ(t.nominal_placement.y_mm, t.placement.y_mm);
}

TEST(SimTruth, RandomIsDeterministicPerSeed)
{
    for (std::uint64_t seed : {0ull, 1ull, 42ull, 0xdeadbeefull}) {
        EXPECT_EQ(firstDifference(SimTruth::random(seed, field()), SimTruth::random(seed, field())), "")
            << "seed " << seed;
    }
    EXPECT_NE(firstDifference(SimTruth::random(1, field()), SimTruth::random(2, field())), "");
    EXPECT_NE(firstDifference(SimTruth::random(7, field()), SimTruth::random(8, field())), "");
}

TEST(SimTruth, RandomStaysWithinTheStatedRanges)
{
    const SimTruth nominal = SimTruth::nominal(field());
    const double eps = 1e-12;
    for (std::uint64_t seed = 0; seed < 200; ++seed) {
        SCOPED_TRACE("seed " + std::to_string(seed));
        const SimTruth t = SimTruth::random(seed, field());
        EXPECT_EQ(t.field_preset, field().name());

        // Servo pitch error: bounded and nonlinear over the reachable range.
        EXPECT_LE(maxAbsPitchError(t.pitch_error), degToRad(5.0));
        double max_second_difference = 0.0;
        const double h = degToRad(2.0);
        for (double q = kPitchMinRad + h; q <= kPitchMaxRad - h; q += h) {
            const double dd = t.pitch_error.errorRad(q - h) - 2.0 * t.pitch_error.errorRad(q)
                              + t.pitch_error.errorRad(q + h);
            max_second_difference = std::max(max_second_difference, std::abs(dd));
        }
        EXPECT_GT(max_second_difference, 1e-5) << "pitch error is (nearly) linear";
        EXPECT_LE(std::abs(t.yaw_error_rad), degToRad(1.0) + eps);

        // Placement.
        EXPECT_EQ(t.nominal_placement.x_mm, nominal.placement.x_mm);
        EXPECT_EQ(t.nominal_placement.y_mm, nominal.placement.y_mm);
        EXPECT_EQ(t.nominal_placement.heading_rad, nominal.placement.heading_rad);
        const double off_mm = std::hypot(t.placement.x_mm - t.nominal_placement.x_mm,
                                         t.placement.y_mm - t.nominal_placement.y_mm);
        EXPECT_LE(off_mm, 150.0 + eps);
        EXPECT_LE(std::abs(t.placement.heading_rad - t.nominal_placement.heading_rad),
                  degToRad(5.0) + eps);

        // Kinematics.
        EXPECT_LE(std::abs(t.neck_height_mm - t.nominal_geometry.neck_height_mm), 10.0 + eps);
        EXPECT_NEAR(t.offsetPitchRad(), degToRad(38.5), degToRad(3.0) + eps);
        for (CameraId id : {CameraId::Top, CameraId::Bottom}) {
            const CameraTruth &cam = t.camera(id);
            const CameraMount &nm = t.nominal_geometry.mount(id);
            EXPECT_LE(std::abs(cam.mount.tilt_rad - nm.tilt_rad), degToRad(1.5) + eps);
            EXPECT_LE(std::abs(cam.mount.roll_rad - nm.roll_rad), degToRad(1.0) + eps);
            EXPECT_LE(std::abs(cam.mount.yaw_rad - nm.yaw_rad), degToRad(1.0) + eps);

            const Intrinsics &in = cam.intrinsics;
            const Intrinsics &n = nominal.camera(id).intrinsics;
            EXPECT_EQ(in.width, 640);
            EXPECT_EQ(in.height, 480);
            EXPECT_LE(std::abs(in.fx / n.fx - 1.0), 0.03 + eps);
            EXPECT_LE(std::abs(in.fy / n.fy - 1.0), 0.03 + eps);
            EXPECT_LE(std::abs(in.u0 - n.u0), 8.0 + eps);
            EXPECT_LE(std::abs(in.v0 - n.v0), 8.0 + eps);

            const Distortion &d = cam.distortion;
            EXPECT_EQ(d.model, DistortionModel::PerAxisRadial);
            for (double k1 : {d.k_u[0], d.k_v[0]}) {
                EXPECT_GE(k1, -0.20);
                EXPECT_LE(k1, -0.02);
            }
            EXPECT_LE(std::abs(d.k_v[0] - d.k_u[0]), 0.30 * std::abs(d.k_u[0]) + eps);
            for (double k2 : {d.k_u[1], d.k_v[1]}) {
                EXPECT_GE(k2, -0.05);
                EXPECT_LE(k2, 0.08);
            }
            for (double k3 : {d.k_u[2], d.k_v[2]}) {
                EXPECT_GE(k3, -0.05);
                EXPECT_LE(k3, 0.05);
            }
            EXPECT_TRUE(cam.model().monotonicOverImage());
        }

        // Imaging and noise.
        EXPECT_GE(t.imaging.noise_sigma, 1.5);
        EXPECT_LE(t.imaging.noise_sigma, 4.0);
        EXPECT_GE(t.imaging.blur_sigma_px, 0.4);
        EXPECT_LE(t.imaging.blur_sigma_px, 1.0);
        EXPECT_GE(t.imaging.lighting_gradient, 0.0);
        EXPECT_LE(t.imaging.lighting_gradient, 0.25);
        EXPECT_GE(t.imaging.vignetting, 0.1);
        EXPECT_LE(t.imaging.vignetting, 0.35);
        EXPECT_GE(t.imaging.carpet_texture, 0.03);
        EXPECT_LE(t.imaging.carpet_texture, 0.08);
        EXPECT_NEAR(t.encoder_noise_rad, degToRad(0.1), 1e-15);
        EXPECT_EQ(t.pixel_noise_sigma_px, 0.5);

        // Distractors: on the field, clear of the robot.
        int robots = 0, balls = 0;
        for (const Distractor &d : t.distractors) {
            (d.kind == Distractor::Kind::Robot ? robots : balls)++;
            EXPECT_LE(std::abs(d.field_xy_mm.x()), 0.5 * field().lengthMm());
            EXPECT_LE(std::abs(d.field_xy_mm.y()), 0.5 * field().widthMm());
            EXPECT_GE(std::hypot(d.field_xy_mm.x() - t.placement.x_mm,
                                 d.field_xy_mm.y() - t.placement.y_mm),
                      400.0);
            EXPECT_GT(d.size_mm, 0.0);
        }
        EXPECT_LE(robots, 2);
        EXPECT_LE(balls, 1);
    }
}

TEST(SimTruth, TrueAnglesApplyTheProfile)
{
    const SimTruth t = SimTruth::random(5, field());
    for (double pitch = kPitchMinRad; pitch <= kPitchMaxRad; pitch += degToRad(7.0)) {
        const HeadAngles q{degToRad(10.0), pitch};
        const HeadAngles a = t.trueAngles(q);
        EXPECT_EQ(a.pitch_rad, pitch + t.pitch_error.errorRad(pitch));
        EXPECT_EQ(a.yaw_rad, q.yaw_rad + t.yaw_error_rad);
    }
    // The profile is indexed by the reading, not by the true angle, and it is not constant.
    EXPECT_NE(t.trueAngles({0.0, kPitchMinRad}).pitch_rad - kPitchMinRad,
              t.trueAngles({0.0, kPitchMaxRad}).pitch_rad - kPitchMaxRad);
}

TEST(SimTruth, TrueGeometryAndView)
{
    const SimTruth t = SimTruth::random(11, field());
    const HeadGeometry g = t.trueGeometry();
    EXPECT_EQ(g.neck_height_mm, t.neck_height_mm);
    EXPECT_EQ(g.top.tilt_rad, t.top.mount.tilt_rad);
    EXPECT_EQ(g.bottom.roll_rad, t.bottom.mount.roll_rad);
    EXPECT_EQ(g.bottom.offset_mm, t.bottom.mount.offset_mm);

    const HeadAngles q{degToRad(-12.0), degToRad(15.0)};
    for (CameraId id : {CameraId::Top, CameraId::Bottom}) {
        const CameraView v = t.trueView(id, q);
        const Eigen::Isometry3d expected = robotFromCamera(g, id, t.trueAngles(q));
        EXPECT_TRUE(v.robotFromCamera().isApprox(expected, 1e-12));
        EXPECT_EQ(v.model().intrinsics().fx, t.camera(id).intrinsics.fx);
        EXPECT_EQ(v.model().distortion().k_u, t.camera(id).distortion.k_u);
        // The true pose differs from what the nominal kinematics would claim.
        const Eigen::Isometry3d claimed = robotFromCamera(t.nominal_geometry, id, q);
        EXPECT_FALSE(v.robotFromCamera().isApprox(claimed, 1e-6));
    }
}

TEST(SimTruth, LensAngleErrorIsTheRayTurnOfAWrongLens)
{
    const SimTruth t = SimTruth::random(12, field());
    for (CameraId id : {CameraId::Top, CameraId::Bottom}) {
        const CameraTruth &c = t.camera(id);
        const Eigen::Vector2d centre(0.5 * c.intrinsics.width, 0.5 * c.intrinsics.height);
        // The true lens itself: no error anywhere.
        for (const Eigen::Vector2d &px : {centre, Eigen::Vector2d(40.0, 30.0), Eigen::Vector2d(600.0, 450.0)})
            EXPECT_NEAR(t.lensAngleErrorRad(id, c.model(), px).norm(), 0.0, 1e-12);
        // A principal point 2 px low and 1 px right: every ray near the centre is read about
        // 2 / fy above and 1 / fx left of where it is.
        Intrinsics shifted = c.intrinsics;
        shifted.v0 += 2.0;
        shifted.u0 += 1.0;
        const Eigen::Vector2d e = t.lensAngleErrorRad(id, CameraModel(shifted, c.distortion), centre);
        EXPECT_NEAR(e.y(), -2.0 / c.intrinsics.fy, 0.05 * 2.0 / c.intrinsics.fy);
        EXPECT_NEAR(e.x(), -1.0 / c.intrinsics.fx, 0.05 * 1.0 / c.intrinsics.fx);
        // A longer fy reads rows below the centre as nearer the axis.
        Intrinsics longer = c.intrinsics;
        longer.fy *= 1.01;
        const Eigen::Vector2d low(c.intrinsics.u0, c.intrinsics.v0 + 150.0);
        EXPECT_LT(t.lensAngleErrorRad(id, CameraModel(longer, c.distortion), low).y(), -0.5 * 0.01 * 150.0 / c.intrinsics.fy);
    }
}

TEST(SimTruth, OffsetYawIsTheMountsTurnOfTheBearingAtTheLoopsPose)
{
    SimTruth t = SimTruth::nominal(field());
    const HeadAngles bottom{0.0, degToRad(-28.0)}, top{0.0, degToRad(11.0)};
    // Nominal mounts: both cameras look where the nominal chain says.
    EXPECT_NEAR(t.offsetYawRad(bottom, top), 0.0, 1e-12);
    // The bottom camera yawed 1 deg in its mount: about the head's vertical, so with the head
    // pitched its optical axis's bearing turns by cos(tilt) / cos(tilt + pitch) of it, not by 1.
    const double yaw = degToRad(1.0);
    t.bottom.mount.yaw_rad += yaw;
    const double tilt = t.bottom.mount.tilt_rad;
    const double factor = std::cos(tilt) / std::cos(tilt + bottom.pitch_rad);
    EXPECT_NEAR(t.offsetYawRad(bottom, top), factor * yaw, 0.01 * yaw);
    EXPECT_LT(factor, 0.85); // far from the mounts' yaw difference at this pose
    // The top camera yawed the same: the top camera, tilted little, turns by nearly all of it.
    t.top.mount.yaw_rad += yaw;
    const double top_factor = std::cos(t.top.mount.tilt_rad) / std::cos(t.top.mount.tilt_rad + top.pitch_rad);
    EXPECT_NEAR(t.offsetYawRad(bottom, top), (factor - top_factor) * yaw, 0.01 * yaw);
    // A servo yaw error turns both cameras alike and cancels.
    t.yaw_error_rad = degToRad(0.8);
    EXPECT_NEAR(t.offsetYawRad(bottom, top), (factor - top_factor) * yaw, 0.01 * yaw);
}

TEST(TruthFile, RoundTripIsExact)
{
    TempDir dir;
    const std::string path = dir.file("truth.xml");
    std::vector<SimTruth> truths = {SimTruth::nominal(field())};
    for (std::uint64_t seed : {0ull, 3ull, 17ull, 123456789ull, 0xffffffffffffffffull})
        truths.push_back(SimTruth::random(seed, field()));
    // Awkward values: negative zero, subnormal, a long polynomial with a zero term.
    SimTruth odd = SimTruth::random(99, field());
    odd.yaw_error_rad = -0.0;
    odd.encoder_noise_rad = 4.9406564584124654e-324;
    odd.pitch_error.poly_rad = {1e-300, 0.0, -1.0 / 3.0, 2.0 / 7.0, 0.1};
    odd.robot_id = "robot <\"&'> 7";
    odd.top.distortion = Distortion::brown(-0.1, 0.01, 0.001);
    truths.push_back(odd);

    for (const SimTruth &t : truths) {
        SCOPED_TRACE(t.robot_id);
        ASSERT_TRUE(writeTruth(path, t).ok());
        const Result<SimTruth> back = readTruth(path);
        ASSERT_TRUE(back.ok()) << back.message();
        EXPECT_EQ(firstDifference(*back, t), "");
        // Writing what was read gives the same bytes.
        const std::string first = readText(path);
        ASSERT_TRUE(writeTruth(path, *back).ok());
        EXPECT_EQ(readText(path), first);
    }
}

TEST(TruthFile, WriteReplacesAtomicallyAndLeavesNoTemporaries)
{
    TempDir dir;
    const std::string path = dir.file("truth.xml");
    writeText(path, "old contents");
    ASSERT_TRUE(writeTruth(path, SimTruth::random(1, field())).ok());
    EXPECT_TRUE(readTruth(path).ok());
    int files = 0;
    for (const auto &entry : fs::directory_iterator(dir.path())) {
        (void)entry;
        ++files;
    }
    EXPECT_EQ(files, 1);

    const Status s = writeTruth(dir.file("no/such/dir/truth.xml"), SimTruth::nominal(field()));
    EXPECT_FALSE(s.ok());
    EXPECT_NE(s.message().find("no/such/dir/truth.xml"), std::string::npos) << s.message();
}

TEST(TruthFile, RefusesNonFiniteValuesOnWrite)
{
    TempDir dir;
    SimTruth t = SimTruth::nominal(field());
    t.neck_height_mm = std::nan("");
    const Status s = writeTruth(dir.file("truth.xml"), t);
    EXPECT_FALSE(s.ok());
    EXPECT_NE(s.message().find("height_mm"), std::string::npos) << s.message();
    EXPECT_FALSE(fs::exists(dir.file("truth.xml")));
}

// Writes a valid file, edits it, and expects readTruth to fail naming file, line and the fault.
class MalformedTruth : public ::testing::Test
{
protected:
    void SetUp() override
    {
        m_path = m_dir.file("truth.xml");
        ASSERT_TRUE(writeTruth(m_path, SimTruth::random(4, field())).ok());
        m_text = readText(m_path);
    }

    // Replaces the first `from` with `to`, returns the 1-based line where it was.
    int edit(const std::string &from, const std::string &to)
    {
        const auto pos = m_text.find(from);
        EXPECT_NE(pos, std::string::npos) << from;
        const int line = lineOf(m_text, from);
        m_text.replace(pos, from.size(), to);
        writeText(m_path, m_text);
        return line;
    }

    std::string failure()
    {
        const Result<SimTruth> r = readTruth(m_path);
        EXPECT_FALSE(r.ok());
        return r.ok() ? std::string() : r.message();
    }

    TempDir m_dir;
    std::string m_path;
    std::string m_text;
};

TEST_F(MalformedTruth, MissingAttribute)
{
    // Find the top camera's line and drop fx_px from it.
    const auto cam = m_text.find("<camera name=\"top\"");
    ASSERT_NE(cam, std::string::npos);
    const auto fx = m_text.find(" fx_px=\"", cam);
    const auto end = m_text.find('"', fx + 8);
    const std::string attr = m_text.substr(fx, end + 1 - fx);
    const int line = edit(attr, "");
    const std::string msg = failure();
    EXPECT_NE(msg.find(m_path + ":" + std::to_string(line) + ":"), std::string::npos) << msg;
    EXPECT_NE(msg.find("<camera name='top'> is missing attribute 'fx_px'"), std::string::npos) << msg;
}

TEST_F(MalformedTruth, BadNumber)
{
    const auto pos = m_text.find("height_mm=\"", m_text.find("<neck"));
    const auto end = m_text.find('"', pos + 11);
    const int line = edit(m_text.substr(pos, end + 1 - pos), "height_mm=\"abc\"");
    const std::string msg = failure();
    EXPECT_NE(msg.find(m_path + ":" + std::to_string(line) + ":"), std::string::npos) << msg;
    EXPECT_NE(msg.find("'height_mm'"), std::string::npos) << msg;
    EXPECT_NE(msg.find("abc"), std::string::npos) << msg;
}

TEST_F(MalformedTruth, TrailingGarbageInNumber)
{
    const auto pos = m_text.find("x_mm=\"");
    const auto end = m_text.find('"', pos + 6);
    const int line = edit(m_text.substr(pos, end + 1 - pos), "x_mm=\"12.5mm\"");
    const std::string msg = failure();
    EXPECT_NE(msg.find(m_path + ":" + std::to_string(line) + ":"), std::string::npos) << msg;
}

TEST_F(MalformedTruth, WrongRoot)
{
    const int line = lineOf(m_text, "<hm-truth");
    edit("<hm-truth", "<hm-config");
    edit("</hm-truth>", "</hm-config>");
    const std::string msg = failure();
    EXPECT_NE(msg.find(m_path + ":" + std::to_string(line) + ":"), std::string::npos) << msg;
    EXPECT_NE(msg.find("hm-config"), std::string::npos) << msg;
}

TEST_F(MalformedTruth, NewerVersionIsRefused)
{
    const int line = edit("version=\"1\"", "version=\"99\"");
    const std::string msg = failure();
    EXPECT_NE(msg.find(m_path + ":" + std::to_string(line) + ":"), std::string::npos) << msg;
    EXPECT_NE(msg.find("99"), std::string::npos) << msg;
    EXPECT_NE(msg.find("newer"), std::string::npos) << msg;
}

TEST_F(MalformedTruth, UnknownDistortionModel)
{
    const int line = edit("model=\"per-axis-radial\"", "model=\"fisheye\"");
    const std::string msg = failure();
    EXPECT_NE(msg.find(m_path + ":" + std::to_string(line) + ":"), std::string::npos) << msg;
    EXPECT_NE(msg.find("fisheye"), std::string::npos) << msg;
}

TEST_F(MalformedTruth, UnknownAttribute)
{
    const int line = edit("<neck ", "<neck colour=\"blue\" ");
    const std::string msg = failure();
    EXPECT_NE(msg.find(m_path + ":" + std::to_string(line) + ":"), std::string::npos) << msg;
    EXPECT_NE(msg.find("colour"), std::string::npos) << msg;
}

TEST_F(MalformedTruth, MissingCamera)
{
    const auto start = m_text.find("<camera name=\"bottom\"");
    const auto end = m_text.find("</camera>", start);
    ASSERT_NE(end, std::string::npos);
    edit(m_text.substr(start, end + 9 - start), "");
    const std::string msg = failure();
    EXPECT_NE(msg.find(m_path + ":"), std::string::npos) << msg;
    EXPECT_NE(msg.find("bottom"), std::string::npos) << msg;
}

TEST_F(MalformedTruth, BrokenXml)
{
    const int line = edit("<imaging ", "<imaging <");
    const std::string msg = failure();
    EXPECT_NE(msg.find(m_path + ":" + std::to_string(line) + ":"), std::string::npos) << msg;
}

TEST(TruthFile, MissingFile)
{
    const Result<SimTruth> r = readTruth("/nonexistent/dir/truth.xml");
    ASSERT_FALSE(r.ok());
    EXPECT_NE(r.message().find("/nonexistent/dir/truth.xml"), std::string::npos) << r.message();
}

TEST(TruthFile, ShippedExampleReads)
{
    const std::string path = resourceDir() + "/truth-example.xml";
    const Result<SimTruth> r = readTruth(path);
    ASSERT_TRUE(r.ok()) << r.message();
    EXPECT_EQ(r->field_preset, "spl2012");
    EXPECT_NE(r->pitch_error.errorRad(0.0), 0.0);
    EXPECT_TRUE(r->top.model().monotonicOverImage());
    EXPECT_TRUE(r->bottom.model().monotonicOverImage());
}

} // namespace
} // namespace hm
