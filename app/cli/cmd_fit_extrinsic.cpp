// hmanager-cli fit extrinsic DIR... --out CONFIG.xml [--config EXISTING.xml] [--json]
#include "cli_common.h"
#include "extrinsic_json.h"

#include "hm/core/extrinsic_calibration.h"
#include "hm/core/pitch_profile.h"
#include "hm/core/profile_plot.h"
#include "hm/core/sim_truth.h"
#include "hm/core/units.h"

#include <QJsonArray>

#include <opencv2/imgcodecs.hpp>

#include <array>
#include <cmath>
#include <cstdio>
#include <filesystem>

namespace hmcli {

namespace {

QJsonObject profileJson(const hm::PitchProfile &p)
{
    QJsonObject o;
    o["form"] = qstr(hm::toString(p.form));
    o["degree"] = p.degree;
    QJsonArray c, e;
    for (double v : p.coefficients)
        c.append(v);
    for (double v : p.std_errors)
        e.append(v);
    o["coefficients"] = c;
    o["std_errors"] = e;
    o["centre_rad"] = p.centre_rad;
    o["scale_rad"] = p.scale_rad;
    o["valid_min_rad"] = p.min_alpha_rad;
    o["valid_max_rad"] = p.max_alpha_rad;
    o["rms_residual_mm"] = p.rms_residual_mm;
    o["points"] = p.points;
    o["outliers"] = p.outliers;
    return o;
}

// For simulated sets only, after the fit: how far the result is from the hidden truth.
QJsonObject truthCheck(const std::string &set_dir, const hm::ExtrinsicCalibration &cal)
{
    QJsonObject o;
    const auto path = std::filesystem::path(set_dir) / "truth.xml";
    if (!std::filesystem::exists(path))
        return o;
    auto truth = hm::readTruth(path.string());
    if (!truth)
        return o;
    const hm::SimTruth &t = *truth;
    // The lens each fit saw, and how far it turns the image centre's ray from the true lens: the
    // profile and the offset take that part up, so it is given beside their errors.
    std::array<Eigen::Vector2d, 2> lens_error;
    for (hm::CameraId cam : {hm::CameraId::Bottom, hm::CameraId::Top}) {
        const hm::Intrinsics &truth_in = t.camera(cam).intrinsics;
        const hm::CameraModel lens = hm::configuredLens(&cal.config, cam, truth_in.width, truth_in.height);
        lens_error[cam == hm::CameraId::Top] =
            t.lensAngleErrorRad(cam, lens, {0.5 * truth_in.width, 0.5 * truth_in.height});
        if (const auto &l = cal.config.camera(cam).lens) {
            // The fy in use (the sweep's where it refined it) and the intrinsic fit's.
            o[qstr(hm::toString(cam)) + "_lens_fy_error_px"] = l->inUse().fy - truth_in.fy;
            o[qstr(hm::toString(cam)) + "_intrinsic_fit_fy_error_px"] = l->intrinsics.fy - truth_in.fy;
        }
    }
    for (hm::CameraId cam : {hm::CameraId::Bottom, hm::CameraId::Top}) {
        const auto &p = cam == hm::CameraId::Top ? cal.fit.top_angle : cal.fit.bottom_angle;
        if (!p)
            continue;
        const double lens_pitch = lens_error[cam == hm::CameraId::Top].y();
        double worst = 0.0, worst_ray = 0.0, worst_z = 0.0;
        for (double q = p->min_alpha_rad; q <= p->max_alpha_rad; q += hm::degToRad(0.25)) {
            const double e = hm::evaluateProfilePolynomial(*p, q) - t.trueCorrectionRad(cam, q);
            worst = std::max(worst, std::abs(e));
            worst_ray = std::max(worst_ray, std::abs(e + lens_pitch));
            const double sd = hm::angleProfileStdRad(cal.fit, cam, q);
            if (sd > 0.0)
                worst_z = std::max(worst_z, std::abs(e) / sd);
        }
        const QString name = qstr(hm::toString(cam));
        o[name + "_profile_max_error_deg"] = hm::radToDeg(worst);
        // The image centre's ray, lens and profile together, against the true one.
        o[name + "_centre_ray_max_error_deg"] = hm::radToDeg(worst_ray);
        o[name + "_lens_centre_pitch_error_deg"] = hm::radToDeg(lens_pitch);
        // The largest error in standard errors over the range: honest errors keep it near 2-3.
        o[name + "_profile_max_z"] = worst_z;
        const std::size_t c = cam == hm::CameraId::Top ? 1 : 0;
        if (cal.fit.mount_roll_std_rad[c] > 0.0) {
            const double roll_error = cal.fit.mount_roll_rad[c] - t.mountError(cam).roll_rad;
            o[name + "_mount_roll_error_deg"] = hm::radToDeg(roll_error);
            o[name + "_mount_roll_z"] = roll_error / cal.fit.mount_roll_std_rad[c];
        }
        if (cal.fit.mount_tilt_std_rad[c] > 0.0) {
            const double tilt_error = cal.fit.mount_tilt_rad[c] - t.mountError(cam).tilt_rad;
            o[name + "_mount_tilt_error_deg"] = hm::radToDeg(tilt_error);
        }
        if (cal.fit.mount_yaw_std_rad[c] > 0.0) { // the top camera's, relative to the bottom's
            const double truth_yaw = t.mountError(cam).yaw_rad - t.mountError(hm::CameraId::Bottom).yaw_rad;
            o[name + "_mount_yaw_error_deg"] = hm::radToDeg(cal.fit.mount_yaw_rad[c] - truth_yaw);
            o[name + "_mount_yaw_z"] = (cal.fit.mount_yaw_rad[c] - truth_yaw) / cal.fit.mount_yaw_std_rad[c];
        }
    }
    if (cal.config.offset) {
        const double true_pitch = t.offsetPitchRad();
        // The yaw difference a perfect loop reaches with the mark centred in each camera (the
        // mounts' yaw difference, scaled by how the head's pitch there turns each mount's yaw).
        double true_yaw = t.bottom.mount.yaw_rad - t.top.mount.yaw_rad;
        if (cal.offset)
            true_yaw = t.offsetYawRad(cal.offset->centred_readings[0], cal.offset->centred_readings[1]);
        o["offset_pitch_error_deg"] = hm::radToDeg(cal.config.offset->pitch_rad - true_pitch);
        o["offset_yaw_error_deg"] = hm::radToDeg(cal.config.offset->yaw_rad - true_yaw);
        if (cal.config.offset->pitch_std_rad > 0.0)
            o["offset_pitch_z"] = (cal.config.offset->pitch_rad - true_pitch) / cal.config.offset->pitch_std_rad;
        if (cal.config.offset->yaw_std_rad > 0.0)
            o["offset_yaw_z"] = (cal.config.offset->yaw_rad - true_yaw) / cal.config.offset->yaw_std_rad;
        // What a perfect centring loop measures through these lenses: each camera's tilt comes
        // out less its lens's pitch error at the centre, its yaw plus its lens's yaw error.
        o["offset_pitch_error_through_lens_deg"] = hm::radToDeg(
            cal.config.offset->pitch_rad - (true_pitch - lens_error[0].y() + lens_error[1].y()));
        o["offset_yaw_error_through_lens_deg"] = hm::radToDeg(
            cal.config.offset->yaw_rad - (true_yaw + lens_error[0].x() - lens_error[1].x()));
    }
    const hm::Placement &pl = cal.fit.placements.front();
    o["placement_error_mm"] = std::hypot(pl.x_mm - t.placement.x_mm, pl.y_mm - t.placement.y_mm);
    o["heading_error_deg"] = hm::radToDeg(
        std::remainder(pl.heading_rad - (t.placement.heading_rad + t.yaw_error_rad), 2 * hm::kPi));
    o["height_offset_error_mm"] =
        cal.fit.height_offset_mm - (t.neck_height_mm - t.nominal_geometry.neck_height_mm);
    return o;
}

} // namespace

void printExtrinsicSummary(const hm::ExtrinsicCalibration &cal)
{
    const hm::ExtrinsicFit &f = cal.fit;
    const hm::Placement &pl = f.placements.front();
    std::printf("pitch profile: %s%s (cross-validated), correction %.3f deg at mid-range\n",
                hm::toString(f.form).c_str(), hm::profileDegrees(f).c_str(),
                hm::radToDeg(cal.pitch_bias_rad));
    if (!f.placement_std.empty()) {
        const auto &sd = f.placement_std.front();
        std::printf("placement: x %.1f +- %.1f mm, y %.1f +- %.1f mm, heading %.2f +- %.2f deg; "
                    "camera height offset %.1f +- %.1f mm\n",
                    pl.x_mm, sd[0], pl.y_mm, sd[1], hm::radToDeg(pl.heading_rad),
                    hm::radToDeg(sd[2]), f.height_offset_mm, f.height_offset_std_mm);
    } else {
        std::printf("placement: x %.1f mm, y %.1f mm, heading %.2f deg; camera height offset %.1f mm\n",
                    pl.x_mm, pl.y_mm, hm::radToDeg(pl.heading_rad), f.height_offset_mm);
    }
    {
        std::string mount;
        char buf[96];
        for (hm::CameraId cam : {hm::CameraId::Bottom, hm::CameraId::Top}) {
            const std::size_t c = cam == hm::CameraId::Top ? 1 : 0;
            if (!(f.mount_roll_std_rad[c] > 0.0))
                continue;
            std::snprintf(buf, sizeof buf, "%s%s roll %.2f +- %.2f deg", mount.empty() ? "" : ", ",
                          hm::toString(cam).c_str(), hm::radToDeg(f.mount_roll_rad[c]),
                          hm::radToDeg(f.mount_roll_std_rad[c]));
            mount += buf;
            if (f.mount_yaw_std_rad[c] > 0.0) {
                std::snprintf(buf, sizeof buf, ", yaw %.2f +- %.2f deg", hm::radToDeg(f.mount_yaw_rad[c]),
                              hm::radToDeg(f.mount_yaw_std_rad[c]));
                mount += buf;
            }
            if (f.mount_tilt_std_rad[c] > 0.0) {
                std::snprintf(buf, sizeof buf, ", tilt %.2f +- %.2f deg", hm::radToDeg(f.mount_tilt_rad[c]),
                              hm::radToDeg(f.mount_tilt_std_rad[c]));
                mount += buf;
            }
        }
        if (!mount.empty())
            std::printf("camera mounts beyond nominal: %s (the bottom camera's yaw is in the heading)\n",
                        mount.c_str());
    }
    for (hm::CameraId cam : {hm::CameraId::Bottom, hm::CameraId::Top}) {
        const std::size_t c = cam == hm::CameraId::Top ? 1 : 0;
        const auto &l = cal.config.camera(cam).lens;
        if (!l || !l->sweep_fy)
            continue;
        std::printf("%s lens fy: %.2f +- %.2f px with the sweep's (the intrinsic fit's %.2f +- %.2f; the sweep "
                    "alone %+.2f +- %.2f px from it)\n",
                    hm::toString(cam).c_str(), l->sweep_fy->fy_px, l->sweep_fy->fy_std_px, l->intrinsics.fy,
                    l->intrinsics_std[1], f.lens_fy_sweep_px[c], f.lens_fy_sweep_std_px[c]);
    }
    if (cal.config.offset)
        std::printf("top/bottom offset: pitch %.3f +- %.3f deg, yaw %.3f +- %.3f deg\n",
                    hm::radToDeg(cal.config.offset->pitch_rad),
                    hm::radToDeg(cal.config.offset->pitch_std_rad),
                    hm::radToDeg(cal.config.offset->yaw_rad),
                    hm::radToDeg(cal.config.offset->yaw_std_rad));
    else
        std::printf("top/bottom offset: not measured (see the warnings)\n");
    std::printf("residuals: %.1f mm RMS over %d points, %d outliers\n", f.rms_residual_mm,
                f.points, f.outliers);
    for (hm::CameraId cam : {hm::CameraId::Bottom, hm::CameraId::Top})
        if (const auto w = hm::angleProfileWorstStd(f, cam)) {
            std::printf("%s pitch correction: known to +- %.3f deg at worst (one standard error, at %.1f deg of "
                        "head pitch)",
                        hm::toString(cam).c_str(), hm::radToDeg(w->max_std_rad), hm::radToDeg(w->at_reading_rad));
            if (const auto l = hm::angleProfileLensWorstStd(f, cam); l && l->max_std_rad > 0.0)
                std::printf("; the lens's part up to +- %.3f deg", hm::radToDeg(l->max_std_rad));
            if (const auto m = hm::angleProfileMountWorstStd(f, cam); m && m->max_std_rad > 0.0)
                std::printf("; the mounts' up to +- %.3f deg", hm::radToDeg(m->max_std_rad));
            std::printf("\n");
        }
    std::printf("%s\n", f.stop_reason.c_str());
    for (const std::string &w : cal.warnings)
        std::printf("warning: %s\n", w.c_str());
}

QJsonObject extrinsicCalibrationJson(const hm::ExtrinsicCalibration &calibration)
{
    const hm::ExtrinsicFit &f = calibration.fit;
    const hm::Placement &pl = f.placements.front();
    QJsonObject o;
    o["pitch_bias_deg"] = hm::radToDeg(calibration.pitch_bias_rad);
    if (calibration.config.offset) {
        o["offset_pitch_deg"] = hm::radToDeg(calibration.config.offset->pitch_rad);
        o["offset_yaw_deg"] = hm::radToDeg(calibration.config.offset->yaw_rad);
        o["offset_pitch_std_deg"] = hm::radToDeg(calibration.config.offset->pitch_std_rad);
        o["offset_yaw_std_deg"] = hm::radToDeg(calibration.config.offset->yaw_std_rad);
    } else {
        // Neither the offset frames nor the sweep gave it (the warnings say why).
        o["offset_pitch_deg"] = QJsonValue::Null;
        o["offset_yaw_deg"] = QJsonValue::Null;
    }
    if (f.offset_pitch_rad)
        o["sweep_offset_pitch_deg"] = hm::radToDeg(*f.offset_pitch_rad);
    QJsonObject p = placementJson(pl);
    if (!f.placement_std.empty()) {
        p["x_std_mm"] = f.placement_std.front()[0];
        p["y_std_mm"] = f.placement_std.front()[1];
        p["heading_std_deg"] = hm::radToDeg(f.placement_std.front()[2]);
    }
    o["placement"] = p;
    o["form"] = qstr(hm::toString(f.form));
    o["degree"] = f.degree;
    o["rms_residual_mm"] = f.rms_residual_mm;
    o["rms_residual_deg"] = hm::radToDeg(f.rms_residual_rad);
    o["points"] = f.points;
    o["outliers"] = f.outliers;
    o["crowded_points"] = f.crowded_points;
    o["height_offset_mm"] = f.height_offset_mm;
    o["height_offset_std_mm"] = f.height_offset_std_mm;
    {
        QJsonObject mounts;
        for (hm::CameraId cam : {hm::CameraId::Bottom, hm::CameraId::Top}) {
            const std::size_t c = cam == hm::CameraId::Top ? 1 : 0;
            if (!(f.mount_roll_std_rad[c] > 0.0))
                continue;
            QJsonObject m;
            m["roll_deg"] = hm::radToDeg(f.mount_roll_rad[c]);
            m["roll_std_deg"] = hm::radToDeg(f.mount_roll_std_rad[c]);
            if (f.mount_yaw_std_rad[c] > 0.0) { // the bottom camera's yaw is in the heading
                m["yaw_deg"] = hm::radToDeg(f.mount_yaw_rad[c]);
                m["yaw_std_deg"] = hm::radToDeg(f.mount_yaw_std_rad[c]);
            }
            if (f.mount_tilt_std_rad[c] > 0.0) {
                m["tilt_deg"] = hm::radToDeg(f.mount_tilt_rad[c]);
                m["tilt_std_deg"] = hm::radToDeg(f.mount_tilt_std_rad[c]);
            }
            mounts[qstr(hm::toString(cam))] = m;
        }
        o["camera_mounts"] = mounts;
    }
    {
        QJsonObject lenses;
        for (hm::CameraId cam : {hm::CameraId::Bottom, hm::CameraId::Top}) {
            const std::size_t c = cam == hm::CameraId::Top ? 1 : 0;
            if (!(f.lens_fy_std_px[c] > 0.0))
                continue;
            QJsonObject l;
            l["sweep_fy_shift_px"] = f.lens_fy_sweep_px[c];
            l["sweep_fy_shift_std_px"] = f.lens_fy_sweep_std_px[c];
            l["sweep_fy_shift_frames_std_px"] = f.lens_fy_sweep_frames_std_px[c];
            l["fy_shift_px"] = f.lens_fy_px[c];
            l["fy_shift_std_px"] = f.lens_fy_std_px[c];
            lenses[qstr(hm::toString(cam))] = l;
        }
        if (f.lens_fy_sweep_cov_px2 != 0.0)
            lenses["sweep_fy_correlation"] =
                f.lens_fy_sweep_cov_px2 / (f.lens_fy_sweep_std_px[0] * f.lens_fy_sweep_std_px[1]);
        o["lens_fy"] = lenses;
    }
    o["condition_number"] = f.condition_number;
    o["stop_reason"] = qstr(f.stop_reason);
    QJsonArray cands;
    for (const hm::ProfileCandidate &c : f.candidates) {
        QJsonObject co;
        co["form"] = qstr(hm::toString(c.form));
        co["degree"] = c.degree;
        co["cv_mean_pct"] = c.cv_mean_pct;
        co["cv_max_pct"] = c.cv_max_pct;
        if (c.cv_rms_deg[0] >= 0.0)
            co["cv_rms_deg_bottom"] = c.cv_rms_deg[0];
        if (c.cv_rms_deg[1] >= 0.0)
            co["cv_rms_deg_top"] = c.cv_rms_deg[1];
        cands.append(co);
    }
    o["cross_validation"] = cands;
    QJsonObject profiles;
    // The angle correction's largest standard error over the swept range, and where.
    auto withWorstStd = [&](QJsonObject o, hm::CameraId cam) {
        if (const auto w = hm::angleProfileWorstStd(f, cam)) {
            o["std_max_deg"] = hm::radToDeg(w->max_std_rad);
            o["std_max_at_deg"] = hm::radToDeg(w->at_reading_rad);
        }
        if (const auto l = hm::angleProfileLensWorstStd(f, cam)) {
            // What the lens's fy, v0 and u0 errors alone put in (0 for a lens taken as exact).
            o["lens_std_max_deg"] = hm::radToDeg(l->max_std_rad);
        }
        if (const auto m = hm::angleProfileMountWorstStd(f, cam)) {
            // What the mounts' tilt and the bottom camera's yaw, which the model leaves out, put in.
            o["mount_std_max_deg"] = hm::radToDeg(m->max_std_rad);
        }
        return o;
    };
    if (f.bottom_angle)
        profiles["bottom_angle_correction"] = withWorstStd(profileJson(*f.bottom_angle), hm::CameraId::Bottom);
    if (f.top_angle)
        profiles["top_angle_correction"] = withWorstStd(profileJson(*f.top_angle), hm::CameraId::Top);
    if (f.bottom_polynomial)
        profiles["bottom_polynomial"] = profileJson(*f.bottom_polynomial);
    if (f.top_polynomial)
        profiles["top_polynomial"] = profileJson(*f.top_polynomial);
    o["profiles"] = profiles;
    QJsonArray warnings;
    for (const std::string &w : calibration.warnings)
        warnings.append(qstr(w));
    o["warnings"] = warnings;
    return o;
}

int runFitExtrinsic(const QStringList &args)
{
    QCommandLineParser parser;
    parser.addPositionalArgument("DIR...", "Image sets: pitch sweeps and offset frames.");
    const QCommandLineOption outOpt("out", "Configuration to write.", "CONFIG.xml");
    const QCommandLineOption configOpt("config", "The robot's current configuration: its lens "
                                                 "calibrations are used and its other parts kept.",
                                       "EXISTING.xml");
    const QCommandLineOption degreeOpt("degree", "Force the profile degree (default: chosen by "
                                                 "cross-validation).", "N");
    const QCommandLineOption formOpt("form", "Force the form: angle-correction or polynomial.", "FORM");
    const QCommandLineOption jsonOpt("json", "Print the result as one JSON object.");
    const QCommandLineOption quietOpt("quiet", "No progress output.");
    const QCommandLineOption plotOpt("plot-dir", "Write the paper's Fig. 4 (profile and its error) "
                                                 "per camera as PNG into DIR.", "DIR");
    parser.addOptions({outOpt, configOpt, degreeOpt, formOpt, jsonOpt, quietOpt, plotOpt});
    int exit = kOk;
    if (!parseCommand(parser, args, "fit extrinsic",
                      "Fit the pitch profile, the placement and the top/bottom offset.", exit))
        return exit;
    const QStringList dirs = parser.positionalArguments();
    if (dirs.isEmpty())
        return usage("fit extrinsic", "give at least one image set folder");
    if (!parser.isSet(outOpt))
        return usage("fit extrinsic", "--out CONFIG.xml is required");

    hm::ExtrinsicRunOptions options;
    options.tool_version = HM_VERSION;
    if (parser.isSet(degreeOpt)) {
        bool ok = false;
        const int d = parser.value(degreeOpt).toInt(&ok);
        if (!ok || d < 0 || d > 8)
            return usage("fit extrinsic", "--degree needs 0..8, got '" + parser.value(degreeOpt) + "'");
        options.fit.degree = d;
    }
    if (parser.isSet(formOpt)) {
        auto f = hm::pitchProfileFormFromString(str(parser.value(formOpt)));
        if (!f)
            return usage("fit extrinsic", "unknown form '" + parser.value(formOpt) +
                                              "' (angle-correction, polynomial)");
        options.fit.form = *f;
    }
    std::optional<hm::RobotConfig> existing;
    if (parser.isSet(configOpt)) {
        auto c = hm::RobotConfig::read(str(parser.value(configOpt)));
        if (!c)
            return fail("fit extrinsic", qstr(c.message()));
        existing = *c;
    }
    Progress progress("fit extrinsic", parser.isSet(quietOpt));
    options.progress = [&progress](const std::string &, int done, int total) {
        progress.update(done, total);
    };
    std::vector<std::string> paths;
    for (const QString &d : dirs)
        paths.push_back(str(d));
    auto cal = hm::calibrateExtrinsicFromSets(paths, existing ? &*existing : nullptr, options);
    progress.finish();
    if (!cal)
        return fail("fit extrinsic", qstr(cal.message()));
    if (parser.isSet(plotOpt)) {
        const std::filesystem::path dir = str(parser.value(plotOpt));
        std::error_code ec;
        std::filesystem::create_directories(dir, ec);
        for (hm::CameraId cam : {hm::CameraId::Bottom, hm::CameraId::Top}) {
            const auto file = dir / ("pitch-profile-" + hm::toString(cam) + ".png");
            if (!cv::imwrite(file.string(), hm::plotPitchProfile(cal->fit, cam)))
                return fail("fit extrinsic", "cannot write " + qstr(file.string()));
        }
    }
    const hm::Status saved = cal->config.write(str(parser.value(outOpt)));
    if (!saved)
        return fail("fit extrinsic", qstr(saved.message()));

    if (parser.isSet(jsonOpt)) {
        QJsonObject o = extrinsicCalibrationJson(*cal);
        o["config"] = parser.value(outOpt);
        const QJsonObject truth = truthCheck(paths.front(), *cal);
        if (!truth.isEmpty())
            o["truth_check"] = truth;
        printJson(o);
    } else {
        std::printf("wrote %s\n", qPrintable(parser.value(outOpt)));
        printExtrinsicSummary(*cal);
    }
    return kOk;
}

} // namespace hmcli
