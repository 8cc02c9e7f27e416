#include "hm/core/refit.h"

#include "hm/core/field_model.h"
#include "hm/core/parallel.h"

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <mutex>
#include <set>

namespace fs = std::filesystem;

namespace hm {

namespace {

bool isImageSet(const fs::path &dir)
{
    std::error_code ec;
    return fs::is_regular_file(dir / "manifest.xml", ec);
}

double secondsSince(std::chrono::steady_clock::time_point t0)
{
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

int countPurpose(const std::vector<ImageSet> &sets, Purpose p)
{
    int n = 0;
    for (const ImageSet &s : sets)
        for (const FrameInfo &f : s.frames)
            n += f.purpose == p;
    return n;
}

bool hasPurpose(const ImageSet &s, Purpose p)
{
    return std::any_of(s.frames.begin(), s.frames.end(), [p](const FrameInfo &f) { return f.purpose == p; });
}

/// The provenance of the fits this run made carries the batch's date and version, so that the
/// same sets give the same bytes except for the date.
void stampProvenance(RobotConfig &config, const std::set<std::string> &fits, const RefitOptions &o,
                     const std::string &date)
{
    for (Provenance &p : config.provenance)
        if (fits.count(p.fit)) {
            p.date_utc = date;
            p.tool_version = o.tool_version;
        }
}

} // namespace

Result<std::vector<RefitInput>> resolveRefitInputs(const std::vector<std::string> &paths)
{
    std::vector<RefitInput> out;
    std::set<std::string> taken;
    for (const std::string &p : paths) {
        const fs::path dir(p);
        std::error_code ec;
        if (!fs::is_directory(dir, ec))
            return makeError(p + ": not a folder");
        RefitInput in;
        in.path = p;
        if (isImageSet(dir)) {
            in.set_dirs.push_back(dir.string());
        } else {
            for (const fs::directory_entry &e : fs::directory_iterator(dir, ec))
                if (e.is_directory() && isImageSet(e.path()))
                    in.set_dirs.push_back(e.path().string());
            std::sort(in.set_dirs.begin(), in.set_dirs.end());
            if (ec)
                return makeError(p + ": cannot list: " + ec.message());
            if (in.set_dirs.empty())
                return makeError(p + ": neither an image set (no manifest.xml) nor a folder of "
                                     "image sets");
        }
        std::string name = fs::absolute(dir).lexically_normal().filename().string();
        if (name.empty())
            name = fs::absolute(dir).lexically_normal().parent_path().filename().string();
        if (name.empty())
            name = "set";
        in.name = name;
        for (int k = 2; taken.count(in.name); ++k)
            in.name = name + "-" + std::to_string(k);
        taken.insert(in.name);
        for (const std::string &d : in.set_dirs)
            if (auto set = ImageSet::read(d))
                in.frames += int(set->frames.size());
        out.push_back(std::move(in));
    }
    return out;
}

SetRefit refitSet(const RefitInput &input, const RefitOptions &options,
                  const RefitProgress &progress, std::size_t set_index)
{
    const auto t_start = std::chrono::steady_clock::now();
    SetRefit out;
    out.input = input;
    const std::string date = options.date_utc.empty() ? utcNowIso() : options.date_utc;
    auto finish = [&]() -> SetRefit {
        out.seconds = secondsSince(t_start);
        for (const FitRun &f : out.fits)
            if (!f.ok && out.reason.empty())
                out.reason = f.reason;
        out.ok = out.reason.empty();
        return std::move(out); // called once, on the way out
    };

    std::vector<ImageSet> sets;
    for (const std::string &d : input.set_dirs) {
        auto s = ImageSet::read(d);
        if (!s) {
            out.reason = s.message();
            return finish();
        }
        sets.push_back(std::move(*s));
    }
    for (const ImageSet &s : sets)
        for (const FrameInfo &f : s.frames)
            ++out.frames_by_purpose[toString(f.purpose)];
    for (const ImageSet &s : sets)
        out.frames += int(s.frames.size());

    const int radial = countPurpose(sets, Purpose::RadialSweep);
    const int sweep = countPurpose(sets, Purpose::PitchSweep);
    const int offset = countPurpose(sets, Purpose::Offset);
    const int validation = countPurpose(sets, Purpose::Validation);
    // The colour table: the batch's (--lut), else the set's own (one *.hmlut in its folder).
    std::optional<ColourLut> own_lut;
    std::string lut_error;
    if (!options.lut) {
        std::vector<fs::path> tables;
        std::error_code ec;
        for (const fs::directory_entry &e : fs::directory_iterator(input.path, ec))
            if (e.is_regular_file() && e.path().extension() == ".hmlut")
                tables.push_back(e.path());
        std::sort(tables.begin(), tables.end());
        if (tables.size() == 1) {
            auto t = ColourLut::load(tables.front().string());
            if (t)
                own_lut = std::move(*t);
            else
                lut_error = t.message();
        } else if (tables.size() > 1) {
            out.warnings.push_back(input.path + " holds " + std::to_string(tables.size()) +
                                   " colour tables (*.hmlut); none is used: name one with --lut");
        }
    }
    const ColourLut *lut = options.lut ? &*options.lut : (own_lut ? &*own_lut : nullptr);
    int colour = 0;
    if (lut) {
        colour = countPurpose(sets, Purpose::Colour);
        if (colour == 0)
            colour = out.frames;
    }
    const int total = radial + (sweep > 0 ? sweep + offset : 0) + validation + colour;
    int done_before = 0;
    auto report = [&](const std::string &stage, int done) {
        if (progress)
            progress(set_index, stage, std::min(total, done_before + done), total);
    };
    if (radial == 0 && sweep == 0 && validation == 0 && colour == 0 && !lut_error.empty()) {
        out.reason = lut_error;
        return finish();
    }
    if (radial == 0 && sweep == 0 && validation == 0 && colour == 0) {
        std::string what = offset > 0 ? "offset frames without a pitch sweep to place them"
                                      : "no pitch-sweep, radial-sweep, validation or colour frames";
        if (!lut && countPurpose(sets, Purpose::Colour) > 0)
            what += " (colour frames need a colour table: --lut, or one *.hmlut in the set's folder)";
        out.reason = input.path + ": nothing to fit: " + what;
        return finish();
    }
    if (offset > 0 && sweep == 0)
        out.warnings.push_back("offset frames are not used: the top/bottom offset needs a pitch "
                               "sweep in the same session");

    RobotConfig config = options.base ? *options.base : RobotConfig{};
    std::set<std::string> fitted;
    ImageSetDigests digests; // the lens and the extrinsic provenance name the same sets

    // 1. The lens, from radial sweeps: the other fits turn pixels into angles with it.
    if (radial > 0) {
        const auto t0 = std::chrono::steady_clock::now();
        std::vector<std::string> dirs;
        for (const ImageSet &s : sets)
            if (hasPurpose(s, Purpose::RadialSweep))
                dirs.push_back(s.dir);
        auto cal = calibrateIntrinsics(dirs, config, [&](int d, int) { report("intrinsic", d); },
                                       std::nullopt, &digests);
        FitRun run{"intrinsic", bool(cal), cal ? "" : cal.message(), secondsSince(t0)};
        if (cal) {
            for (const CameraIntrinsicResult &r : cal->cameras) {
                for (const std::string &w : r.choice.chosen.warnings)
                    out.warnings.push_back(toString(r.camera) + " lens: " + w);
                for (const std::string &p : r.problems)
                    out.warnings.push_back(toString(r.camera) + " lens: " + p);
            }
            for (const std::string &p : cal->problems)
                out.warnings.push_back("lens: " + p);
            config = cal->config;
            fitted.insert("intrinsic");
            out.intrinsic = std::move(*cal);
        }
        out.fits.push_back(run);
        done_before += radial;
    }

    // 2. Pitch profile, placement, top/bottom offset.
    if (sweep > 0) {
        const auto t0 = std::chrono::steady_clock::now();
        std::vector<std::string> dirs;
        for (const ImageSet &s : sets)
            if (hasPurpose(s, Purpose::PitchSweep) || hasPurpose(s, Purpose::Offset))
                dirs.push_back(s.dir);
        ExtrinsicRunOptions eo;
        eo.fit = options.extrinsic;
        eo.tool_version = options.tool_version;
        eo.date_utc = date;
        eo.digests = &digests;
        std::map<std::string, int> measured;
        eo.progress = [&](const std::string &stage, int d, int) {
            if (stage.rfind("measuring", 0) != 0)
                return;
            measured[stage] = d;
            int sum = 0;
            for (const auto &kv : measured)
                sum += kv.second;
            report("extrinsic", sum);
        };
        auto cal = calibrateExtrinsicFromSets(dirs, &config, eo);
        FitRun run{"extrinsic", bool(cal), cal ? "" : cal.message(), secondsSince(t0)};
        if (cal) {
            for (const std::string &w : cal->warnings)
                out.warnings.push_back("extrinsic: " + w);
            config = cal->config;
            fitted.insert("extrinsic");
            out.extrinsic = std::move(*cal);
        }
        out.fits.push_back(run);
        done_before += sweep + offset;
        report("extrinsic", 0);
    }

    // 3. The paper's Fig. 7 on frames never used for fitting.
    if (validation > 0) {
        const auto t0 = std::chrono::steady_clock::now();
        FitRun run{"evaluation", true, "", 0.0};
        if (!config.bottom.pitch_profile && !config.top.pitch_profile) {
            out.warnings.push_back("validation frames are not evaluated: no pitch profile (neither "
                                   "fitted here nor in the base configuration)");
        } else {
            DistanceEvaluation all;
            bool any = false;
            for (const ImageSet &s : sets) {
                if (!hasPurpose(s, Purpose::Validation))
                    continue;
                auto field = FieldModel::preset(s.field_preset);
                if (!field) {
                    run = {"evaluation", false, s.dir + ": " + field.message(), 0.0};
                    break;
                }
                auto ev = evaluateDistances(s, *field, config);
                if (!ev) {
                    run = {"evaluation", false, ev.message(), 0.0};
                    break;
                }
                if (!any) {
                    all = std::move(*ev);
                    any = true;
                } else {
                    out.warnings.push_back("evaluation: only the first validation set is tabulated (" +
                                           s.dir + " left out)");
                }
            }
            if (run.ok && any) {
                for (const std::string &w : all.warnings)
                    out.warnings.push_back("evaluation: " + w);
                out.evaluation = std::move(all);
            }
            run.seconds = secondsSince(t0);
            out.fits.push_back(run);
        }
        done_before += validation;
        report("evaluation", 0);
    }

    // 4. Colour table statistics.
    if (!lut_error.empty())
        out.fits.push_back({"colour", false, lut_error, 0.0});
    if (lut) {
        const auto t0 = std::chrono::steady_clock::now();
        auto st = colourStatistics(sets, *lut, [&](int d, int) { report("colour", d); });
        out.fits.push_back({"colour", bool(st), st ? "" : st.message(), secondsSince(t0)});
        if (st)
            out.colour = std::move(*st);
        done_before += colour;
    }

    if (config.robot_id.empty() && !sets.empty())
        config.robot_id = sets.front().robot_id;
    stampProvenance(config, fitted, options, date);
    out.config = std::move(config);
    report("done", 0);
    return finish();
}

std::vector<SetRefit> refitBatch(const std::vector<RefitInput> &inputs, const RefitOptions &options,
                                 int jobs, const RefitProgress &progress)
{
    RefitOptions o = options;
    if (o.date_utc.empty())
        o.date_utc = utcNowIso(); // one date for the whole batch
    std::vector<SetRefit> results(inputs.size());
    std::mutex progress_mutex;
    const RefitProgress serial = [&](std::size_t i, const std::string &stage, int done, int total) {
        if (!progress)
            return;
        std::lock_guard<std::mutex> lock(progress_mutex);
        progress(i, stage, done, total);
    };
    parallelFor(
        int(inputs.size()),
        [&](int i) {
            const auto k = std::size_t(i);
            results[k] = refitSet(inputs[k], o, serial, k);
        },
        std::max(1, jobs));
    return results;
}

} // namespace hm
