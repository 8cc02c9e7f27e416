// Throughput of the batch re-fit (issue 7): one 500-frame image set of a simulated robot, as
// `calibrate --save-set` records a session (pitch sweep, offset frames, radial sweep, validation,
// colour frames), re-fitted end to end — frames decoded, lines and corners detected, every fit run.
// The set is rendered once before timing. frames/s counts every frame of the set.
#include "hm/core/field_model.h"
#include "hm/core/parallel.h"
#include "hm/core/refit.h"
#include "hm/core/simulation.h"
#include "hm/core/allocator.h"

#include <benchmark/benchmark.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <unistd.h>

namespace fs = std::filesystem;

namespace {

struct Session {
    std::string full;    ///< 500 frames, every purpose
    std::string no_lens; ///< the same without the radial sweep
    int full_frames = 0, no_lens_frames = 0;
    std::string error;
};

/// Copies the first `limit` frames of `from` into `writer`.
hm::Status append(hm::ImageSetWriter &writer, const hm::ImageSet &from, std::size_t limit)
{
    std::size_t n = 0;
    for (const hm::FrameInfo &f : from.frames) {
        if (n >= limit)
            break;
        auto img = from.loadBgr(f);
        if (!img)
            return img.error();
        hm::FrameInfo info = f;
        info.file.clear();
        if (const hm::Status st = writer.addFrame(info, *img); !st)
            return st;
        ++n;
    }
    return {};
}

bool g_session_made = false;

const Session &session()
{
    static Session s = [] {
        g_session_made = true;
        Session out;
        setenv("HMANAGER_RESOURCES", HM_SOURCE_RESOURCE_DIR, 0);
        auto field = hm::FieldModel::preset("spl2012");
        if (!field) {
            out.error = field.message();
            return out;
        }
        const hm::SimTruth truth = hm::SimTruth::random(12, *field);
        const fs::path base = fs::temp_directory_path() / ("hm_bench_refit_" + std::to_string(::getpid()));
        fs::remove_all(base);
        std::vector<hm::ImageSet> parts;
        std::uint64_t seed = 1;
        for (hm::Plan plan : {hm::Plan::PitchSweep, hm::Plan::Offset, hm::Plan::RadialSweep,
                              hm::Plan::Validation, hm::Plan::Colour, hm::Plan::PitchSweep}) {
            hm::SimulateOptions o;
            o.seed = seed++;
            auto set = hm::simulateImageSet(truth, plan, (base / ("part" + std::to_string(seed))).string(), o);
            if (!set) {
                out.error = set.message();
                return out;
            }
            parts.push_back(std::move(*set));
        }
        for (bool lens : {true, false}) {
            const fs::path dir = base / (lens ? "full" : "no-lens");
            auto w = hm::ImageSetWriter::create(dir.string(), parts.front().field_preset, "sim-12");
            if (!w) {
                out.error = w.message();
                return out;
            }
            // Every purpose, then the start of a second sweep from the same spot, to 500 frames.
            // The first pitch sweep gives its first kSweepFrames frames only (a 0.5-degree sweep
            // alone is 451), so that the radial sweep and the validation frames fit in.
            constexpr std::size_t kSweepFrames = 163;
            std::size_t total = 0;
            for (std::size_t k = 0; k < parts.size() && total < 500; ++k) {
                if (!lens && parts[k].frames.front().purpose == hm::Purpose::RadialSweep)
                    continue;
                const std::size_t quota = k == 0 ? kSweepFrames : parts[k].frames.size();
                const std::size_t take = std::min(quota, 500 - total);
                if (const hm::Status st = append(*w, parts[k], take); !st) {
                    out.error = st.message();
                    return out;
                }
                total += take;
            }
            auto done = w->finish();
            if (!done) {
                out.error = done.message();
                return out;
            }
            (lens ? out.full : out.no_lens) = dir.string();
            (lens ? out.full_frames : out.no_lens_frames) = int(done->frames.size());
        }
        for (const hm::ImageSet &p : parts)
            fs::remove_all(p.dir);
        return out;
    }();
    return s;
}

void refit(benchmark::State &state, bool lens)
{
    const Session &s = session();
    if (!s.error.empty()) {
        state.SkipWithError(s.error.c_str());
        return;
    }
    hm::setDefaultWorkerThreads(int(state.range(0)));
    auto in = hm::resolveRefitInputs({lens ? s.full : s.no_lens});
    if (!in) {
        state.SkipWithError(in.message().c_str());
        return;
    }
    hm::RefitOptions o;
    o.date_utc = "2026-01-01T00:00:00Z";
    for (auto _ : state) {
        const hm::SetRefit r = hm::refitSet(in->front(), o);
        if (!r.ok) {
            state.SkipWithError(r.reason.c_str());
            return;
        }
        for (const hm::FitRun &f : r.fits)
            state.counters[f.fit + "_s"] = f.seconds;
    }
    const int frames = lens ? s.full_frames : s.no_lens_frames;
    state.counters["frames"] = frames;
    state.counters["frames_per_s"] = benchmark::Counter(double(frames), benchmark::Counter::kIsIterationInvariantRate);
}

void BM_RefitSession500(benchmark::State &state) { refit(state, true); }
void BM_RefitSession500WithoutRadialSweep(benchmark::State &state) { refit(state, false); }

BENCHMARK(BM_RefitSession500)->Arg(1)->Arg(2)->Iterations(1)->UseRealTime()->Unit(benchmark::kSecond);
BENCHMARK(BM_RefitSession500WithoutRadialSweep)->Arg(1)->Arg(2)->Iterations(1)->UseRealTime()->Unit(benchmark::kSecond);

} // namespace

int main(int argc, char **argv)
{
    hm::keepFreedMemoryForReuse(); // as hmanager-cli does
    benchmark::Initialize(&argc, argv);
    if (benchmark::ReportUnrecognizedArguments(argc, argv))
        return 1;
    benchmark::RunSpecifiedBenchmarks();
    benchmark::Shutdown();
    if (!g_session_made)
        return 0;
    const Session &s = session();
    if (!s.full.empty())
        fs::remove_all(fs::path(s.full).parent_path()); // the rendered sets: hundreds of MB
    return 0;
}
