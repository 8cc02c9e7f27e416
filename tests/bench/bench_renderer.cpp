// Rendering speed of one 640x480 frame (the simulated robot must serve 30 frames/s per camera).
#include "hm/core/field_model.h"
#include "hm/core/renderer.h"
#include "hm/core/sim_truth.h"
#include "hm/core/units.h"

#include <benchmark/benchmark.h>

#include <cstdlib>

namespace {

void renderFrames(benchmark::State &state, hm::CameraId camera)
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
        auto frame = renderer.render(truth, camera, {0.0, hm::degToRad(5.0)}, ++seed, options);
        benchmark::DoNotOptimize(frame.bgr.data);
    }
    state.SetItemsProcessed(state.iterations());
}
void BM_RenderFrame(benchmark::State &state) { renderFrames(state, hm::CameraId::Bottom); }
BENCHMARK(BM_RenderFrame)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond);
// The top camera sees the far field up to the horizon (and the goals): other costs than the bottom.
void BM_RenderFrameTop(benchmark::State &state) { renderFrames(state, hm::CameraId::Top); }
BENCHMARK(BM_RenderFrameTop)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond);

} // namespace

BENCHMARK_MAIN();
