// hmanager-cli refit SET... --out DIR [--jobs N] [--json] [--config BASE.xml] [--against OLD.xml]
//                         [--lut TABLE] [--quiet]
#include "cli_common.h"
#include "extrinsic_json.h"

#include "hm/core/atomic_file.h"
#include "hm/core/config_compare.h"
#include "hm/core/refit.h"
#include "hm/core/refit_report.h"
#include "hm/core/units.h"

#include <QJsonArray>
#include <QJsonDocument>
#include <QThread>

#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <set>
#include <utility>

namespace fs = std::filesystem;

namespace hmcli {

namespace {

struct SetOutput {
    std::string dir, config, report;
    std::string write_error; ///< a failure to write the outputs, "" when written
};

/// Writes the report (always) and the configuration (only for a set that succeeded: a failed
/// set leaves whatever configuration an earlier run wrote there untouched).
SetOutput writeOutputs(const hm::SetRefit &r, const fs::path &out_dir, const hm::ReportOptions &ro)
{
    SetOutput o;
    const fs::path dir = out_dir / r.input.name;
    o.dir = dir.string();
    std::error_code ec;
    fs::create_directories(dir, ec);
    if (ec) {
        o.write_error = "cannot create " + dir.string() + ": " + ec.message();
        return o;
    }
    if (r.ok) {
        const fs::path cfg = dir / "config.xml";
        const hm::Status st = r.config.write(cfg.string());
        if (!st) {
            o.write_error = st.message();
            return o;
        }
        o.config = cfg.string();
    }
    const fs::path report = dir / "report.html";
    const hm::Status written = hm::writeFileAtomically(report.string(), hm::refitReportHtml(r, ro));
    if (!written) {
        o.write_error = written.message();
        return o;
    }
    o.report = report.string();
    return o;
}

QJsonObject intrinsicHeadline(const hm::IntrinsicCalibration &cal)
{
    QJsonObject cams;
    for (const hm::CameraIntrinsicResult &r : cal.cameras) {
        const hm::RadialFit &f = r.choice.chosen;
        QJsonObject o;
        o["model"] = qstr(hm::toString(f.model));
        o["k_u"] = QJsonArray{f.distortion.k_u[0], f.distortion.k_u[1], f.distortion.k_u[2]};
        o["k_v"] = QJsonArray{f.distortion.k_v[0], f.distortion.k_v[1], f.distortion.k_v[2]};
        o["fx"] = f.intrinsics.fx;
        o["fy"] = f.intrinsics.fy;
        o["u0"] = f.intrinsics.u0;
        o["v0"] = f.intrinsics.v0;
        o["rms_px"] = f.rms_px;
        o["cv_rms_px"] = f.cv_rms_px;
        o["views"] = f.views;
        o["coverage"] = f.coverage.score;
        cams[qstr(hm::toString(r.camera))] = o;
    }
    return cams;
}

QJsonObject extrinsicHeadline(const hm::ExtrinsicCalibration &cal)
{
    const QJsonObject full = extrinsicCalibrationJson(cal);
    QJsonObject o;
    for (const char *key : {"pitch_bias_deg", "offset_pitch_deg", "offset_yaw_deg", "offset_pitch_std_deg",
                            "offset_yaw_std_deg", "placement", "form", "degree", "rms_residual_mm",
                            "points", "outliers", "height_offset_mm"})
        if (full.contains(key))
            o[key] = full[key];
    return o;
}

QJsonObject evaluationHeadline(const hm::DistanceEvaluation &ev)
{
    QJsonObject o;
    o["frames"] = ev.frames;
    o["samples"] = int(ev.samples.size());
    o["raw_mean_pct"] = ev.raw_mean_pct;
    o["raw_max_pct"] = ev.raw_max_pct;
    o["adjusted_mean_pct"] = ev.adjusted_mean_pct;
    o["adjusted_max_pct"] = ev.adjusted_max_pct;
    return o;
}

QJsonObject colourHeadline(const hm::ColourStatistics &c)
{
    QJsonObject o, shares;
    o["frames"] = c.frames;
    o["unknown_share"] = c.unknown_share;
    o["worst_frame"] = qstr(c.worst_frame);
    o["worst_frame_unknown_share"] = c.worst_frame_unknown_share;
    for (const auto &s : c.classes)
        shares[qstr(s.name)] = s.share;
    o["class_shares"] = shares;
    return o;
}

QJsonArray movedJson(const hm::RobotConfig &against, const hm::RobotConfig &now)
{
    QJsonArray a;
    const hm::ConfigComparison cmp = hm::compareConfigs(against, now);
    for (const hm::ValueChange *v : cmp.moved()) {
        QJsonObject o;
        o["name"] = qstr(v->name);
        o["unit"] = qstr(v->unit);
        o["before"] = v->old_value;
        o["now"] = v->new_value;
        o["change"] = v->delta();
        o["sigma"] = v->sigma();
        o["z"] = *v->zScore();
        a.append(o);
    }
    return a;
}

QJsonObject setJson(const hm::SetRefit &r, const SetOutput &out,
                    const std::optional<hm::RobotConfig> &against)
{
    QJsonObject o;
    o["name"] = qstr(r.input.name);
    o["path"] = qstr(r.input.path);
    const bool ok = r.ok && out.write_error.empty();
    o["status"] = ok ? "ok" : "failed";
    o["reason"] = qstr(r.ok ? out.write_error : r.reason);
    o["config"] = out.config.empty() ? QJsonValue() : QJsonValue(qstr(out.config));
    o["report"] = out.report.empty() ? QJsonValue() : QJsonValue(qstr(out.report));
    o["frames"] = r.frames;
    o["seconds"] = r.seconds;
    QJsonArray fits;
    for (const hm::FitRun &f : r.fits) {
        QJsonObject fo;
        fo["fit"] = qstr(f.fit);
        fo["status"] = f.ok ? "ok" : "failed";
        fo["reason"] = qstr(f.reason);
        fo["seconds"] = f.seconds;
        fits.append(fo);
    }
    o["fits"] = fits;
    if (r.intrinsic)
        o["intrinsic"] = intrinsicHeadline(*r.intrinsic);
    if (r.extrinsic)
        o["extrinsic"] = extrinsicHeadline(*r.extrinsic);
    if (r.evaluation)
        o["evaluation"] = evaluationHeadline(*r.evaluation);
    if (r.colour)
        o["colour"] = colourHeadline(*r.colour);
    if (against && r.ok)
        o["moved"] = movedJson(*against, r.config);
    QJsonArray warnings;
    for (const std::string &w : r.warnings)
        warnings.append(qstr(w));
    o["warnings"] = warnings;
    return o;
}

std::string headline(const hm::SetRefit &r)
{
    std::string s;
    char buf[160];
    if (r.extrinsic) {
        std::snprintf(buf, sizeof buf, "bias %.3f deg", hm::radToDeg(r.extrinsic->pitch_bias_rad));
        s += buf;
        if (r.extrinsic->config.offset) {
            std::snprintf(buf, sizeof buf, ", offset %.3f/%.3f deg",
                          hm::radToDeg(r.extrinsic->config.offset->pitch_rad),
                          hm::radToDeg(r.extrinsic->config.offset->yaw_rad));
            s += buf;
        }
    }
    if (r.intrinsic)
        for (const hm::CameraIntrinsicResult &c : r.intrinsic->cameras) {
            std::snprintf(buf, sizeof buf, "%s%s lens %.3f px", s.empty() ? "" : "; ",
                          hm::toString(c.camera).c_str(), c.choice.chosen.rms_px);
            s += buf;
        }
    if (r.evaluation) {
        std::snprintf(buf, sizeof buf, "%sdistance %.2f %% (raw %.2f %%)", s.empty() ? "" : "; ",
                      r.evaluation->adjusted_mean_pct, r.evaluation->raw_mean_pct);
        s += buf;
    }
    if (r.colour) {
        std::snprintf(buf, sizeof buf, "%sunknown colour %.1f %%", s.empty() ? "" : "; ",
                      100.0 * r.colour->unknown_share);
        s += buf;
    }
    return s;
}

} // namespace

int runRefit(const QStringList &args)
{
    QCommandLineParser parser;
    parser.addPositionalArgument("SET...", "Image sets, or folders of the image sets of one "
                                           "calibration session (fitted together).");
    const QCommandLineOption outOpt("out", "Folder for one configuration and report per set and the "
                                           "summary.", "DIR");
    const QCommandLineOption jobsOpt("jobs", "Sets fitted at once (default: the cores).", "N");
    const QCommandLineOption configOpt("config", "The robot's configuration the fits start from "
                                                 "(its lens, LUT reference, ...).", "BASE.xml");
    const QCommandLineOption againstOpt("against", "A previous configuration of the same robot: "
                                                   "report which values moved.", "OLD.xml");
    const QCommandLineOption lutOpt("lut", "Colour table whose statistics on the frames to report.",
                                    "TABLE");
    const QCommandLineOption jsonOpt("json", "Print the summary as one JSON object.");
    const QCommandLineOption quietOpt("quiet", "No progress output.");
    parser.addOptions({outOpt, jobsOpt, configOpt, againstOpt, lutOpt, jsonOpt, quietOpt});
    int exit = kOk;
    if (!parseCommand(parser, args, "refit",
                      "Re-fit every calibration the frames allow, for many sets in parallel.", exit))
        return exit;
    const QStringList paths = parser.positionalArguments();
    if (paths.isEmpty())
        return usage("refit", "give at least one image set folder");
    if (!parser.isSet(outOpt))
        return usage("refit", "--out DIR is required");
    int jobs = std::max(1, QThread::idealThreadCount());
    if (parser.isSet(jobsOpt)) {
        bool ok = false;
        jobs = parser.value(jobsOpt).toInt(&ok);
        if (!ok || jobs < 1 || jobs > 256)
            return usage("refit", "--jobs needs 1..256, got '" + parser.value(jobsOpt) + "'");
    }

    hm::RefitOptions options;
    options.tool_version = HM_VERSION;
    options.date_utc = hm::utcNowIso();
    if (parser.isSet(configOpt)) {
        auto c = hm::RobotConfig::read(str(parser.value(configOpt)));
        if (!c)
            return fail("refit", qstr(c.message()));
        options.base = *c;
    }
    hm::ReportOptions report_options;
    if (parser.isSet(againstOpt)) {
        auto c = hm::RobotConfig::read(str(parser.value(againstOpt)));
        if (!c)
            return fail("refit", qstr(c.message()));
        report_options.against = *c;
        report_options.against_name = str(parser.value(againstOpt));
    }
    if (parser.isSet(lutOpt)) {
        auto lut = hm::ColourLut::load(str(parser.value(lutOpt)));
        if (!lut)
            return fail("refit", qstr(lut.message()));
        options.lut = std::move(*lut);
    }
    std::vector<std::string> given;
    for (const QString &p : paths)
        given.push_back(str(p));
    auto inputs = hm::resolveRefitInputs(given);
    if (!inputs)
        return fail("refit", qstr(inputs.message()));
    const fs::path out_dir = str(parser.value(outOpt));
    std::error_code ec;
    fs::create_directories(out_dir, ec);
    if (ec)
        return fail("refit", "cannot create " + qstr(out_dir.string()) + ": " + qstr(ec.message()));

    // Progress over all sets: each set's share is its frame count.
    const bool quiet = parser.isSet(quietOpt);
    Progress progress("refit", quiet);
    // Each set weighs its frame count from the start, so that the bar and the time left do not jump
    // as sets begin; a set's own progress (over the frames its fits touch) is scaled to it.
    std::vector<int> done(inputs->size(), 0), total(inputs->size(), 0);
    for (std::size_t k = 0; k < inputs->size(); ++k)
        total[k] = std::max(1, (*inputs)[k].frames);
    std::set<std::size_t> running;
    auto on_progress = [&](std::size_t i, const std::string &stage, int d, int t) {
        done[i] = stage == "done" ? total[i] : (t > 0 ? int(std::int64_t(d) * total[i] / t) : 0);
        if (stage == "done")
            running.erase(i);
        else
            running.insert(i);
        int sum_d = 0, sum_t = 0;
        for (std::size_t k = 0; k < done.size(); ++k) {
            sum_d += done[k];
            sum_t += total[k];
        }
        QString now;
        for (std::size_t k : running)
            now += (now.isEmpty() ? "" : ", ") + qstr((*inputs)[k].name);
        progress.update(sum_d, std::max(1, sum_t), now.isEmpty() ? QString() : "[" + now + "]");
    };
    const std::vector<hm::SetRefit> results = hm::refitBatch(*inputs, options, jobs, on_progress);
    progress.finish();

    QJsonArray sets;
    int failed = 0;
    std::string table;
    for (const hm::SetRefit &r : results) {
        const SetOutput out = writeOutputs(r, out_dir, report_options);
        const QJsonObject o = setJson(r, out, report_options.against);
        const bool ok = o["status"].toString() == "ok";
        failed += !ok;
        sets.append(o);
        char line[256];
        std::snprintf(line, sizeof line, "%-24s %-6s %5d frames %6.1f s  ", r.input.name.c_str(),
                      ok ? "ok" : "FAILED", r.frames, r.seconds);
        table += line + (ok ? headline(r) : str(o["reason"].toString())) + "\n";
    }
    QJsonObject summary;
    summary["tool_version"] = HM_VERSION;
    summary["date_utc"] = qstr(options.date_utc);
    summary["out"] = qstr(out_dir.string());
    summary["jobs"] = jobs;
    summary["sets"] = sets;
    summary["failed"] = failed;
    summary["ok"] = int(results.size()) - failed;
    const QByteArray bytes = QJsonDocument(summary).toJson(QJsonDocument::Indented);
    for (const auto &[file, text] : {std::pair{out_dir / "summary.json", bytes.toStdString()},
                                     std::pair{out_dir / "summary.txt", table}})
        if (const hm::Status st = hm::writeFileAtomically(file.string(), text); !st)
            return fail("refit", qstr(st.message()));
    if (parser.isSet(jsonOpt)) {
        printJson(summary);
    } else {
        std::fputs(table.c_str(), stdout);
        std::printf("%d of %zu sets ok; configurations, reports and summary in %s\n",
                    int(results.size()) - failed, results.size(), out_dir.string().c_str());
    }
    if (failed > 0 && !parser.isSet(jsonOpt))
        std::fprintf(stderr, "hmanager-cli refit: %d set%s failed\n", failed, failed == 1 ? "" : "s");
    return failed > 0 ? kFailed : kOk;
}

} // namespace hmcli
