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
        EXPECT_EQ(a.std_error_basis, "view-jackknife");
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
    // 1 (12 pairs: 0.6-1.4 at 95 %), all under ~3. Measured: RMS 0.88-0.99, max 2.44; with the
    // textbook errors RMS 1.12-1.80, max 4.15 (fy).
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
    // Measured over the 24 fits: RMS 0.89-0.98, max 2.34; textbook errors RMS 1.15-1.76, max 3.60.
    const ZStats &z = twelveRobots();
    for (std::size_t i = 0; i < 4; ++i) {
        EXPECT_LT(rmsOf(z.truth, i), 1.5) << kNames[i];
        EXPECT_LT(maxOf(z.truth, i), 3.5) << kNames[i];
    }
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
