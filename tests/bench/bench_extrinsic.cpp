// Fit time of the extrinsic adjust (issue 3): a 100-frame pitch sweep, and a 500-frame one (the
// size a batch re-fit meets), with the measurement (line finding on every frame) beside them.
// The sweeps are rendered once, before timing.
#include "hm/core/extrinsic_fit.h"
#include "hm/core/field_model.h"
#include "hm/core/simulation.h"

#include <benchmark/benchmark.h>

#include <cstdlib>
#include <filesystem>
#include <unistd.h>

namespace {

struct Sweep {
    hm::FieldModel field;
    hm::ImageSet set; ///< 100 frames of one rendering
    hm::SweepLenses lenses;
    /// 500 frames: five renderings of the same robot at the same spot (fresh encoder and image
    /// noise each), measured and concatenated into one sweep, as a dense sweep would be.
    hm::SweepMeasurement dense;
    std::string error;
};

// The rendered sets (about 1 GB) go when the benchmark ends.
struct RemovedAtExit {
    std::filesystem::path dir;
    ~RemovedAtExit()
    {
        std::error_code ec;
        std::filesystem::remove_all(dir, ec);
    }
};

const Sweep &sweep()
{
    static RemovedAtExit folder{std::filesystem::temp_directory_path() /
                                ("hm_bench_extrinsic_" + std::to_string(::getpid()))};
    static Sweep s = [] {
        Sweep out;
        setenv("HMANAGER_RESOURCES", HM_SOURCE_RESOURCE_DIR, 0);
        auto field = hm::FieldModel::preset("spl2012");
        if (!field) {
            out.error = field.message();
            return out;
        }
        out.field = *field;
        out.lenses = {hm::CameraModel(hm::naoV6NominalIntrinsics()),
                      hm::CameraModel(hm::naoV6NominalIntrinsics())};
        const hm::SimTruth truth = hm::SimTruth::random(5, *field);
        const std::filesystem::path &base = folder.dir;
        for (std::uint64_t seed = 5; seed < 10; ++seed) {
            const auto dir = base / std::to_string(seed);
            std::filesystem::remove_all(dir);
            hm::SimulateOptions o;
            o.seed = seed;
            auto set = hm::simulateImageSet(truth, hm::Plan::PitchSweep, dir.string(), o);
            if (!set) {
                out.error = set.message();
                return out;
            }
            // Keep 100 frames, spread over the sweep.
            hm::ImageSet kept = *set;
            kept.frames.clear();
            const std::size_t n = set->frames.size();
            for (std::size_t i = 0; i < 100 && i * n / 100 < n; ++i)
                kept.frames.push_back(set->frames[i * n / 100]);
            if (seed == 5)
                out.set = kept;
            auto m = hm::measurePitchSweep(kept, out.lenses, hm::HeadGeometry::naoNominal());
            if (!m) {
                out.error = m.message();
                return out;
            }
            if (out.dense.frames.empty())
                out.dense = *m;
            else
                out.dense.frames.insert(out.dense.frames.end(), m->frames.begin(), m->frames.end());
            out.dense.frames_without_lines += seed == 5 ? 0 : m->frames_without_lines;
        }
        return out;
    }();
    return s;
}

void BM_MeasureSweep100Frames(benchmark::State &state)
{
    const Sweep &s = sweep();
    if (!s.error.empty()) {
        state.SkipWithError(s.error.c_str());
        return;
    }
    for (auto _ : state) {
        auto m = hm::measurePitchSweep(s.set, s.lenses, hm::HeadGeometry::naoNominal());
        benchmark::DoNotOptimize(m);
    }
    state.counters["frames"] = double(s.set.frames.size());
}
BENCHMARK(BM_MeasureSweep100Frames)->Unit(benchmark::kMillisecond);

// Arg: the lens's stated fy error (px) in both cameras. 0: the lens taken as given; 2: the fit
// also refines fy from the sweep (within each frame) and refines the placement once more.
void BM_FitSweep100Frames(benchmark::State &state)
{
    const Sweep &s = sweep();
    if (!s.error.empty()) {
        state.SkipWithError(s.error.c_str());
        return;
    }
    auto m = hm::measurePitchSweep(s.set, s.lenses, hm::HeadGeometry::naoNominal());
    if (!m) {
        state.SkipWithError(m.message().c_str());
        return;
    }
    hm::ExtrinsicOptions options;
    const double fy_std = double(state.range(0));
    options.lens_std_px = {{{fy_std, 0.0, 0.0}, {fy_std, 0.0, 0.0}}};
    for (auto _ : state) {
        auto fit = hm::fitExtrinsic({*m}, s.field, hm::HeadGeometry::naoNominal(), options);
        benchmark::DoNotOptimize(fit);
    }
    state.counters["points"] = double(m->points());
}
BENCHMARK(BM_FitSweep100Frames)->Arg(0)->Arg(2)->Unit(benchmark::kMillisecond)->Iterations(3);

void BM_FitSweep500Frames(benchmark::State &state)
{
    const Sweep &s = sweep();
    if (!s.error.empty()) {
        state.SkipWithError(s.error.c_str());
        return;
    }
    for (auto _ : state) {
        auto fit = hm::fitExtrinsic({s.dense}, s.field, hm::HeadGeometry::naoNominal());
        benchmark::DoNotOptimize(fit);
    }
    state.counters["frames"] = double(s.dense.frames.size() + std::size_t(s.dense.frames_without_lines));
    state.counters["points"] = double(s.dense.points());
}
BENCHMARK(BM_FitSweep500Frames)->Unit(benchmark::kMillisecond)->Iterations(1);

} // namespace

BENCHMARK_MAIN();
