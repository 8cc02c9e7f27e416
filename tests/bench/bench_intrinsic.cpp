// Intrinsic adjust: distortion-field error of our L-corner fit against OpenCV's chessboard
// calibration of the same simulated camera, per random robot, plus the speed of the pieces.
// With HM_DOC_IMAGES=DIR it also draws the pictures of docs/intrinsic.md into DIR.
#include "hm/core/chessboard_render.h"
#include "hm/core/corner_detector.h"
#include "hm/core/intrinsic_plot.h"
#include "hm/core/radial_fit.h"
#include "hm/core/radial_sweep.h"
#include "hm/core/renderer.h"
#include "hm/core/simulation.h"

#include <benchmark/benchmark.h>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>

namespace {

struct Case {
    hm::FieldModel field;
    hm::SimTruth truth;
    std::vector<hm::HeadAngles> commands;
    hm::Junction corner;
};

// put_down: where the team puts the robot down for the sweep (nullptr: the truth's own spot).
std::optional<Case> makeCase(std::uint64_t seed, hm::CameraId camera,
                             const hm::Placement *put_down = nullptr)
{
    setenv("HMANAGER_RESOURCES", HM_SOURCE_RESOURCE_DIR, 0);
    auto field = hm::FieldModel::preset("spl2012");
    if (!field)
        return std::nullopt;
    hm::SimTruth robot = hm::SimTruth::random(seed, *field);
    if (put_down)
        robot = robot.putDownAt(*put_down);
    Case c{*field, *hm::truthForPlan(hm::Plan::RadialSweep, robot), {}, {}};
    auto shots = hm::planShots(hm::Plan::RadialSweep, c.truth);
    if (!shots)
        return std::nullopt;
    for (const auto &s : *shots)
        if (s.camera == camera)
            c.commands.push_back(s.command);
    const hm::CameraView first(hm::CameraModel(hm::naoV6NominalIntrinsics()),
                               hm::robotFromCamera(c.truth.nominal_geometry, camera, c.commands.front()));
    auto t = hm::sweepTarget(c.field, first, c.truth.nominal_placement);
    if (!t)
        return std::nullopt;
    c.corner = *t;
    return c;
}

// Arguments: the robot's seed, the camera (0 bottom, 1 top) and the radial sweeps (1, or 2: the
// same robot put down again in front of the field corner beside its own goal, as
// `simulate --placement=-2140,770,0` does, and both sweeps fitted together). HM_DRAW=N adds N to
// the seeds of the observations' noise and of OpenCV's chessboard views, for the tail over noise
// draws (docs/intrinsic.md).
void BM_FieldErrorOursVsOpenCv(benchmark::State &state)
{
    const auto seed = std::uint64_t(state.range(0));
    const hm::CameraId camera = state.range(1) == 1 ? hm::CameraId::Top : hm::CameraId::Bottom;
    const hm::Placement second_spot{-2140.0, 770.0, 0.0};
    auto c = makeCase(seed, camera);
    auto c2 = state.range(2) == 2 ? makeCase(seed, camera, &second_spot) : std::nullopt;
    if (!c || (state.range(2) == 2 && !c2)) {
        state.SkipWithError("no case");
        return;
    }
    const hm::CameraModel truth = c->truth.camera(camera).model();
    hm::FieldError ours;
    hm::FieldErrorOpenCv theirs;
    hm::RadialFit fit;
    const char *draw = std::getenv("HM_DRAW");
    const std::uint64_t noise_seed = seed + (draw ? std::strtoull(draw, nullptr, 10) : 0);
    // OpenCV's chessboard poses and their noise are drawn anew with ours: its result varies too
    // (robot 6's top camera 0.13-0.24 px over four draws), and one lucky draw of the peer's is no
    // fair bar for every draw of ours.
    const std::uint64_t cv_seed = noise_seed;
    for (auto _ : state) {
        auto obs = hm::simulateRadialObservations(c->truth, c->field, camera, c->corner,
                                                  c->commands, 0.5, noise_seed);
        if (c2) {
            auto more = hm::simulateRadialObservations(c2->truth, c2->field, camera, c2->corner,
                                                       c2->commands, 0.5, noise_seed + 777);
            for (hm::RadialObservation &o : more)
                o.sweep = 1;
            obs.insert(obs.end(), more.begin(), more.end());
        }
        hm::RadialFitOptions o;
        o.camera = camera;
        o.initial = hm::naoV6NominalIntrinsics();
        auto f = hm::fitRadialDistortion(obs, o);
        if (!f) {
            state.SkipWithError(f.message().c_str());
            return;
        }
        fit = *f;
        ours = hm::distortionFieldError(f->cameraModel(), truth);
        const hm::ChessboardSpec spec;
        const auto views = hm::renderChessboardViews(truth, hm::chessboardPoses(truth, spec, 15, cv_seed),
                                                     spec, c->truth.imaging.blur_sigma_px,
                                                     c->truth.imaging.noise_sigma, cv_seed);
        auto cv = hm::calibrateWithOpenCv(views, spec, cv::Size(640, 480));
        if (!cv) {
            state.SkipWithError(cv.message().c_str());
            return;
        }
        theirs = hm::openCvFieldError(*cv, truth);
    }
    state.counters["ours_rms_px"] = ours.rms_px;
    state.counters["ours_max_px"] = ours.max_px;
    state.counters["opencv_rms_px"] = theirs.rms_px;
    state.counters["opencv_max_px"] = theirs.max_px;
    // The pinhole's errors and how many views the sweep gave: a field error that is a ramp
    // across the image is the pinhole's (fx, fy) error, not the distortion terms'.
    const hm::Intrinsics &t_in = truth.intrinsics();
    state.counters["fx_error_px"] = fit.intrinsics.fx - t_in.fx;
    state.counters["fy_error_px"] = fit.intrinsics.fy - t_in.fy;
    state.counters["u0_error_px"] = fit.intrinsics.u0 - t_in.u0;
    state.counters["v0_error_px"] = fit.intrinsics.v0 - t_in.v0;
    state.counters["views"] = fit.views;
    state.counters["shots"] = double(c->commands.size() + (c2 ? c2->commands.size() : 0));
    state.counters["uncalibrated_rms_px"] =
        hm::distortionFieldError(hm::CameraModel(hm::naoV6NominalIntrinsics()), truth).rms_px;
    if (const char *dir = std::getenv("HM_DOC_IMAGES"); dir && seed == 3 && camera == hm::CameraId::Bottom && !c2) {
        cv::imwrite(std::string(dir) + "/intrinsic-field-truth.png",
                    hm::plotDistortionField(truth, "true distortion, simulated robot 3, bottom camera"));
        cv::imwrite(std::string(dir) + "/intrinsic-field-fit.png",
                    hm::plotDistortionField(fit.cameraModel(), "fitted (per-axis, L-corner sweep, 0.5 px noise)"));
        cv::imwrite(std::string(dir) + "/intrinsic-residuals.png", hm::plotRadialResiduals(fit));
    }
}
BENCHMARK(BM_FieldErrorOursVsOpenCv)
    ->ArgsProduct({{1, 2, 3, 4, 5, 6, 21, 22, 23, 24, 25, 26, 27, 28}, {0, 1}, {1, 2}})
    ->Iterations(1)
    ->Unit(benchmark::kSecond);

void BM_DetectJunctions(benchmark::State &state)
{
    auto c = makeCase(3, hm::CameraId::Bottom);
    if (!c) {
        state.SkipWithError("no case");
        return;
    }
    const hm::Renderer renderer(c->field);
    const auto frame = renderer.render(c->truth, hm::CameraId::Bottom, c->commands[10], 1);
    for (auto _ : state)
        benchmark::DoNotOptimize(hm::detectJunctions(frame.bgr).size());
}
BENCHMARK(BM_DetectJunctions)->Unit(benchmark::kMillisecond);

} // namespace

BENCHMARK_MAIN();
