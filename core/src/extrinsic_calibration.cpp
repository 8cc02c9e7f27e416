#include "hm/core/extrinsic_calibration.h"

#include "hm/core/field_model.h"
#include "hm/core/imageset.h"
#include "hm/core/pitch_profile.h"
#include "hm/core/sweep_advice.h"
#include "hm/core/units.h"

#include <array>
#include <chrono>
#include <cmath>
#include <ctime>
#include <string>
#include <vector>

namespace hm {

namespace {

bool samePlace(const Placement &a, const Placement &b)
{
    return std::hypot(a.x_mm - b.x_mm, a.y_mm - b.y_mm) < 1.0 &&
           std::abs(std::remainder(a.heading_rad - b.heading_rad, 2 * kPi)) < 1e-3;
}

std::optional<Placement> placementOf(const ImageSet &set, Purpose purpose)
{
    for (const FrameInfo &f : set.frames)
        if (f.purpose == purpose && f.placement)
            return f.placement->placement;
    return std::nullopt;
}

} // namespace

std::string utcNowIso()
{
    const std::time_t t = std::chrono::system_clock::to_time_t(std::chrono::system_clock::now());
    std::tm tm{};
    gmtime_r(&t, &tm);
    char buf[32];
    std::strftime(buf, sizeof buf, "%Y-%m-%dT%H:%M:%SZ", &tm);
    return buf;
}

Result<ExtrinsicCalibration> calibrateExtrinsicFromSets(const std::vector<std::string> &dirs,
                                                        const RobotConfig *existing,
                                                        const ExtrinsicRunOptions &options)
{
    if (dirs.empty())
        return makeError("fit extrinsic: no image set given");
    std::vector<ImageSet> sets;
    for (const std::string &d : dirs) {
        auto s = ImageSet::read(d);
        if (!s)
            return s.error();
        sets.push_back(std::move(*s));
    }
    const std::string preset = sets.front().field_preset;
    for (const ImageSet &s : sets)
        if (s.field_preset != preset)
            return makeError("fit extrinsic: " + s.dir + " was taken on field '" + s.field_preset +
                             "', " + sets.front().dir + " on '" + preset + "'");
    auto field = FieldModel::preset(preset);
    if (!field)
        return field.error();
    const HeadGeometry nominal = HeadGeometry::naoNominal();

    ExtrinsicCalibration out;
    std::vector<SweepMeasurement> sweeps;
    // The calibrated lenses' fy, v0 and u0 errors reach the fit's standard errors.
    ExtrinsicOptions fit_options = options.fit;
    for (const ImageSet &s : sets) {
        bool has_sweep = false;
        int w = 640, h = 480;
        for (const FrameInfo &f : s.frames)
            if (f.purpose == Purpose::PitchSweep) {
                has_sweep = true;
                w = f.width;
                h = f.height;
            }
        if (!has_sweep)
            continue;
        // The lenses as their intrinsic fit left them: the fit refines fy from there again, so
        // that an earlier refinement from this sweep is not counted twice.
        const SweepLenses lenses{intrinsicFitLens(existing, CameraId::Top, w, h),
                                 intrinsicFitLens(existing, CameraId::Bottom, w, h)};
        // A calibrated lens of another image size cannot be used; say so rather than fall back
        // to the nominal lens in silence.
        for (CameraId cam : {CameraId::Bottom, CameraId::Top})
            if (existing && existing->camera(cam).lens && !calibratedLens(existing, cam, w, h)) {
                const Intrinsics &in = existing->camera(cam).lens->intrinsics;
                out.warnings.push_back(s.dir + ": the configuration's " + toString(cam) +
                                       " lens is for " + std::to_string(in.width) + "x" +
                                       std::to_string(in.height) + " images, the sweep's are " +
                                       std::to_string(w) + "x" + std::to_string(h) +
                                       "; the nominal lens is used instead");
            }
        for (CameraId cam : {CameraId::Bottom, CameraId::Top})
            if (const LensCalibration *l = calibratedLens(existing, cam, w, h))
                fit_options.lens_std_px[cam == CameraId::Top] = {l->intrinsics_std[1], l->intrinsics_std[3],
                                                                 l->intrinsics_std[2]};
        auto m = measurePitchSweep(s, lenses, nominal, [&](int done, int total) {
            if (options.progress)
                options.progress("measuring " + s.dir, done, total);
        });
        if (!m)
            return m.error();
        if (auto poor = poorSweepStation(*field, nominal, naoV6NominalIntrinsics(w, h),
                                         m->nominal_placement))
            out.warnings.push_back(s.dir + ": " + *poor);
        sweeps.push_back(std::move(*m));
    }
    if (sweeps.empty())
        return makeError("fit extrinsic: none of the sets has pitch-sweep frames");
    if (options.progress)
        options.progress("fitting profile and placement", 0, 1);
    auto fit = fitExtrinsic(sweeps, *field, nominal, fit_options);
    if (!fit)
        return fit.error();
    out.fit = std::move(*fit);
    if (options.progress)
        options.progress("fitting profile and placement", 1, 1);

    // The configuration, from the existing one: each calibrated lens with the fy the fit used
    // (a refinement an earlier fit left goes: the profile now rests on this fit's fy).
    RobotConfig cfg = existing ? *existing : RobotConfig{};
    for (CameraId cam : {CameraId::Bottom, CameraId::Top}) {
        const std::size_t c = cam == CameraId::Top ? 1 : 0;
        if (std::optional<LensCalibration> &l = cfg.camera(cam).lens) {
            l->sweep_fy.reset();
            if (out.fit.lens_fy_std_px[c] > 0.0)
                l->sweep_fy = SweepFy{l->intrinsics.fy + out.fit.lens_fy_px[c], out.fit.lens_fy_std_px[c]};
        }
    }

    // Top/bottom offset from offset frames, with the refined placement of a sweep taken at the
    // same spot (else the offset set's own nominal placement).
    std::array<double, 2> lens_offset_var{0.0, 0.0}; // pitch, yaw (rad^2)
    std::string offset_failure;
    for (const ImageSet &s : sets) {
        auto spot = placementOf(s, Purpose::Offset);
        if (!spot)
            continue;
        int w = 640, h = 480;
        for (const FrameInfo &f : s.frames)
            if (f.purpose == Purpose::Offset) {
                w = f.width;
                h = f.height;
            }
        OffsetModel model;
        model.nominal = nominal;
        lens_offset_var = {0.0, 0.0};
        // The offset is measured through both lenses: each principal point's error turns that
        // camera's view of the mark by about its error over the focal length.
        for (CameraId cam : {CameraId::Bottom, CameraId::Top})
            if (const LensCalibration *l = calibratedLens(existing, cam, w, h)) {
                lens_offset_var[0] += std::pow(l->intrinsics_std[3] / l->intrinsics.fy, 2);
                lens_offset_var[1] += std::pow(l->intrinsics_std[2] / l->intrinsics.fx, 2);
            }
        model.top_lens = configuredLens(&cfg, CameraId::Top, w, h);
        model.bottom_lens = configuredLens(&cfg, CameraId::Bottom, w, h);
        model.bottom_profile = out.fit.bottom_angle;
        model.top_profile = out.fit.top_angle;
        model.placement = *spot;
        for (std::size_t k = 0; k < sweeps.size(); ++k)
            if (samePlace(sweeps[k].nominal_placement, *spot))
                model.placement = out.fit.placements[k];
        auto off = offsetFromImageSet(s, *field, model);
        if (!off) {
            // The profiles stand without it (random robot 42: another robot 0.5 m ahead hid the
            // mark from the bottom camera in every view); the sweep's own offset takes its place.
            offset_failure = off.message();
            continue;
        }
        out.offset = *off;
        for (const std::string &w2 : off->warnings)
            out.warnings.push_back(s.dir + ": " + w2);
        break;
    }

    if (out.offset && !offset_failure.empty())
        out.warnings.push_back(offset_failure + " (the offset comes from another set's frames)");
    if (cfg.robot_id.empty())
        cfg.robot_id = sets.front().robot_id;
    cfg.top.pitch_profile = out.fit.top;
    cfg.bottom.pitch_profile = out.fit.bottom;
    // Each swept camera's mount roll, where the fit could estimate it (a standard error) through
    // a calibrated lens. With the nominal pinhole the roll and yaw take up the lens's errors (the
    // principal point is up to 8 px off, so the sampled column is not the centre column): robot 4
    // of cli_simulate_info came out 2 degrees off in roll, well beyond its standard error.
    std::vector<std::string> uncalibrated;
    for (CameraId cam : {CameraId::Bottom, CameraId::Top}) {
        const std::size_t c = cam == CameraId::Top ? 1 : 0;
        const bool lens_calibrated = existing && existing->camera(cam).lens;
        if (!lens_calibrated)
            uncalibrated.push_back("the " + toString(cam) + " camera");
        if (out.fit.mount_roll_std_rad[c] > 0.0 && lens_calibrated)
            cfg.camera(cam).mount = MountCorrection{out.fit.mount_roll_rad[c], out.fit.mount_roll_std_rad[c],
                                                    out.fit.mount_tilt_rad[c], out.fit.mount_tilt_std_rad[c]};
        else
            cfg.camera(cam).mount.reset();
    }
    if (!uncalibrated.empty())
        out.warnings.push_back("no lens calibration for " +
                               (uncalibrated.size() == 2 ? std::string("either camera") : uncalibrated.front()) +
                               ": the cameras' mount roll and yaw take up the nominal lens's errors "
                               "and are not written (fit intrinsic first)");
    cfg.calibration_placement = out.fit.placements.front();
    if (out.offset) {
        CameraOffset o;
        o.pitch_rad = out.offset->pitch_rad;
        o.yaw_rad = out.offset->yaw_rad;
        // The offset differences the bottom profile between the cameras' readings (the servo's
        // error at each): that difference's own error comes in too.
        const auto &at = out.offset->centred_readings;
        const double profile_var = std::pow(
            angleProfileChangeStdRad(out.fit, CameraId::Bottom, at[0].pitch_rad, at[1].pitch_rad), 2);
        o.pitch_std_rad = std::sqrt(std::pow(out.offset->pitch_std_rad, 2) + lens_offset_var[0] + profile_var);
        o.yaw_std_rad = std::sqrt(std::pow(out.offset->yaw_std_rad, 2) + lens_offset_var[1]);
        o.samples = out.offset->usedSamples();
        cfg.offset = o;
    } else if (out.fit.offset_pitch_rad) {
        CameraOffset o;
        o.pitch_rad = *out.fit.offset_pitch_rad;
        o.pitch_std_rad = out.fit.offset_pitch_std_rad;
        cfg.offset = o;
        out.warnings.push_back((offset_failure.empty() ? std::string("no offset frames")
                                                       : "the offset frames gave no offset (" +
                                                             offset_failure + ")") +
                               ": the top/bottom pitch offset comes from the sweep alone and the "
                               "yaw offset is not measured");
    } else if (!offset_failure.empty()) {
        // The profiles are good without it (each camera's own profile triangulates its pixels).
        out.warnings.push_back(offset_failure + "; nor does the sweep give the offset (its cameras' "
                               "profiles do not overlap): the configuration " +
                               std::string(cfg.offset ? "keeps its earlier top/bottom offset"
                                                      : "has no top/bottom offset") +
                               "; take offset frames with the mark in view of both cameras");
    }
    Provenance prov;
    prov.fit = "extrinsic";
    prov.tool_version = options.tool_version;
    prov.date_utc = options.date_utc.empty() ? utcNowIso() : options.date_utc;
    for (const ImageSet &s : sets) {
        auto digest = options.digests ? options.digests->of(s.dir) : imageSetDigest(s.dir);
        if (!digest)
            return digest.error();
        prov.imageset_digests.push_back(*digest);
    }
    prov.figures["rms_residual_mm"] = out.fit.rms_residual_mm;
    prov.figures["rms_residual_deg"] = radToDeg(out.fit.rms_residual_rad);
    prov.figures["points"] = out.fit.points;
    prov.figures["outliers"] = out.fit.outliers;
    prov.figures["height_offset_mm"] = out.fit.height_offset_mm;
    if (out.offset)
        prov.figures["offset_pitch_std_deg"] = radToDeg(out.offset->pitch_std_rad);
    // Replace an earlier extrinsic entry: the configuration says where its current values came from.
    std::vector<Provenance> kept;
    for (const Provenance &p : cfg.provenance)
        if (p.fit != "extrinsic")
            kept.push_back(p);
    kept.push_back(prov);
    cfg.provenance = kept;
    out.config = cfg;

    const std::optional<PitchProfile> &ref = out.fit.bottom_angle ? out.fit.bottom_angle : out.fit.top_angle;
    if (ref)
        out.pitch_bias_rad = evaluateProfilePolynomial(*ref, 0.5 * (ref->min_alpha_rad + ref->max_alpha_rad));
    for (const std::string &w : out.fit.warnings)
        out.warnings.push_back(w);
    return out;
}

} // namespace hm
