// Issue 4: "every estimate with a standard error" -- and the standard errors must be honest.
// Two noise draws of the same simulated robot's sweep differ by what the reported errors say,
// and the fitted pinhole lies within a few reported errors of the truth across robots.
#include "radial_sweep_fixture.h"

#include "hm/core/radial_fit.h"
#include "hm/core/radial_sweep.h"
#include "hm/core/simulation.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdlib>
#include <iomanip>
#include <iostream>
#include <random>
#include <vector>

namespace hm {
namespace {

using hmtest::radialSweep;
using hmtest::spl2012;
using hmtest::Sweep;

std::array<double, 4> pinhole(const Intrinsics &in) { return {in.fx, in.fy, in.u0, in.v0}; }

const char *kNames[4] = {"fx", "fy", "u0", "v0"};

// Per parameter (fx, fy, u0, v0): z of each fit against the truth, and of each pair of draws
// against each other, Delta / sqrt(sd_a^2 + sd_b^2), for the reported and the textbook errors.
struct ZStats {
    std::vector<std::array<double, 4>> truth, truth_iid, pair, pair_iid;
};

double rmsOf(const std::vector<std::array<double, 4>> &z, std::size_t i)
{
    double s = 0.0;
    for (const auto &a : z)
        s += a[i] * a[i];
    return z.empty() ? 0.0 : std::sqrt(s / double(z.size()));
}

double maxOf(const std::vector<std::array<double, 4>> &z, std::size_t i)
{
    double m = 0.0;
    for (const auto &a : z)
        m = std::max(m, std::abs(a[i]));
    return m;
}

// A detector's error is not independent from point to point along a traced line: blur,
// sampling phase and the edge model move a stretch of the trace together. Each arm of each
// view is displaced across itself by one draw of arm_offset_px on top of the points' own noise.
std::vector<RadialObservation> observe(const Sweep &s, const FieldModel &field, std::uint64_t seed,
                                       double arm_offset_px)
{
    auto obs = simulateRadialObservations(s.truth, field, CameraId::Bottom, s.corner, s.commands,
                                          0.5, seed);
    std::mt19937_64 rng(seed ^ 0x9e3779b97f4a7c15ull);
    std::normal_distribution<double> noise(0.0, arm_offset_px);
    for (RadialObservation &o : obs)
        for (auto &arm : o.arm_px) {
            if (arm.size() < 2)
                continue;
            const Eigen::Vector2d d = (arm.back() - arm.front()).normalized();
            const Eigen::Vector2d shift = noise(rng) * Eigen::Vector2d(-d.y(), d.x());
            for (Eigen::Vector2d &p : arm)
                p += shift;
        }
    return obs;
}

RadialFit fitObservations(const std::vector<RadialObservation> &obs)
{
    RadialFitOptions o;
    o.camera = CameraId::Bottom;
    o.initial = naoV6NominalIntrinsics();
    auto fit = fitRadialDistortion(obs, o);
    EXPECT_TRUE(fit.ok()) << fit.message();
    return fit.ok() ? *fit : RadialFit{};
}

ZStats measure(const FieldModel &field, int robots, double arm_offset_px)
{
    ZStats z;
    for (int seed = 1; seed <= robots; ++seed) {
        const Sweep s = radialSweep(std::uint64_t(seed), field, CameraId::Bottom);
        const auto truth = pinhole(s.truth.bottom.intrinsics);
        const RadialFit a = fitObservations(observe(s, field, std::uint64_t(seed), arm_offset_px));
        const RadialFit b = fitObservations(observe(s, field, std::uint64_t(seed + 1000), arm_offset_px));
        EXPECT_EQ(a.std_error_basis, "view-and-region-jackknife");
        const auto pa = pinhole(a.intrinsics), pb = pinhole(b.intrinsics);
        std::array<double, 4> ta{}, tb{}, ia{}, ib{}, d{}, di{};
        for (std::size_t i = 0; i < 4; ++i) {
            ta[i] = (pa[i] - truth[i]) / a.intrinsics_std[i];
            tb[i] = (pb[i] - truth[i]) / b.intrinsics_std[i];
            ia[i] = (pa[i] - truth[i]) / a.intrinsics_std_iid[i];
            ib[i] = (pb[i] - truth[i]) / b.intrinsics_std_iid[i];
            d[i] = (pa[i] - pb[i]) / std::hypot(a.intrinsics_std[i], b.intrinsics_std[i]);
            di[i] = (pa[i] - pb[i]) / std::hypot(a.intrinsics_std_iid[i], b.intrinsics_std_iid[i]);
        }
        z.truth.push_back(ta);
        z.truth.push_back(tb);
        z.truth_iid.push_back(ia);
        z.truth_iid.push_back(ib);
        z.pair.push_back(d);
        z.pair_iid.push_back(di);
    }
    std::cout << std::fixed << std::setprecision(2);
    for (std::size_t i = 0; i < 4; ++i)
        std::cout << kNames[i] << ": z against the truth RMS " << rmsOf(z.truth, i) << " max "
                  << maxOf(z.truth, i) << " (textbook errors: " << rmsOf(z.truth_iid, i) << ", "
                  << maxOf(z.truth_iid, i) << "); between draws RMS " << rmsOf(z.pair, i) << " max "
                  << maxOf(z.pair, i) << " (textbook: " << rmsOf(z.pair_iid, i) << ", "
                  << maxOf(z.pair_iid, i) << ")\n";
    return z;
}

// 12 robots, two draws each of pixel noise (0.5 px), encoder noise (0.1 deg) and a shift of each
// traced arm across itself (0.3 px); shared by the two tests below (about 6 s).
const ZStats &twelveRobots()
{
    static const ZStats z = measure(spl2012(), 12, 0.3);
    return z;
}

TEST(LensUncertainty, TwoNoiseDrawsOfOneRobotDifferByWhatTheReportedErrorsSay)
{
    // |Delta| / sqrt(sd_a^2 + sd_b^2) per parameter. With honest errors it is N(0, 1): RMS about
    // 1 (12 pairs: 0.6-1.4 at 95 %), all under ~3. Measured: RMS 0.63-0.78, max 1.89 (0.88-0.99,
    // max 2.44, with the view jackknife alone: the region jackknife errs large where nothing is
    // shared); with the textbook errors RMS 1.12-1.80, max 4.15 (fy).
    const ZStats &z = twelveRobots();
    for (std::size_t i = 0; i < 4; ++i) {
        EXPECT_LT(rmsOf(z.pair, i), 1.5) << kNames[i];
        EXPECT_LT(maxOf(z.pair, i), 3.0) << kNames[i];
        // The textbook errors count every arm point as an independent draw: far too small here.
        EXPECT_GT(rmsOf(z.pair_iid, i), rmsOf(z.pair, i)) << kNames[i];
    }
}

TEST(LensUncertainty, TheFittedPinholeLiesWithinTheReportedErrorsOfTheTruth)
{
    // The same fits against the truth: the errors also carry what the robot's pose terms and the
    // lens priors trade against the pinhole (fy against the servo's pitch scale above all).
    // Measured over the 24 fits: RMS 0.70-0.73, max 1.71; textbook errors RMS 1.15-1.76, max 3.60.
    const ZStats &z = twelveRobots();
    for (std::size_t i = 0; i < 4; ++i) {
        EXPECT_LT(rmsOf(z.truth, i), 1.5) << kNames[i];
        EXPECT_LT(maxOf(z.truth, i), 3.5) << kNames[i];
    }
}

// A detector's error that depends on where in the image the corner is drawn (blur, vignetting,
// the angle the lines meet at): a smooth field over the image, the same for every view whose
// corner lands near the same place, averaging out over the whole image. Each view's corner, arm
// points and landmarks are moved by it; its phases are drawn per robot.
std::vector<RadialObservation> observeWithPlaceBias(const Sweep &s, const FieldModel &field,
                                                    std::uint64_t seed, double amplitude_px)
{
    auto obs = simulateRadialObservations(s.truth, field, CameraId::Bottom, s.corner, s.commands,
                                          0.5, seed);
    std::mt19937_64 rng(seed ^ 0x51ed270b27d1f3a5ull);
    std::uniform_real_distribution<double> phase(0.0, 2.0 * 3.14159265358979323846);
    const double k = 2.0 * 3.14159265358979323846 / 420.0; // one wave over two thirds of the width
    const double a = phase(rng), b = phase(rng), c = phase(rng), d = phase(rng);
    auto bias = [&](const Eigen::Vector2d &p) -> Eigen::Vector2d {
        return amplitude_px * Eigen::Vector2d(std::sin(k * p.x() + a) * std::cos(k * p.y() + b),
                                              std::cos(k * p.x() + c) * std::sin(k * p.y() + d));
    };
    for (RadialObservation &o : obs) {
        const Eigen::Vector2d shift = bias(o.corner_px); // the whole junction moves together
        o.corner_px += shift;
        for (auto &arm : o.arm_px)
            for (Eigen::Vector2d &q : arm)
                q += bias(q);
        for (RadialLandmark &l : o.landmarks)
            l.px += bias(l.px);
    }
    return obs;
}

// z of a fitted pinhole against the truth, per term in its reported standard errors.
std::array<double, 4> pinholeZ(const RadialFit &f, const Intrinsics &truth)
{
    const auto p = pinhole(f.intrinsics), t = pinhole(truth);
    std::array<double, 4> z{};
    for (std::size_t i = 0; i < 4; ++i)
        z[i] = (p[i] - t[i]) / f.intrinsics_std[i];
    return z;
}

// Honest errors over robots: per term z RMS and max |z| under the limits (printed either way).
void expectHonest(const std::vector<std::array<double, 4>> &z, double rms_limit, double max_limit)
{
    for (std::size_t i = 0; i < 4; ++i) {
        std::cout << kNames[i] << ": z RMS " << rmsOf(z, i) << " max " << maxOf(z, i) << "\n";
        EXPECT_LT(rmsOf(z, i), rms_limit) << kNames[i];
        EXPECT_LT(maxOf(z, i), max_limit) << kNames[i];
    }
}

TEST(LensUncertainty, AnErrorSharedByViewsAtOnePlaceOfTheImageIsInTheReportedErrors)
{
    // Views whose corner lands near one place share the detector's error there; leaving out one
    // view at a time cannot see it, leaving out a region of the image can. 16 robots, a 0.4 px
    // bias field on top of 0.5 px noise: z of the fitted pinhole against the truth. Measured:
    // RMS 0.74-1.27, max 2.78; with the view jackknife alone RMS 1.59-2.31, max 4.93 (fy).
    const FieldModel field = spl2012();
    std::vector<std::array<double, 4>> z;
    for (int seed = 1; seed <= 16; ++seed) {
        const Sweep s = radialSweep(std::uint64_t(seed), field, CameraId::Bottom);
        const RadialFit f = fitObservations(observeWithPlaceBias(s, field, std::uint64_t(seed), 0.4));
        EXPECT_EQ(f.std_error_basis, "view-and-region-jackknife");
        z.push_back(pinholeZ(f, s.truth.bottom.intrinsics));
    }
    expectHonest(z, 1.5, 3.5);
}

TEST(LensUncertainty, TwoSweepsThatDisagreeReportErrorsThatSaySo)
{
    // Two sweeps of one robot from two spots share the lens, not what the views of each sweep
    // share with each other: the corner drawn at its own distance, angles and blur, the put-down,
    // the servo as the sweep's pose terms leave it. Rendered robots 12-18 fitted from two sweeps
    // had pinhole z against the truth up to 4.0 (top fy 3.1 px off at 0.78 px reported; RMS 1.30)
    // until the sweeps were also left out one at a time (max 2.8, RMS 0.98). Here the detector
    // errs differently for the two corners: every pixel of one sweep 0.3 % farther from the image
    // centre, of the other 0.3 % nearer, on top of 0.5 px noise; 12 robots, bottom camera. Without
    // the sweep jackknife z RMS was 1.92 (fx) and 1.64 (fy), max 3.25; with it 0.59-1.02, max 2.0.
    const FieldModel field = spl2012();
    auto scale = [](std::vector<RadialObservation> &views, double k) {
        const Eigen::Vector2d c(320.0, 240.0);
        auto at = [&](Eigen::Vector2d &x) { x = c + k * (x - c); };
        for (RadialObservation &o : views) {
            at(o.corner_px);
            for (auto &arm : o.arm_px)
                for (Eigen::Vector2d &x : arm)
                    at(x);
            for (RadialLandmark &l : o.landmarks)
                at(l.px);
        }
    };
    std::vector<std::array<double, 4>> z;
    for (int seed = 1; seed <= 12; ++seed) {
        const Sweep a = radialSweep(std::uint64_t(seed), field, CameraId::Bottom);
        const Sweep b = hmtest::secondRadialSweep(std::uint64_t(seed), field, CameraId::Bottom);
        auto obs = simulateRadialObservations(a.truth, field, CameraId::Bottom, a.corner, a.commands,
                                              0.5, std::uint64_t(seed));
        auto more = simulateRadialObservations(b.truth, field, CameraId::Bottom, b.corner, b.commands,
                                               0.5, std::uint64_t(seed) + 100);
        for (RadialObservation &o : more)
            o.sweep = 1;
        scale(obs, 1.003);
        scale(more, 0.997);
        obs.insert(obs.end(), more.begin(), more.end());
        const RadialFit f = fitObservations(obs);
        EXPECT_EQ(f.std_error_basis, "view-and-region-jackknife-and-sweep");
        z.push_back(pinholeZ(f, a.truth.bottom.intrinsics));
    }
    expectHonest(z, 1.3, 3.0);
}

TEST(LensUncertainty, DISABLED_MeasureZ)
{
    // HM_Z_SEEDS robots, HM_Z_ARM_OFFSET px of shift per arm (0: independent pixel noise only).
    const FieldModel field = spl2012();
    const char *env = std::getenv("HM_Z_SEEDS");
    const char *off = std::getenv("HM_Z_ARM_OFFSET");
    (void)measure(field, env ? std::atoi(env) : 8, off ? std::atof(off) : 0.0);
}

} // namespace
} // namespace hm
