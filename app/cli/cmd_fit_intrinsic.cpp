// hmanager-cli fit intrinsic DIR... --out CONFIG.xml [--config EXISTING.xml] [--export-opencv FILE.yml]
//                            [--camera top|bottom] [--json]
#include "cli_common.h"

#include "hm/core/opencv_export.h"
#include "hm/core/radial_fit.h"
#include "hm/core/radial_sweep.h"
#include "hm/core/sim_truth.h"

#include <QJsonArray>

#include <cstdio>
#include <filesystem>

namespace hmcli {

namespace {

QJsonArray triple(const std::array<double, 3> &k)
{
    return QJsonArray{k[0], k[1], k[2]};
}

QJsonArray strings(const std::vector<std::string> &v)
{
    QJsonArray a;
    for (const auto &s : v)
        a.append(qstr(s));
    return a;
}

QJsonObject fitJson(const hm::RadialFit &f)
{
    QJsonObject o;
    o["model"] = qstr(hm::toString(f.model));
    o["k_u"] = triple(f.distortion.k_u);
    o["k_v"] = triple(f.distortion.k_v);
    o["k_u_std"] = triple(f.k_u_std);
    o["k_v_std"] = triple(f.k_v_std);
    o["fx"] = f.intrinsics.fx;
    o["fy"] = f.intrinsics.fy;
    o["u0"] = f.intrinsics.u0;
    o["v0"] = f.intrinsics.v0;
    o["intrinsics_std"] = QJsonArray{f.intrinsics_std[0], f.intrinsics_std[1], f.intrinsics_std[2],
                                     f.intrinsics_std[3]};
    // The textbook (J^T J)^-1 s^2 errors, every row an independent draw; the ones above are the
    // delete-one-view jackknife's, at least these per term.
    o["k_u_std_iid"] = triple(f.k_u_std_iid);
    o["k_v_std_iid"] = triple(f.k_v_std_iid);
    o["intrinsics_std_iid"] = QJsonArray{f.intrinsics_std_iid[0], f.intrinsics_std_iid[1],
                                         f.intrinsics_std_iid[2], f.intrinsics_std_iid[3]};
    o["rms_px"] = f.rms_px;
    o["arm_rms_px"] = f.arm_rms_px;
    o["expected_rms_px"] = f.expected_rms_px;
    o["cv_rms_px"] = f.cv_rms_px;
    o["condition_number"] = f.condition_number;
    o["alternation_iterations"] = f.alternation_iterations;
    o["lm_iterations"] = f.lm_iterations;
    o["lm_gain"] = f.lm_gain;
    o["stop_reason"] = qstr(f.stop_reason);
    o["views"] = f.views;
    o["arm_points"] = f.arm_points;
    o["coverage"] = f.coverage.score;
    o["max_radius_fraction"] = f.coverage.max_radius_fraction;
    o["warnings"] = strings(f.warnings);
    return o;
}

// For simulated sets only, after the fit: the distortion-field error against the hidden truth.
std::optional<double> fieldErrorAgainstTruth(const std::string &set_dir, hm::CameraId camera,
                                             const hm::RadialFit &fit, double *max_px)
{
    const auto path = std::filesystem::path(set_dir) / "truth.xml";
    if (!std::filesystem::exists(path))
        return std::nullopt;
    auto truth = hm::readTruth(path.string());
    if (!truth)
        return std::nullopt;
    const hm::FieldError e = hm::distortionFieldError(fit.cameraModel(), truth->camera(camera).model());
    *max_px = e.max_px;
    return e.rms_px;
}

std::string exportPath(const std::string &base, hm::CameraId camera, bool both)
{
    if (!both)
        return base;
    std::filesystem::path p(base);
    return (p.parent_path() / (p.stem().string() + "-" + hm::toString(camera) + p.extension().string()))
        .string();
}

} // namespace

int runFitIntrinsic(const QStringList &args)
{
    QCommandLineParser parser;
    parser.addPositionalArgument("DIR...", "Image sets with radial sweeps of an L corner.");
    const QCommandLineOption outOpt("out", "Configuration to write.", "CONFIG.xml");
    const QCommandLineOption configOpt("config", "The robot's current configuration: kept, with "
                                       "the lens of each fitted camera replaced.", "EXISTING.xml");
    const QCommandLineOption exportOpt("export-opencv", "Also write OpenCV FileStorage (one file "
                                       "per camera, -top/-bottom added when both are fitted).",
                                       "FILE.yml");
    const QCommandLineOption cameraOpt("camera", "Fit only this camera: top or bottom (default "
                                       "both that have radial sweeps).", "CAMERA");
    const QCommandLineOption jsonOpt("json", "Print the result as one JSON object.");
    const QCommandLineOption quietOpt("quiet", "No progress on stderr.");
    parser.addOptions({outOpt, configOpt, exportOpt, cameraOpt, jsonOpt, quietOpt});
    int exit = kOk;
    if (!parseCommand(parser, args, "fit intrinsic",
                      "Fit the lens distortion (paper eq. 1, or Brown) from radial sweeps.", exit))
        return exit;
    const QStringList dirs = parser.positionalArguments();
    if (dirs.isEmpty())
        return usage("fit intrinsic", "needs at least one image set folder");
    if (!parser.isSet(outOpt))
        return usage("fit intrinsic", "needs --out CONFIG.xml");

    std::optional<hm::CameraId> only;
    if (parser.isSet(cameraOpt)) {
        const QString c = parser.value(cameraOpt);
        if (c == "top")
            only = hm::CameraId::Top;
        else if (c == "bottom")
            only = hm::CameraId::Bottom;
        else
            return usage("fit intrinsic", "--camera must be top or bottom, got '" + c + "'");
    }
    std::optional<hm::RobotConfig> existing;
    if (parser.isSet(configOpt)) {
        auto c = hm::RobotConfig::read(str(parser.value(configOpt)));
        if (!c)
            return fail("fit intrinsic", qstr(c.message()));
        existing = *c;
    }
    std::vector<std::string> set_dirs;
    for (const QString &d : dirs)
        set_dirs.push_back(str(d));
    Progress progress("fit intrinsic", parser.isSet(quietOpt) || parser.isSet(jsonOpt));
    auto cal = hm::calibrateIntrinsics(set_dirs, existing,
                                       [&](int done, int total) { progress.update(done, total); },
                                       only);
    progress.finish();
    if (!cal)
        return fail("fit intrinsic", qstr(cal.message()));

    const hm::Status saved = cal->config.write(str(parser.value(outOpt)));
    if (!saved)
        return fail("fit intrinsic", qstr(saved.message()));

    QJsonObject cams;
    QJsonObject primary;
    QJsonArray exported;
    for (const hm::CameraIntrinsicResult &r : cal->cameras) {
        const hm::RadialFit &fit = r.choice.chosen;
        QJsonObject o = fitJson(fit);
        o["per_axis"] = fitJson(r.choice.per_axis);
        o["brown"] = fitJson(r.choice.brown);
        o["frames"] = r.frames;
        o["sweeps"] = r.sweeps;
        o["problems"] = strings(r.problems);
        double max_px = 0.0;
        if (auto e = fieldErrorAgainstTruth(set_dirs.front(), r.camera, fit, &max_px)) {
            o["distortion_field_rms_px"] = *e;
            o["distortion_field_max_px"] = max_px;
        }
        if (parser.isSet(exportOpt)) {
            const std::string path = exportPath(str(parser.value(exportOpt)), r.camera,
                                                cal->cameras.size() > 1);
            const hm::Status st = hm::writeOpenCvCalibration(path, fit.cameraModel());
            if (!st)
                return fail("fit intrinsic", qstr(st.message()));
            auto brown = hm::nearestBrown(fit.cameraModel());
            if (brown) {
                o["opencv_brown_approximation_rms_px"] = brown->rms_px;
                o["opencv_brown_approximation_max_px"] = brown->max_px;
            }
            exported.append(qstr(path));
        }
        cams[qstr(hm::toString(r.camera))] = o;
        if (primary.isEmpty())
            primary = o;
    }
    if (parser.isSet(jsonOpt)) {
        QJsonObject out = primary;
        out["camera"] = qstr(hm::toString(cal->cameras.front().camera));
        out["cameras"] = cams;
        out["config"] = parser.value(outOpt);
        out["problems"] = strings(cal->problems);
        if (!exported.isEmpty())
            out["opencv_files"] = exported;
        printJson(out);
        return kOk;
    }
    std::printf("wrote %s\n", qPrintable(parser.value(outOpt)));
    for (const hm::CameraIntrinsicResult &r : cal->cameras) {
        const hm::RadialFit &f = r.choice.chosen;
        // A model that failed (see the warnings) or could not be cross-validated has no held-out RMS.
        auto held = [](const hm::RadialFit &m) {
            return m.cv_rms_px < 0.0 ? std::string("failed") : QString::number(m.cv_rms_px, 'f', 3).toStdString();
        };
        std::printf("%s camera: %s model (held-out RMS %s px; per-axis %s, Brown %s), %d views "
                    "from %d sweep%s\n",
                    hm::toString(r.camera).c_str(), hm::toString(f.model).c_str(), held(f).c_str(),
                    held(r.choice.per_axis).c_str(), held(r.choice.brown).c_str(), f.views, r.sweeps,
                    r.sweeps == 1 ? "" : "s");
        std::printf("  fx %.2f±%.2f fy %.2f±%.2f u0 %.2f±%.2f v0 %.2f±%.2f px\n", f.intrinsics.fx,
                    f.intrinsics_std[0], f.intrinsics.fy, f.intrinsics_std[1], f.intrinsics.u0,
                    f.intrinsics_std[2], f.intrinsics.v0, f.intrinsics_std[3]);
        std::printf("  k_u %.5f±%.5f %.5f±%.5f %.5f±%.5f\n", f.distortion.k_u[0], f.k_u_std[0],
                    f.distortion.k_u[1], f.k_u_std[1], f.distortion.k_u[2], f.k_u_std[2]);
        std::printf("  k_v %.5f±%.5f %.5f±%.5f %.5f±%.5f\n", f.distortion.k_v[0], f.k_v_std[0],
                    f.distortion.k_v[1], f.k_v_std[1], f.distortion.k_v[2], f.k_v_std[2]);
        std::printf("  residual RMS corner %.3f px, arms %.3f px (noise predicts %.3f); condition %.3g; "
                    "alternation %d iterations, LM %d iterations, gain %.3f; coverage %.2f\n",
                    f.rms_px, f.arm_rms_px, f.expected_rms_px, f.condition_number,
                    f.alternation_iterations, f.lm_iterations, f.lm_gain, f.coverage.score);
        for (const auto &w : f.warnings)
            std::printf("  warning: %s\n", w.c_str());
        for (const auto &p : r.problems)
            std::printf("  problem: %s\n", p.c_str());
    }
    for (const auto &p : cal->problems)
        std::printf("problem: %s\n", p.c_str());
    return kOk;
}

} // namespace hmcli
