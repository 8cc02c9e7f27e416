// Intrinsic adjust: distortion-field error of our L-corner fit against OpenCV's chessboard
// calibration of the same simulated camera, per random robot, plus the speed of the pieces.
// With HM_DOC_IMAGES=DIR it also draws the pictures of docs/intrinsic.md into DIR.
#include "hm/core/chessboard_render.h"
#include "hm/core/corner_detector.h"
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

std::optional<Case> makeCase(std::uint64_t seed, hm::CameraId camera)
{
    setenv("HMANAGER_RESOURCES", HM_SOURCE_RESOURCE_DIR, 0);
    auto field = hm::FieldModel::preset("spl2012");
    if (!field)
        return std::nullopt;
    Case c{*field, *hm::truthForPlan(hm::Plan::RadialSweep, hm::SimTruth::random(seed, *field)), {}, {}};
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

// Fig. 5 style: the distortion field over the image as arrows (scaled) with magnitude contours.
void drawField(const hm::CameraModel &cam, const std::string &path, const std::string &title)
{
    const hm::Intrinsics &in = cam.intrinsics();
    cv::Mat img(in.height, in.width, CV_8UC3, cv::Scalar(255, 255, 255));
    constexpr double kScale = 4.0;
    for (int v = 0; v < in.height; v += 4)
        for (int u = 0; u < in.width; u += 4) {
            auto d = hm::distortionField(cam, {double(u), double(v)});
            if (!d)
                continue;
            const int level = int(d->norm());
            const cv::Scalar c = level % 2 ? cv::Scalar(235, 225, 210) : cv::Scalar(255, 255, 255);
            cv::rectangle(img, cv::Rect(u, v, 4, 4), c, cv::FILLED);
        }
    for (int v = 16; v < in.height; v += 32)
        for (int u = 16; u < in.width; u += 32) {
            auto d = hm::distortionField(cam, {double(u), double(v)});
            if (!d)
                continue;
            cv::arrowedLine(img, cv::Point(u, v),
                            cv::Point(int(u + kScale * d->x()), int(v + kScale * d->y())),
                            cv::Scalar(160, 40, 0), 1, cv::LINE_AA, 0, 0.3);
        }
    cv::putText(img, title, {8, 20}, cv::FONT_HERSHEY_SIMPLEX, 0.5, {0, 0, 0}, 1, cv::LINE_AA);
    cv::putText(img, "arrows: distorted - ideal x4; bands: 1 px steps", {8, in.height - 10},
                cv::FONT_HERSHEY_SIMPLEX, 0.45, {0, 0, 0}, 1, cv::LINE_AA);
    cv::imwrite(path, img);
}

// Residuals by radius: per view, corner residual components and arm RMS against the radius.
void drawResiduals(const hm::RadialFit &fit, const std::string &path)
{
    const int W = 640, H = 360, L = 50, B = 40;
    cv::Mat img(H, W, CV_8UC3, cv::Scalar(255, 255, 255));
    const double rmax = 0.75, ymax = 2.0;
    auto X = [&](double r) { return int(L + (W - L - 10) * r / rmax); };
    auto Y = [&](double e) { return int((H - B) / 2 - (H - B) / 2.0 * e / ymax); };
    cv::line(img, {L, Y(0)}, {W - 10, Y(0)}, {120, 120, 120});
    cv::line(img, {L, 0}, {L, H - B}, {0, 0, 0});
    for (double e : {-2.0, -1.0, 1.0, 2.0}) {
        cv::line(img, {L - 4, Y(e)}, {L, Y(e)}, {0, 0, 0});
        cv::putText(img, std::to_string(int(e)), {L - 28, Y(e) + 4}, cv::FONT_HERSHEY_SIMPLEX, 0.4, {0, 0, 0});
    }
    for (double r = 0.0; r <= rmax + 1e-9; r += 0.25)
        cv::putText(img, cv::format("%.2f", r), {X(r) - 12, H - B + 16}, cv::FONT_HERSHEY_SIMPLEX, 0.4, {0, 0, 0});
    for (const auto &res : fit.residuals) {
        cv::circle(img, {X(res.radius), Y(res.residual_px.x())}, 3, {200, 60, 0}, cv::FILLED, cv::LINE_AA);
        cv::circle(img, {X(res.radius), Y(res.residual_px.y())}, 3, {0, 120, 0}, cv::FILLED, cv::LINE_AA);
        cv::drawMarker(img, {X(res.radius), Y(res.arm_rms_px)}, {0, 0, 200}, cv::MARKER_TILTED_CROSS, 6);
    }
    cv::putText(img, "normalised radius of the corner", {W / 2 - 120, H - 6}, cv::FONT_HERSHEY_SIMPLEX, 0.45, {0, 0, 0});
    cv::putText(img, "residual px: corner u (blue), v (green); arm RMS (red x)", {L + 10, 16},
                cv::FONT_HERSHEY_SIMPLEX, 0.45, {0, 0, 0}, 1, cv::LINE_AA);
    cv::imwrite(path, img);
}

void BM_FieldErrorOursVsOpenCv(benchmark::State &state)
{
    const auto seed = std::uint64_t(state.range(0));
    auto c = makeCase(seed, hm::CameraId::Bottom);
    if (!c) {
        state.SkipWithError("no case");
        return;
    }
    const hm::CameraModel truth = c->truth.bottom.model();
    hm::FieldError ours;
    hm::FieldErrorOpenCv theirs;
    hm::RadialFit fit;
    for (auto _ : state) {
        const auto obs = hm::simulateRadialObservations(c->truth, c->field, hm::CameraId::Bottom,
                                                        c->corner, c->commands, 0.5, seed);
        hm::RadialFitOptions o;
        o.initial = hm::naoV6NominalIntrinsics();
        auto f = hm::fitRadialDistortion(obs, o);
        if (!f) {
            state.SkipWithError(f.message().c_str());
            return;
        }
        fit = *f;
        ours = hm::distortionFieldError(f->cameraModel(), truth);
        const hm::ChessboardSpec spec;
        const auto views = hm::renderChessboardViews(truth, hm::chessboardPoses(truth, spec, 15, seed),
                                                     spec, c->truth.imaging.blur_sigma_px,
                                                     c->truth.imaging.noise_sigma, seed);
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
    state.counters["uncalibrated_rms_px"] =
        hm::distortionFieldError(hm::CameraModel(hm::naoV6NominalIntrinsics()), truth).rms_px;
    if (const char *dir = std::getenv("HM_DOC_IMAGES"); dir && seed == 3) {
        drawField(truth, std::string(dir) + "/intrinsic-field-truth.png",
                  "true distortion, simulated robot 3, bottom camera");
        drawField(fit.cameraModel(), std::string(dir) + "/intrinsic-field-fit.png",
                  "fitted (per-axis, L-corner sweep, 0.5 px noise)");
        drawResiduals(fit, std::string(dir) + "/intrinsic-residuals.png");
    }
}
BENCHMARK(BM_FieldErrorOursVsOpenCv)->DenseRange(1, 6)->DenseRange(21, 28)->Iterations(1)->Unit(benchmark::kSecond);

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
