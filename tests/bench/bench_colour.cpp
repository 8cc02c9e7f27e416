// Colour segmentation speed on a VGA YUYV frame: our table lookup beside an OpenCV baseline
// (conversion + per-class cv::inRange, combined), runs + union-find on a typical and on a noise
// frame, and the memory-traffic bound of the frame. Results: docs/benchmarks.md, "## Colour".
#include "hm/core/blobs.h"
#include "hm/core/field_model.h"
#include "hm/core/lut_seed.h"
#include "hm/core/renderer.h"
#include "hm/core/segmentation.h"
#include "hm/core/sim_truth.h"
#include "hm/core/units.h"

#include <benchmark/benchmark.h>

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include <array>
#include <cstdlib>
#include <cstring>
#include <memory>
#include <random>

namespace {

struct Fixture {
    cv::Mat yuyv;
    std::unique_ptr<hm::ColourLut> lut;
    std::string error;
};

// A rendered frame of a random robot and a table seeded from it (what a user starts from).
const Fixture &fixture()
{
    static const Fixture f = [] {
        Fixture out;
        setenv("HMANAGER_RESOURCES", HM_SOURCE_RESOURCE_DIR, 0);
        auto field = hm::FieldModel::preset("spl2012");
        auto classes = hm::ColourClasses::standard();
        if (!field || !classes) {
            out.error = field ? classes.message() : field.message();
            return out;
        }
        const hm::SimTruth truth = hm::SimTruth::random(7, *field);
        const hm::Renderer renderer(*field);
        const hm::HeadAngles head{0.0, hm::degToRad(5.0)};
        out.yuyv = renderer.render(truth, hm::CameraId::Top, head, 1).yuyv;
        hm::FrameInfo info;
        info.camera = hm::CameraId::Top;
        info.head = head;
        auto lut = hm::seedLut(*classes, {{out.yuyv, hm::nominalView(info)}});
        if (!lut) {
            out.error = lut.message();
            return out;
        }
        out.lut = std::make_unique<hm::ColourLut>(std::move(*lut));
        return out;
    }();
    return f;
}

constexpr double kFrameBytes = 640.0 * 480 * 2; // YUYV in
constexpr double kClassBytes = 640.0 * 480;     // one class byte per pixel out

void BM_ClassifyYuyvLut(benchmark::State &state)
{
    const Fixture &f = fixture();
    if (!f.lut) {
        state.SkipWithError(f.error.c_str());
        return;
    }
    cv::Mat classes;
    const auto res = state.range(0) ? hm::Resolution::Half : hm::Resolution::Full;
    for (auto _ : state) {
        hm::Status s = hm::classifyYuyv(*f.lut, f.yuyv, res, classes);
        benchmark::DoNotOptimize(classes.data);
        benchmark::ClobberMemory();
        if (!s)
            state.SkipWithError(s.message().c_str());
    }
    state.SetBytesProcessed(std::int64_t(state.iterations() * (kFrameBytes + kClassBytes)));
}
BENCHMARK(BM_ClassifyYuyvLut)->Arg(0)->Arg(1)->Unit(benchmark::kMicrosecond);

// The OpenCV way to do the same: convert YUYV to a 3-channel YUV image, then per class an
// inRange box (the class's bounding box in YUV, from the same table) and a masked setTo.
// Single-threaded, as our classification is.
void BM_ClassifyYuyvOpenCvInRange(benchmark::State &state)
{
    const Fixture &f = fixture();
    if (!f.lut) {
        state.SkipWithError(f.error.c_str());
        return;
    }
    cv::setNumThreads(1);
    const hm::ColourLut &lut = *f.lut;
    std::vector<std::pair<cv::Scalar, cv::Scalar>> boxes(std::size_t(lut.classes().size()),
                                                         {cv::Scalar(255, 255, 255), cv::Scalar(0, 0, 0)});
    std::vector<bool> used(boxes.size(), false);
    for (std::size_t i = 0; i < lut.cellCount(); ++i) {
        const hm::ClassId c = lut.cell(i);
        if (c == hm::kUnknownClass)
            continue;
        const hm::Yuv y = lut.cellCentre(i);
        auto &[lo, hi] = boxes[c];
        const double v[3] = {double(y.y), double(y.u), double(y.v)};
        for (int k = 0; k < 3; ++k) {
            lo[k] = std::min(lo[k], v[k] - 2);
            hi[k] = std::max(hi[k], v[k] + 1);
        }
        used[c] = true;
    }
    cv::Mat bgr, yuv, mask, classes(f.yuyv.size(), CV_8UC1);
    for (auto _ : state) {
        cv::cvtColor(f.yuyv, bgr, cv::COLOR_YUV2BGR_YUYV);
        cv::cvtColor(bgr, yuv, cv::COLOR_BGR2YUV);
        classes.setTo(0);
        for (std::size_t c = 1; c < boxes.size(); ++c) {
            if (!used[c])
                continue;
            cv::inRange(yuv, boxes[c].first, boxes[c].second, mask);
            classes.setTo(int(c), mask);
        }
        benchmark::DoNotOptimize(classes.data);
        benchmark::ClobberMemory();
    }
    state.SetBytesProcessed(std::int64_t(state.iterations() * (kFrameBytes + kClassBytes)));
    cv::setNumThreads(-1);
}
BENCHMARK(BM_ClassifyYuyvOpenCvInRange)->Unit(benchmark::kMicrosecond);

// The memory-traffic bound: reading the YUYV frame and writing the class image, with no work in
// between (memcpy-speed read + memset-speed write of the same bytes). No classifier of this frame
// can be faster on this machine.
void BM_MemoryTrafficBound(benchmark::State &state)
{
    const Fixture &f = fixture();
    std::vector<std::uint8_t> in(f.yuyv.data, f.yuyv.data + std::size_t(kFrameBytes));
    std::vector<std::uint8_t> out(static_cast<std::size_t>(kClassBytes));
    for (auto _ : state) {
        // Read every byte (a sum the compiler cannot drop) and write the output once.
        std::uint64_t sum = 0;
        const auto *p = reinterpret_cast<const std::uint64_t *>(in.data());
        for (std::size_t i = 0; i < in.size() / 8; ++i)
            sum += p[i];
        std::memset(out.data(), int(sum & 1), out.size());
        benchmark::DoNotOptimize(sum);
        benchmark::DoNotOptimize(out.data());
        benchmark::ClobberMemory();
    }
    state.SetBytesProcessed(std::int64_t(state.iterations() * (kFrameBytes + kClassBytes)));
}
BENCHMARK(BM_MemoryTrafficBound)->Unit(benchmark::kMicrosecond);

void BM_BlobsTypicalFrame(benchmark::State &state)
{
    const Fixture &f = fixture();
    if (!f.lut) {
        state.SkipWithError(f.error.c_str());
        return;
    }
    cv::Mat classes;
    (void)hm::classifyYuyv(*f.lut, f.yuyv, hm::Resolution::Full, classes);
    hm::BlobFinder finder;
    for (auto _ : state) {
        finder.find(classes);
        benchmark::DoNotOptimize(finder.blobs().data());
    }
    state.counters["runs"] = double(finder.runs().size());
    state.counters["blobs"] = double(finder.blobs().size());
}
BENCHMARK(BM_BlobsTypicalFrame)->Unit(benchmark::kMicrosecond);

// Worst case: every pixel an independent random class (8 classes, 1 in 8 unknown), so nearly
// every pixel is a run of its own.
void BM_BlobsNoiseFrame(benchmark::State &state)
{
    cv::Mat classes(480, 640, CV_8UC1);
    std::mt19937 rng(3);
    std::uniform_int_distribution<int> cls(0, 7);
    for (int v = 0; v < classes.rows; ++v)
        for (int u = 0; u < classes.cols; ++u)
            classes.at<std::uint8_t>(v, u) = std::uint8_t(cls(rng));
    hm::BlobFinder finder;
    for (auto _ : state) {
        finder.find(classes);
        benchmark::DoNotOptimize(finder.blobs().data());
    }
    state.counters["runs"] = double(finder.runs().size());
    state.counters["blobs"] = double(finder.blobs().size());
}
BENCHMARK(BM_BlobsNoiseFrame)->Unit(benchmark::kMicrosecond);

} // namespace

BENCHMARK_MAIN();
