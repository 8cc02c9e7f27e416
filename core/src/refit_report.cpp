#include "hm/core/refit_report.h"

#include "hm/core/intrinsic_plot.h"
#include "hm/core/profile_plot.h"
#include "hm/core/units.h"

#include <opencv2/imgcodecs.hpp>

#include <cmath>
#include <cstdio>
#include <sstream>

namespace hm {

std::string base64Encode(const unsigned char *data, std::size_t size)
{
    static const char *kAlphabet = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
    std::string out;
    out.reserve((size + 2) / 3 * 4);
    for (std::size_t i = 0; i < size; i += 3) {
        const unsigned b0 = data[i];
        const unsigned b1 = i + 1 < size ? data[i + 1] : 0u;
        const unsigned b2 = i + 2 < size ? data[i + 2] : 0u;
        const unsigned triple = (b0 << 16) | (b1 << 8) | b2;
        out += kAlphabet[(triple >> 18) & 63];
        out += kAlphabet[(triple >> 12) & 63];
        out += i + 1 < size ? kAlphabet[(triple >> 6) & 63] : '=';
        out += i + 2 < size ? kAlphabet[triple & 63] : '=';
    }
    return out;
}

std::string htmlEscape(const std::string &text)
{
    std::string out;
    out.reserve(text.size());
    for (char c : text) {
        switch (c) {
        case '&': out += "&amp;"; break;
        case '<': out += "&lt;"; break;
        case '>': out += "&gt;"; break;
        case '"': out += "&quot;"; break;
        default: out += c;
        }
    }
    return out;
}

namespace {

std::string fmt(const char *format, double v)
{
    char buf[64];
    std::snprintf(buf, sizeof buf, format, v);
    return buf;
}

std::string pm(double v, double s, const char *format = "%.3f")
{
    return fmt(format, v) + " &plusmn; " + fmt(format, s);
}

std::string image(const cv::Mat &img, const std::string &alt)
{
    std::vector<unsigned char> png;
    if (img.empty() || !cv::imencode(".png", img, png))
        return "<p class=\"warn\">(figure could not be drawn: " + htmlEscape(alt) + ")</p>\n";
    return "<figure><img alt=\"" + htmlEscape(alt) + "\" src=\"data:image/png;base64," +
           base64Encode(png.data(), png.size()) + "\"><figcaption>" + htmlEscape(alt) +
           "</figcaption></figure>\n";
}

void profileTable(std::ostringstream &h, const std::string &title, const PitchProfile &p)
{
    const bool angle = p.form == PitchProfile::Form::AngleCorrection;
    h << "<h4>" << htmlEscape(title) << ": " << htmlEscape(toString(p.form)) << ", degree "
      << p.degree << "</h4>\n<table><tr><th>term</th><th>coefficient</th><th>standard error</th></tr>\n";
    for (std::size_t j = 0; j < p.coefficients.size(); ++j) {
        const double c = angle ? radToDeg(p.coefficients[j]) : p.coefficients[j];
        const double e = j < p.std_errors.size() ? (angle ? radToDeg(p.std_errors[j]) : p.std_errors[j]) : 0.0;
        h << "<tr><td>c" << j << (angle ? " (deg)" : " (mm)") << "</td><td>" << fmt("%.5f", c)
          << "</td><td>" << fmt("%.5f", e) << "</td></tr>\n";
    }
    h << "</table>\n<p>argument t = (" << (angle ? "reading" : "alpha") << " &minus; "
      << fmt("%.2f", radToDeg(p.centre_rad)) << "&deg;) / " << fmt("%.2f", radToDeg(p.scale_rad))
      << "&deg;; valid " << fmt("%.1f", radToDeg(p.min_alpha_rad)) << "&deg; to "
      << fmt("%.1f", radToDeg(p.max_alpha_rad)) << "&deg;; " << p.points << " points, " << p.outliers
      << " outliers, RMS " << fmt("%.1f", p.rms_residual_mm) << " mm";
    if (angle)
        h << "; camera height offset " << fmt("%.1f", p.height_offset_mm) << " mm";
    h << "</p>\n";
}

void extrinsicSection(std::ostringstream &h, const ExtrinsicCalibration &cal)
{
    const ExtrinsicFit &f = cal.fit;
    h << "<h2>Extrinsic adjust: pitch profile, placement, top/bottom offset</h2>\n<table>\n";
    h << "<tr><td>chosen form</td><td>" << htmlEscape(toString(f.form) + profileDegrees(f))
      << " (cross-validated)</td></tr>\n";
    h << "<tr><td>correction at mid-range</td><td>" << fmt("%.3f", radToDeg(cal.pitch_bias_rad))
      << "&deg;</td></tr>\n";
    for (std::size_t k = 0; k < f.placements.size(); ++k) {
        const Placement &p = f.placements[k];
        h << "<tr><td>placement (sweep " << k + 1 << ")</td><td>x " << fmt("%.1f", p.x_mm) << " mm, y "
          << fmt("%.1f", p.y_mm) << " mm, heading " << fmt("%.2f", radToDeg(p.heading_rad))
          << "&deg;</td></tr>\n";
    }
    h << "<tr><td>camera height offset</td><td>" << fmt("%.1f", f.height_offset_mm) << " mm</td></tr>\n";
    for (CameraId cam : {CameraId::Bottom, CameraId::Top}) {
        const std::optional<LensCalibration> &l = cal.config.camera(cam).lens;
        if (!l || !l->sweep_fy)
            continue;
        const std::size_t c = cam == CameraId::Top ? 1 : 0;
        h << "<tr><td>" << toString(cam) << " lens fy with the sweep's</td><td>"
          << pm(l->sweep_fy->fy_px, l->sweep_fy->fy_std_px, "%.2f") << " px (the intrinsic fit's "
          << pm(l->intrinsics.fy, l->intrinsics_std[1], "%.2f") << ", the sweep alone "
          << pm(l->intrinsics.fy + f.lens_fy_sweep_px[c], f.lens_fy_sweep_std_px[c], "%.2f") << ")</td></tr>\n";
    }
    if (cal.config.offset) {
        const CameraOffset &o = *cal.config.offset;
        h << "<tr><td>top/bottom offset pitch</td><td>" << pm(radToDeg(o.pitch_rad), radToDeg(o.pitch_std_rad))
          << "&deg;</td></tr>\n<tr><td>top/bottom offset yaw</td><td>"
          << pm(radToDeg(o.yaw_rad), radToDeg(o.yaw_std_rad)) << "&deg; (" << o.samples
          << " samples)</td></tr>\n";
    }
    h << "<tr><td>residuals</td><td>" << fmt("%.1f", f.rms_residual_mm) << " mm RMS ("
      << fmt("%.3f", radToDeg(f.rms_residual_rad)) << "&deg;) over " << f.points << " points, "
      << f.outliers << " outliers</td></tr>\n";
    h << "<tr><td>condition number</td><td>" << fmt("%.3g", f.condition_number) << "</td></tr>\n";
    h << "<tr><td>stopped because</td><td>" << htmlEscape(f.stop_reason) << "</td></tr>\n</table>\n";
    if (!f.candidates.empty()) {
        // The angle form's degree is chosen per camera, the lowest held-out angle residual; the
        // forms compete on the percent error.
        h << "<h3>Cross-validation (held-out frames)</h3>\n<table><tr><th>form</th><th>degree</th>"
             "<th>mean error %</th><th>max error %</th><th>bottom RMS &deg;</th><th>top RMS &deg;</th></tr>\n";
        auto chosenFor = [&](const ProfileCandidate &c, CameraId cam) {
            const auto &p = cam == CameraId::Top ? f.top : f.bottom;
            return c.form == f.form && p && p->degree == c.degree;
        };
        auto rms = [](double v) { return v >= 0.0 ? fmt("%.3f", v) : std::string("&ndash;"); };
        for (const ProfileCandidate &c : f.candidates) {
            const bool chosen = chosenFor(c, CameraId::Bottom) || chosenFor(c, CameraId::Top);
            h << "<tr" << (chosen ? " class=\"chosen\"" : "") << "><td>" << htmlEscape(toString(c.form))
              << "</td><td>" << c.degree << "</td><td>" << fmt("%.2f", c.cv_mean_pct) << "</td><td>"
              << fmt("%.2f", c.cv_max_pct) << "</td><td>" << rms(c.cv_rms_deg[0]) << "</td><td>"
              << rms(c.cv_rms_deg[1]) << "</td></tr>\n";
        }
        h << "</table>\n";
    }
    for (CameraId cam : {CameraId::Bottom, CameraId::Top}) {
        const auto &p = cam == CameraId::Top ? f.top : f.bottom;
        if (!p)
            continue;
        h << "<h3>" << toString(cam) << " camera</h3>\n";
        profileTable(h, "profile", *p);
        h << image(plotPitchProfile(f, cam), toString(cam) +
                   " camera: ground distance against equivalent angle (a), error of the fit (b)");
    }
}

void intrinsicSection(std::ostringstream &h, const IntrinsicCalibration &cal)
{
    h << "<h2>Intrinsic adjust: lens distortion from L-corner sweeps</h2>\n";
    for (const CameraIntrinsicResult &r : cal.cameras) {
        const RadialFit &f = r.choice.chosen;
        h << "<h3>" << toString(r.camera) << " camera: " << htmlEscape(toString(f.model))
          << " model</h3>\n<table>\n";
        h << "<tr><td>held-out RMS</td><td>" << fmt("%.3f", f.cv_rms_px) << " px (per-axis "
          << fmt("%.3f", r.choice.per_axis.cv_rms_px) << ", Brown " << fmt("%.3f", r.choice.brown.cv_rms_px)
          << ")</td></tr>\n";
        const char *names[4] = {"fx", "fy", "u0", "v0"};
        const double vals[4] = {f.intrinsics.fx, f.intrinsics.fy, f.intrinsics.u0, f.intrinsics.v0};
        for (int i = 0; i < 4; ++i)
            h << "<tr><td>" << names[i] << "</td><td>" << pm(vals[i], f.intrinsics_std[std::size_t(i)], "%.2f")
              << " px</td></tr>\n";
        const bool per_axis = f.model == DistortionModel::PerAxisRadial;
        for (std::size_t i = 0; i < 3; ++i) {
            h << "<tr><td>" << (per_axis ? "k_u" : "k") << i + 1 << "</td><td>"
              << pm(f.distortion.k_u[i], f.k_u_std[i], "%.5f") << "</td></tr>\n";
            if (per_axis)
                h << "<tr><td>k_v" << i + 1 << "</td><td>" << pm(f.distortion.k_v[i], f.k_v_std[i], "%.5f")
                  << "</td></tr>\n";
        }
        h << "<tr><td>residual RMS</td><td>corner " << fmt("%.3f", f.rms_px) << " px, arms "
          << fmt("%.3f", f.arm_rms_px) << " px (the noise predicts " << fmt("%.3f", f.expected_rms_px)
          << ")</td></tr>\n";
        h << "<tr><td>views / coverage</td><td>" << f.views << " views of " << r.frames
          << " frames, coverage " << fmt("%.2f", f.coverage.score) << ", outermost radius "
          << fmt("%.2f", f.coverage.max_radius_fraction) << " of the corner's</td></tr>\n";
        h << "<tr><td>solver</td><td>alternation " << f.alternation_iterations << " iterations, LM "
          << f.lm_iterations << " iterations (gain " << fmt("%.3f", f.lm_gain) << "), condition "
          << fmt("%.3g", f.condition_number) << "; " << htmlEscape(f.stop_reason) << "</td></tr>\n</table>\n";
        h << image(plotDistortionField(f.cameraModel(), toString(r.camera) + " camera, fitted lens"),
                   toString(r.camera) + " camera: the distortion over the image");
        h << image(plotRadialResiduals(f), toString(r.camera) + " camera: residuals by radius");
    }
}

void evaluationSection(std::ostringstream &h, const DistanceEvaluation &ev)
{
    h << "<h2>Distance evaluation (paper Fig. 7), " << ev.frames << " validation frames</h2>\n";
    h << "<p>Overall: raw mean " << fmt("%.2f", ev.raw_mean_pct) << " %, max " << fmt("%.2f", ev.raw_max_pct)
      << " %; adjusted mean " << fmt("%.2f", ev.adjusted_mean_pct) << " %, max "
      << fmt("%.2f", ev.adjusted_max_pct) << " % over " << ev.samples.size() << " samples.</p>\n";
    h << "<table><tr><th>distance mm</th><th>position</th><th>samples</th><th>raw mean %</th>"
         "<th>raw max %</th><th>adjusted mean %</th><th>adjusted max %</th></tr>\n";
    for (const DistanceBin &b : ev.bins)
        h << "<tr><td>" << fmt("%.0f", b.distance_mm) << "</td><td>" << toString(b.position) << "</td><td>"
          << b.samples << "</td><td>" << fmt("%.2f", b.raw_mean_pct) << "</td><td>" << fmt("%.2f", b.raw_max_pct)
          << "</td><td>" << fmt("%.2f", b.adjusted_mean_pct) << "</td><td>" << fmt("%.2f", b.adjusted_max_pct)
          << "</td></tr>\n";
    h << "</table>\n";
}

void colourSection(std::ostringstream &h, const ColourStatistics &c)
{
    h << "<h2>Colour table on " << c.frames << " frames</h2>\n<table><tr><th>class</th><th>share %</th></tr>\n";
    for (const ColourStatistics::ClassShare &s : c.classes)
        h << "<tr><td>" << htmlEscape(s.name) << "</td><td>" << fmt("%.2f", 100.0 * s.share) << "</td></tr>\n";
    h << "</table>\n<p>Worst frame: " << htmlEscape(c.worst_frame) << " with "
      << fmt("%.1f", 100.0 * c.worst_frame_unknown_share) << " % unknown.</p>\n";
}

void comparisonSection(std::ostringstream &h, const RobotConfig &now, const ReportOptions &o)
{
    const ConfigComparison cmp = compareConfigs(*o.against, now);
    const auto moved = cmp.moved(o.moved_threshold);
    h << "<h2>Against " << htmlEscape(o.against_name) << "</h2>\n<p>" << moved.size() << " of "
      << cmp.values.size() << " values moved by more than " << fmt("%.0f", o.moved_threshold)
      << " combined standard errors.</p>\n";
    h << "<table><tr><th>value</th><th>before</th><th>now</th><th>change</th><th>&sigma; of change</th>"
         "<th>change / &sigma;</th></tr>\n";
    for (const ValueChange &v : cmp.values) {
        const auto z = v.zScore();
        const bool m = z && *z > o.moved_threshold;
        h << "<tr" << (m ? " class=\"moved\"" : "") << "><td>" << htmlEscape(v.name)
          << (v.unit.empty() ? "" : " (" + v.unit + ")") << "</td><td>" << fmt("%.5g", v.old_value)
          << "</td><td>" << fmt("%.5g", v.new_value) << "</td><td>" << fmt("%+.4g", v.delta()) << "</td><td>"
          << (v.sigma() > 0 ? fmt("%.3g", v.sigma()) : "&mdash;") << "</td><td>"
          << (z ? fmt("%.1f", *z) : "&mdash;") << "</td></tr>\n";
    }
    h << "</table>\n";
    for (const std::string &s : cmp.only_old)
        h << "<p class=\"warn\">only before: " << htmlEscape(s) << "</p>\n";
    for (const std::string &s : cmp.only_new)
        h << "<p>new: " << htmlEscape(s) << "</p>\n";
    for (const std::string &s : cmp.notes)
        h << "<p class=\"warn\">" << htmlEscape(s) << "</p>\n";
}

} // namespace

std::string refitReportHtml(const SetRefit &r, const ReportOptions &o)
{
    std::ostringstream h;
    h << "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\">\n<title>hmanager refit: "
      << htmlEscape(r.input.name) << "</title>\n<style>\n"
         "body{font-family:sans-serif;max-width:980px;margin:2em auto;color:#222}\n"
         "table{border-collapse:collapse;margin:.5em 0}td,th{border:1px solid #ccc;padding:2px 8px;"
         "text-align:left}th{background:#eee}\n"
         ".ok{color:#176317}.failed{color:#a00;font-weight:bold}.warn{color:#8a5a00}\n"
         "tr.moved td{background:#fdd}tr.chosen td{background:#efe}figure{margin:1em 0}"
         "img{max-width:100%;border:1px solid #ddd}\n</style></head><body>\n";
    h << "<h1>Refit of " << htmlEscape(r.input.name) << "</h1>\n<table>\n";
    h << "<tr><td>status</td><td class=\"" << (r.ok ? "ok\">ok" : "failed\">failed") << "</td></tr>\n";
    if (!r.ok)
        h << "<tr><td>reason</td><td class=\"failed\">" << htmlEscape(r.reason) << "</td></tr>\n";
    h << "<tr><td>robot</td><td>" << htmlEscape(r.config.robot_id) << "</td></tr>\n";
    h << "<tr><td>image sets</td><td>";
    for (const std::string &d : r.input.set_dirs)
        h << htmlEscape(d) << "<br>";
    h << "</td></tr>\n<tr><td>frames</td><td>" << r.frames << " (";
    bool first = true;
    for (const auto &[purpose, n] : r.frames_by_purpose) {
        h << (first ? "" : ", ") << n << " " << htmlEscape(purpose);
        first = false;
    }
    h << ")</td></tr>\n";
    for (const Provenance &p : r.config.provenance)
        if (!p.date_utc.empty()) {
            h << "<tr><td>written by</td><td>hmanager " << htmlEscape(p.tool_version) << " at "
              << htmlEscape(p.date_utc) << "</td></tr>\n";
            break;
        }
    h << "<tr><td>fits</td><td>";
    for (const FitRun &f : r.fits)
        h << htmlEscape(f.fit) << ": " << (f.ok ? "ok" : "<span class=\"failed\">failed</span>") << " ("
          << fmt("%.1f", f.seconds) << " s)" << (f.ok ? "" : " &mdash; " + htmlEscape(f.reason)) << "<br>";
    h << "</td></tr>\n</table>\n";
    if (!r.warnings.empty()) {
        h << "<h2>Warnings</h2>\n<ul>\n";
        for (const std::string &w : r.warnings)
            h << "<li class=\"warn\">" << htmlEscape(w) << "</li>\n";
        h << "</ul>\n";
    }
    if (r.intrinsic)
        intrinsicSection(h, *r.intrinsic);
    if (r.extrinsic)
        extrinsicSection(h, *r.extrinsic);
    if (r.evaluation)
        evaluationSection(h, *r.evaluation);
    if (r.colour)
        colourSection(h, *r.colour);
    if (o.against && r.ok)
        comparisonSection(h, r.config, o);
    h << "</body></html>\n";
    return h.str();
}

} // namespace hm
