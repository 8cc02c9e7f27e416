// Fit time of the extrinsic adjust for a 100-frame pitch sweep (issue 3), and the measurement
// (line finding on every frame) beside it. The sweep is rendered once, before timing.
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
    hm::ImageSet set;
    hm::SweepLenses lenses;
    std::string error;
};

const Sweep &sweep()
{
    static Sweep s = [] {
        Sweep out;
        setenv("HMANAGER_RESOURCES", HM_SOURCE_RESOURCE_DIR, 0);
        auto field = hm::FieldModel::preset("spl2012");
        if (!field) {
            out.error = field.message();
            return out;
        }
        out.field = *field;
        const hm::SimTruth truth = hm::SimTruth::random(5, *field);
        const auto dir = std::filesystem::temp_directory_path() /
                         ("hm_bench_extrinsic_" + std::to_string(::getpid()));
        std::filesystem::remove_all(dir);
        hm::SimulateOptions o;
        o.seed = 5;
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
        out.set = kept;
        out.lenses = {hm::CameraModel(hm::naoV6NominalIntrinsics()),
                      hm::CameraModel(hm::naoV6NominalIntrinsics())};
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
    for (auto _ : state) {
        auto fit = hm::fitExtrinsic({*m}, s.field, hm::HeadGeometry::naoNominal());
        benchmark::DoNotOptimize(fit);
    }
    state.counters["points"] = double(m->points());
}
BENCHMARK(BM_FitSweep100Frames)->Unit(benchmark::kMillisecond)->Iterations(3);

} // namespace

BENCHMARK_MAIN();
