#include "hm/core/config_compare.h"

#include "hm/core/pitch_profile.h"
#include "hm/core/units.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace hm {

double ValueChange::sigma() const
{
    return std::sqrt(old_std * old_std + new_std * new_std);
}

std::optional<double> ValueChange::zScore() const
{
    const double s = sigma();
    if (!(s > 0.0))
        return std::nullopt;
    return std::abs(delta()) / s;
}

std::vector<const ValueChange *> ConfigComparison::moved(double threshold) const
{
    std::vector<const ValueChange *> out;
    for (const ValueChange &v : values) {
        const auto z = v.zScore();
        if (z && *z > threshold)
            out.push_back(&v);
    }
    return out;
}

namespace {

void compareProfiles(const std::string &cam, const PitchProfile &a, const PitchProfile &b,
                     ConfigComparison &out)
{
    const std::string prefix = cam + ".pitch_profile";
    if (a.form != b.form) {
        out.notes.push_back(prefix + ": the form changed (" + toString(a.form) + " -> " +
                            toString(b.form) + "); the profiles are not compared value by value");
        return;
    }
    const double lo = std::max(a.min_alpha_rad, b.min_alpha_rad);
    const double hi = std::min(a.max_alpha_rad, b.max_alpha_rad);
    if (!(hi > lo)) {
        out.notes.push_back(prefix + ": the two fits saw angle ranges that do not overlap");
        return;
    }
    const bool angle = a.form == PitchProfile::Form::AngleCorrection;
    const double scale = angle ? radToDeg(1.0) : 1.0;
    const char *what = angle ? ".correction_at_" : ".distance_at_";
    for (double x : {lo, 0.5 * (lo + hi), hi}) {
        ValueChange v;
        char label[48];
        std::snprintf(label, sizeof label, "%s%.1fdeg", what, radToDeg(x));
        v.name = prefix + label;
        v.unit = angle ? "deg" : "mm";
        v.old_value = evaluateProfilePolynomial(a, x) * scale;
        v.new_value = evaluateProfilePolynomial(b, x) * scale;
        v.old_std = profileStdErrorAt(a, x) * scale;
        v.new_std = profileStdErrorAt(b, x) * scale;
        out.values.push_back(v);
    }
    if (angle) {
        ValueChange h;
        h.name = prefix + ".height_offset";
        h.unit = "mm";
        h.old_value = a.height_offset_mm;
        h.new_value = b.height_offset_mm;
        out.values.push_back(h);
    }
}

void compareLenses(const std::string &cam, const LensCalibration &a, const LensCalibration &b,
                   ConfigComparison &out)
{
    const std::string prefix = cam + ".lens";
    if (a.intrinsics.width != b.intrinsics.width || a.intrinsics.height != b.intrinsics.height) {
        out.notes.push_back(prefix + ": calibrated at different image sizes");
        return;
    }
    const double pa[4] = {a.intrinsics.fx, a.intrinsics.fy, a.intrinsics.u0, a.intrinsics.v0};
    const double pb[4] = {b.intrinsics.fx, b.intrinsics.fy, b.intrinsics.u0, b.intrinsics.v0};
    const char *names[4] = {".fx", ".fy", ".u0", ".v0"};
    for (int i = 0; i < 4; ++i)
        out.values.push_back({prefix + names[i], "px", pa[i], pb[i], a.intrinsics_std[std::size_t(i)],
                              b.intrinsics_std[std::size_t(i)]});
    // The fy in use, where the extrinsic fit refined either from its sweep.
    if (a.sweep_fy || b.sweep_fy)
        out.values.push_back({prefix + ".fy_in_use", "px", a.inUse().fy, b.inUse().fy,
                              a.sweep_fy ? a.sweep_fy->fy_std_px : a.intrinsics_std[1],
                              b.sweep_fy ? b.sweep_fy->fy_std_px : b.intrinsics_std[1]});
    if (a.distortion.model != b.distortion.model) {
        out.notes.push_back(prefix + ": the distortion model changed; its terms are not compared");
    } else {
        const bool per_axis = a.distortion.model == DistortionModel::PerAxisRadial;
        const char *ku[3] = {".k_u1", ".k_u2", ".k_u3"};
        const char *kv[3] = {".k_v1", ".k_v2", ".k_v3"};
        const char *kb[3] = {".k1", ".k2", ".k3"};
        for (std::size_t i = 0; i < 3; ++i) {
            out.values.push_back({prefix + (per_axis ? ku[i] : kb[i]), "", a.distortion.k_u[i],
                                  b.distortion.k_u[i], a.k_u_std[i], b.k_u_std[i]});
            if (per_axis)
                out.values.push_back({prefix + kv[i], "", a.distortion.k_v[i], b.distortion.k_v[i],
                                      a.k_v_std[i], b.k_v_std[i]});
        }
    }
    // The displacement the lens causes at the image corner: one number a person can judge.
    const CameraModel ma(a.intrinsics, a.distortion), mb(b.intrinsics, b.distortion);
    const Eigen::Vector2d corner(0.0, 0.0);
    auto ia = ma.undistort(corner), ib = mb.undistort(corner);
    if (ia && ib)
        out.values.push_back({prefix + ".distortion_at_corner", "px", (corner - *ia).norm(),
                              (corner - *ib).norm(), 0.0, 0.0});
}

} // namespace

ConfigComparison compareConfigs(const RobotConfig &old_config, const RobotConfig &new_config)
{
    ConfigComparison out;
    if (!old_config.robot_id.empty() && !new_config.robot_id.empty() &&
        old_config.robot_id != new_config.robot_id)
        out.notes.push_back("the configurations are of different robots ('" + old_config.robot_id +
                            "' and '" + new_config.robot_id + "')");
    auto presence = [&](bool a, bool b, const std::string &name) {
        if (a && !b)
            out.only_old.push_back(name);
        if (b && !a)
            out.only_new.push_back(name);
        return a && b;
    };
    if (presence(bool(old_config.offset), bool(new_config.offset), "offset")) {
        const CameraOffset &a = *old_config.offset, &b = *new_config.offset;
        out.values.push_back({"offset.pitch", "deg", radToDeg(a.pitch_rad), radToDeg(b.pitch_rad),
                              radToDeg(a.pitch_std_rad), radToDeg(b.pitch_std_rad)});
        out.values.push_back({"offset.yaw", "deg", radToDeg(a.yaw_rad), radToDeg(b.yaw_rad),
                              radToDeg(a.yaw_std_rad), radToDeg(b.yaw_std_rad)});
    }
    for (CameraId cam : {CameraId::Bottom, CameraId::Top}) {
        const std::string name = toString(cam);
        const CameraCalibration &a = old_config.camera(cam), &b = new_config.camera(cam);
        if (presence(bool(a.pitch_profile), bool(b.pitch_profile), name + ".pitch_profile"))
            compareProfiles(name, *a.pitch_profile, *b.pitch_profile, out);
        if (presence(bool(a.lens), bool(b.lens), name + ".lens"))
            compareLenses(name, *a.lens, *b.lens, out);
        if (presence(bool(a.mount), bool(b.mount), name + ".mount"))
            out.values.push_back({name + ".mount.roll", "deg", radToDeg(a.mount->roll_rad),
                                  radToDeg(b.mount->roll_rad), radToDeg(a.mount->roll_std_rad),
                                  radToDeg(b.mount->roll_std_rad)});
    }
    if (presence(bool(old_config.lut), bool(new_config.lut), "lut") &&
        old_config.lut->sha256 != new_config.lut->sha256)
        out.notes.push_back("the colour table changed (" + old_config.lut->path + ")");
    return out;
}

} // namespace hm
