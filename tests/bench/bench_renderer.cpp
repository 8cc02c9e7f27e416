// Rendering speed of one 640x480 frame (the simulated robot must serve 30 frames/s per camera).
#include "hm/core/field_model.h"
#include "hm/core/renderer.h"
#include "hm/core/sim_truth.h"
#include "hm/core/units.h"

#include <benchmark/benchmark.h>

#include <cstdlib>

namespace {

void BM_RenderFrame(benchmark::State &state)
{
    setenv("HMANAGER_RESOURCES", HM_SOURCE_RESOURCE_DIR, 0);
    auto field = hm::FieldModel::preset("spl2012");
    if (!field) {
        state.SkipWithError(field.message().c_str());
        return;
    }
    const hm::SimTruth truth = hm::SimTruth::random(7, *field);
    const hm::Renderer renderer(*field);
    hm::RenderOptions options;
    options.degrade = state.range(0) != 0;
    std::uint64_t seed = 0;
    for (auto _ : state) {
        auto frame = renderer.render(truth, hm::CameraId::Bottom, {0.0, hm::degToRad(5.0)}, ++seed, options);
        benchmark::DoNotOptimize(frame.bgr.data);
    }
    state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_RenderFrame)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond);

} // namespace

BENCHMARK_MAIN();
