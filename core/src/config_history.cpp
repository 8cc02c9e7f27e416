#include "hm/core/config_history.h"

#include "hm/core/pitch_profile.h"
#include "hm/core/units.h"

#include "plot_axes.h"

#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>

namespace fs = std::filesystem;

namespace hm {

namespace {

bool looksLikeConfig(const fs::path &file)
{
    std::ifstream in(file, std::ios::binary);
    char buf[4096] = {};
    in.read(buf, sizeof buf - 1);
    return std::string(buf, std::size_t(in.gcount())).find("<hmanager-config") != std::string::npos;
}

std::string newestDate(const RobotConfig &c)
{
    std::string d;
    for (const Provenance &p : c.provenance)
        d = std::max(d, p.date_utc);
    return d;
}

} // namespace

std::vector<HeadlineValue> headlineValues(const RobotConfig &c)
{
    std::vector<HeadlineValue> out;
    if (c.offset) {
        out.push_back({"offset.pitch", "deg", radToDeg(c.offset->pitch_rad), radToDeg(c.offset->pitch_std_rad)});
        out.push_back({"offset.yaw", "deg", radToDeg(c.offset->yaw_rad), radToDeg(c.offset->yaw_std_rad)});
    }
    for (CameraId cam : {CameraId::Bottom, CameraId::Top}) {
        const std::string name = toString(cam);
        const CameraCalibration &cc = c.camera(cam);
        if (cc.pitch_profile) {
            const PitchProfile &p = *cc.pitch_profile;
            const double mid = 0.5 * (p.min_alpha_rad + p.max_alpha_rad);
            if (p.form == PitchProfile::Form::AngleCorrection) {
                out.push_back({name + ".correction_mid", "deg", radToDeg(evaluateProfilePolynomial(p, mid)),
                               radToDeg(profileStdErrorAt(p, mid))});
                out.push_back({name + ".height_offset", "mm", p.height_offset_mm, 0.0});
            } else {
                out.push_back({name + ".distance_mid", "mm", evaluateProfilePolynomial(p, mid), profileStdErrorAt(p, mid)});
            }
        }
        if (cc.lens) {
            const LensCalibration &l = *cc.lens;
            out.push_back({name + ".lens.fx", "px", l.intrinsics.fx, l.intrinsics_std[0]});
            out.push_back({name + ".lens.fy", "px", l.intrinsics.fy, l.intrinsics_std[1]});
            out.push_back({name + ".lens.u0", "px", l.intrinsics.u0, l.intrinsics_std[2]});
            out.push_back({name + ".lens.v0", "px", l.intrinsics.v0, l.intrinsics_std[3]});
            if (l.sweep_fy)
                out.push_back({name + ".lens.sweep_fy", "px", l.sweep_fy->fy_px, l.sweep_fy->fy_std_px});
            const CameraModel m(l.intrinsics, l.distortion);
            if (auto ideal = m.undistort({0.0, 0.0}))
                out.push_back({name + ".lens.distortion_at_corner", "px", ideal->norm(), 0.0});
        }
    }
    return out;
}

Result<ConfigHistory> loadConfigHistory(const std::string &dir, const std::string &robot_id)
{
    std::error_code ec;
    if (!fs::is_directory(dir, ec))
        return makeError(dir + ": not a folder");
    std::vector<fs::path> files;
    for (fs::recursive_directory_iterator it(dir, ec), end; !ec && it != end; it.increment(ec))
        if (it->is_regular_file(ec) && looksLikeConfig(it->path()))
            files.push_back(it->path());
    if (ec)
        return makeError(dir + ": cannot list: " + ec.message());
    std::sort(files.begin(), files.end());

    ConfigHistory h;
    std::vector<HistoryEntry> all;
    for (const fs::path &f : files) {
        auto c = RobotConfig::read(f.string());
        if (!c) {
            h.unreadable.push_back(c.message());
            continue;
        }
        all.push_back({f.string(), newestDate(*c), std::move(*c)});
    }
    std::set<std::string> robots;
    for (const HistoryEntry &e : all)
        robots.insert(e.config.robot_id);
    if (robot_id.empty() && robots.size() > 1) {
        std::string list;
        for (const std::string &r : robots)
            list += (list.empty() ? "" : ", ") + ("'" + r + "'");
        return makeError(dir + ": configurations of several robots (" + list +
                         "); choose one with --robot");
    }
    h.robot_id = robot_id.empty() ? (robots.empty() ? "" : *robots.begin()) : robot_id;
    for (HistoryEntry &e : all)
        if (e.config.robot_id == h.robot_id)
            h.entries.push_back(std::move(e));
    if (h.entries.empty())
        return makeError(dir + ": no readable configuration" +
                         (robot_id.empty() ? std::string() : " of robot '" + robot_id + "'") +
                         (h.unreadable.empty() ? "" : " (" + std::to_string(h.unreadable.size()) +
                                                           " unreadable, first: " + h.unreadable.front() + ")"));
    std::stable_sort(h.entries.begin(), h.entries.end(), [](const HistoryEntry &a, const HistoryEntry &b) {
        if (a.date_utc.empty() != b.date_utc.empty())
            return !a.date_utc.empty();
        return a.date_utc < b.date_utc;
    });
    return h;
}

cv::Mat plotConfigHistory(const ConfigHistory &history, int width)
{
    // name -> (entry index, value, std), in the order values first appear.
    std::vector<std::string> order;
    std::map<std::string, std::vector<std::array<double, 3>>> series;
    std::map<std::string, std::string> units;
    for (std::size_t i = 0; i < history.entries.size(); ++i)
        for (const HeadlineValue &v : headlineValues(history.entries[i].config)) {
            if (!series.count(v.name))
                order.push_back(v.name);
            series[v.name].push_back({double(i), v.value, v.std});
            units[v.name] = v.unit;
        }
    std::vector<std::string> shown;
    for (const std::string &n : order)
        if (series[n].size() >= 2)
            shown.push_back(n);
    const int panel_h = 170, top = 40;
    const int height = top + std::max<int>(1, int(shown.size())) * panel_h + 30;
    cv::Mat img(height, width, CV_8UC3, cv::Scalar(255, 255, 255));
    plot::label(img, "robot " + history.robot_id + ": " + std::to_string(history.entries.size()) +
                         " calibrations, oldest left",
                {10, 22}, {0, 0, 0}, 0.55);
    if (shown.empty()) {
        plot::label(img, "no value appears in two calibrations", {10, top + 40}, {0, 0, 160}, 0.5);
        return img;
    }
    const double n = double(history.entries.size());
    for (std::size_t k = 0; k < shown.size(); ++k) {
        const auto &pts = series[shown[k]];
        double lo = 1e300, hi = -1e300;
        for (const auto &p : pts) {
            lo = std::min(lo, p[1] - p[2]);
            hi = std::max(hi, p[1] + p[2]);
        }
        // A value that never changed gets a window of 2 % around it, not one of rounding noise.
        const double pad = hi - lo > 1e-9 * std::max(1.0, std::abs(hi)) ? 0.15 * (hi - lo)
                                                                       : std::max(0.02 * std::abs(hi), 1e-3);
        lo -= pad;
        hi += pad;
        const double step = plot::niceStep(hi - lo, 3);
        lo = std::floor(lo / step) * step;
        hi = std::ceil(hi / step) * step;
        const plot::Axes a{{80, top + int(k) * panel_h + 20, width - 110, panel_h - 60}, -0.5, n - 0.5, lo, hi};
        plot::drawAxes(img, a, shown[k] + " (" + units[shown[k]] + ")", "", "", n > 12 ? std::ceil(n / 12) : 1.0,
                       step);
        cv::Point prev(-1, -1);
        for (const auto &p : pts) {
            const cv::Point c = a.map(p[0], p[1]);
            if (p[2] > 0)
                cv::line(img, a.map(p[0], p[1] - p[2]), a.map(p[0], p[1] + p[2]), {200, 120, 30}, 1, cv::LINE_AA);
            if (prev.x >= 0)
                cv::line(img, prev, c, {180, 180, 180}, 1, cv::LINE_AA);
            cv::circle(img, c, 3, {160, 60, 0}, cv::FILLED, cv::LINE_AA);
            prev = c;
        }
    }
    plot::label(img, "x: calibration number (see the table for dates); bars: one standard error",
                {10, height - 10}, {60, 60, 60}, 0.4);
    return img;
}

} // namespace hm
