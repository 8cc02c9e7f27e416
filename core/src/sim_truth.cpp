#include "hm/core/sim_truth.h"

#include "hm/core/units.h"

#include <tinyxml2.h>

#include <algorithm>
#include <array>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <limits>
#include <random>
#include <set>
#include <system_error>

#include <sys/stat.h>
#include <unistd.h>

namespace hm {

namespace {

// ---------------------------------------------------------------------------------------------
// Ranges SimTruth::random draws from (documented in docs/simulation.md; keep both in step).

// NAOqi's HeadPitch limits: -38.5° (up) to 29.5° (down). The error bound holds over this range.
constexpr double kPitchMinRad = degToRad(-38.5);
constexpr double kPitchMaxRad = degToRad(29.5);
constexpr double kPitchErrorMaxRad = degToRad(5.0);
// When a drawn profile exceeds the bound it is scaled so its peak lands a little inside it: the
// peak is found on a grid, and a test sampling a different grid must still see <= 5°.
constexpr double kPitchErrorScaledPeakRad = 0.995 * kPitchErrorMaxRad;

constexpr double kPitchC0MaxRad = degToRad(3.0);
constexpr double kPitchC1Max = 0.05;    // rad/rad
constexpr double kPitchC2Min = 0.03;    // rad/rad^2: never ~0, so the profile is always nonlinear
constexpr double kPitchC2Max = 0.15;    // rad/rad^2
constexpr double kSineAmplitudeMinRad = degToRad(0.1);
constexpr double kSineAmplitudeMaxRad = degToRad(0.5);
constexpr double kSinePeriodMinRad = degToRad(60.0);
constexpr double kSinePeriodMaxRad = degToRad(120.0);

constexpr double kYawErrorMaxRad = degToRad(1.0);
constexpr double kPlacementErrorMaxMm = 150.0;
constexpr double kHeadingErrorMaxRad = degToRad(5.0);
constexpr double kNeckHeightErrorMaxMm = 10.0;
constexpr double kMountTiltErrorMaxRad = degToRad(1.5);
constexpr double kMountRollErrorMaxRad = degToRad(1.0);
constexpr double kMountYawErrorMaxRad = degToRad(1.0);
constexpr double kFocalErrorMaxRel = 0.03;
constexpr double kPrincipalPointErrorMaxPx = 8.0;

constexpr double kK1Min = -0.20;
constexpr double kK1Max = -0.02;
constexpr double kK1AxisDifferenceMaxRel = 0.30;
constexpr double kK2Min = -0.05;
constexpr double kK2Max = 0.08;
constexpr double kK3Min = -0.05;
constexpr double kK3Max = 0.05;
constexpr int kDistortionAttempts = 1000;

constexpr double kEncoderNoiseRad = degToRad(0.1);
constexpr double kPixelNoiseSigmaPx = 0.5;

// Distractors keep clear of the robot so they never stand on its feet or block the whole view.
constexpr double kDistractorClearanceMm = 400.0;
constexpr double kSplBallDiameterMm = 100.0; // SPL rule book ball
constexpr double kNaoBodyWidthMm = 275.0;    // shoulder to shoulder, arms down
constexpr int kDistractorAttempts = 1000;

// Nao V6 cameras (docs/simulation.md).
constexpr int kNaoV6Width = 640;
constexpr int kNaoV6Height = 480;

constexpr int kTruthVersion = 1;
constexpr const char *kRootName = "hm-truth";

// ---------------------------------------------------------------------------------------------
// Random numbers. std::mt19937_64's output sequence is fixed by the standard, the distributions
// (std::uniform_real_distribution, ...) are not: libstdc++ and libc++ give different values. We
// map raw 64-bit outputs ourselves so a seed means the same robot on every platform.

class Draw
{
public:
    explicit Draw(std::uint64_t seed) : m_rng(seed) {}

    /// Uniform in [0, 1) from the top 53 bits.
    double unit() { return static_cast<double>(m_rng() >> 11) * 0x1.0p-53; }
    double uniform(double lo, double hi) { return lo + (hi - lo) * unit(); }
    double symmetric(double max_abs) { return uniform(-max_abs, max_abs); }
    /// Uniform integer in [lo, hi]; the modulo bias is < 2^-60 for our tiny ranges.
    int integer(int lo, int hi)
    {
        return lo + static_cast<int>(m_rng() % static_cast<std::uint64_t>(hi - lo + 1));
    }
    double sign() { return (m_rng() >> 63) ? 1.0 : -1.0; }

private:
    std::mt19937_64 m_rng;
};

double maxAbsPitchErrorRad(const PitchErrorProfile &profile)
{
    // Dense enough that the peak between samples is off by < 1e-6 rad for the curvatures we draw
    // (|e''| < ~4 rad/rad^2, step 0.03°).
    constexpr int kSamples = 2001;
    double worst = 0.0;
    for (int i = 0; i < kSamples; ++i) {
        const double q = kPitchMinRad + (kPitchMaxRad - kPitchMinRad) * i / (kSamples - 1);
        worst = std::max(worst, std::abs(profile.errorRad(q)));
    }
    return worst;
}

PitchErrorProfile randomPitchError(Draw &draw)
{
    PitchErrorProfile p;
    // Centre the polynomial on the middle of the reachable range, so c1 tilts and c2 bends the
    // curve symmetrically instead of c2 alone dominating at one end.
    p.centre_rad = 0.5 * (kPitchMinRad + kPitchMaxRad);
    const double c0 = draw.symmetric(kPitchC0MaxRad);
    const double c1 = draw.symmetric(kPitchC1Max);
    const double c2 = draw.sign() * draw.uniform(kPitchC2Min, kPitchC2Max);
    p.poly_rad = {c0, c1, c2};
    p.sine_amplitude_rad = draw.uniform(kSineAmplitudeMinRad, kSineAmplitudeMaxRad);
    p.sine_period_rad = draw.uniform(kSinePeriodMinRad, kSinePeriodMaxRad);
    p.sine_phase_rad = draw.uniform(0.0, 2.0 * kPi);

    const double worst = maxAbsPitchErrorRad(p);
    if (worst > kPitchErrorMaxRad) {
        // Scale the whole profile, not just the offending term, so its shape (the part that
        // makes the calibration interesting) survives.
        const double s = kPitchErrorScaledPeakRad / worst;
        for (double &c : p.poly_rad)
            c *= s;
        p.sine_amplitude_rad *= s;
    }
    return p;
}

CameraMount perturbedMount(Draw &draw, CameraMount mount)
{
    mount.tilt_rad += draw.symmetric(kMountTiltErrorMaxRad);
    mount.roll_rad += draw.symmetric(kMountRollErrorMaxRad);
    mount.yaw_rad += draw.symmetric(kMountYawErrorMaxRad);
    return mount;
}

Intrinsics perturbedIntrinsics(Draw &draw, Intrinsics in)
{
    in.fx *= 1.0 + draw.symmetric(kFocalErrorMaxRel);
    in.fy *= 1.0 + draw.symmetric(kFocalErrorMaxRel);
    in.u0 += draw.symmetric(kPrincipalPointErrorMaxPx);
    in.v0 += draw.symmetric(kPrincipalPointErrorMaxPx);
    return in;
}

Distortion drawDistortion(Draw &draw)
{
    const double k1u = draw.uniform(kK1Min, kK1Max);
    // k1v within 30 % of k1u and inside the k1 range: k1u < 0, so the band is [1.3 k1u, 0.7 k1u].
    const double lo = std::max(kK1Min, k1u * (1.0 + kK1AxisDifferenceMaxRel));
    const double hi = std::min(kK1Max, k1u * (1.0 - kK1AxisDifferenceMaxRel));
    const double k1v = draw.uniform(lo, hi);
    const double k2u = draw.uniform(kK2Min, kK2Max);
    const double k2v = draw.uniform(kK2Min, kK2Max);
    const double k3u = draw.uniform(kK3Min, kK3Max);
    const double k3v = draw.uniform(kK3Min, kK3Max);
    return Distortion::perAxis({k1u, k2u, k3u}, {k1v, k2v, k3v});
}

Distortion randomDistortion(Draw &draw, const Intrinsics &intrinsics)
{
    Distortion d;
    for (int attempt = 0; attempt < kDistortionAttempts; ++attempt) {
        d = drawDistortion(draw);
        if (CameraModel(intrinsics, d).monotonicOverImage())
            return d;
    }
    // Practically unreachable with these ranges; shrink the last draw towards no distortion,
    // which is monotonic, rather than hand back a lens a real calibration would reject.
    for (int i = 0; i < 60; ++i) {
        for (double &k : d.k_u)
            k *= 0.5;
        for (double &k : d.k_v)
            k *= 0.5;
        if (CameraModel(intrinsics, d).monotonicOverImage())
            return d;
    }
    return Distortion::none();
}

std::vector<Distractor> randomDistractors(Draw &draw, const FieldModel &field,
                                          const Placement &robot)
{
    std::vector<Distractor> out;
    const int robots = draw.integer(0, 2);
    const int balls = draw.integer(0, 1);
    const Eigen::Vector2d robot_xy(robot.x_mm, robot.y_mm);
    auto place = [&](Distractor::Kind kind, double size_mm) {
        for (int attempt = 0; attempt < kDistractorAttempts; ++attempt) {
            const Eigen::Vector2d xy(draw.symmetric(0.5 * field.lengthMm()),
                                     draw.symmetric(0.5 * field.widthMm()));
            if ((xy - robot_xy).norm() < kDistractorClearanceMm)
                continue;
            // Two distractors must not stand inside each other.
            const bool overlaps = std::any_of(out.begin(), out.end(), [&](const Distractor &o) {
                return (xy - o.field_xy_mm).norm() < 0.5 * (size_mm + o.size_mm);
            });
            if (overlaps)
                continue;
            Distractor d;
            d.kind = kind;
            d.field_xy_mm = xy;
            d.size_mm = size_mm;
            out.push_back(d);
            return;
        }
    };
    for (int i = 0; i < robots; ++i)
        place(Distractor::Kind::Robot, kNaoBodyWidthMm);
    for (int i = 0; i < balls; ++i)
        place(Distractor::Kind::Ball, kSplBallDiameterMm);
    return out;
}

Placement ownPenaltyMarkPlacement(const FieldModel &field)
{
    // The own penalty mark: among the marks in the own half (x < 0; the centre spot has x = 0)
    // the one nearest the own goal line, ties broken towards the long axis.
    const FieldMark *best = nullptr;
    for (const FieldMark &m : field.marks()) {
        if (m.centre.x() >= 0.0)
            continue;
        if (!best || m.centre.x() < best->centre.x()
            || (m.centre.x() == best->centre.x() && std::abs(m.centre.y()) < std::abs(best->centre.y())))
            best = &m;
    }
    Placement p;
    if (best) {
        p.x_mm = best->centre.x();
        p.y_mm = best->centre.y();
    } else {
        // A field without marks (a hand-made test field): halfway into the own half.
        p.x_mm = -0.25 * field.lengthMm();
        p.y_mm = 0.0;
    }
    p.heading_rad = 0.0;
    return p;
}

// ---------------------------------------------------------------------------------------------
// XML writing

std::string formatDouble(double value)
{
    // %.17g round-trips every finite double exactly.
    char buf[64];
    std::snprintf(buf, sizeof buf, "%.17g", value);
    return buf;
}

class Writer
{
public:
    explicit Writer(tinyxml2::XMLDocument &doc) : m_doc(doc) {}

    tinyxml2::XMLElement *child(tinyxml2::XMLNode *parent, const char *name)
    {
        tinyxml2::XMLElement *e = m_doc.NewElement(name);
        parent->InsertEndChild(e);
        return e;
    }
    void number(tinyxml2::XMLElement *e, const char *name, double value)
    {
        if (!std::isfinite(value) && m_bad.empty())
            m_bad = std::string("<") + e->Name() + "> attribute '" + name + "' is not finite";
        e->SetAttribute(name, formatDouble(value).c_str());
    }
    void integer(tinyxml2::XMLElement *e, const char *name, long long value)
    {
        e->SetAttribute(name, std::to_string(value).c_str());
    }
    void text(tinyxml2::XMLElement *e, const char *name, const std::string &value)
    {
        e->SetAttribute(name, value.c_str());
    }
    const std::string &badValue() const { return m_bad; }

private:
    tinyxml2::XMLDocument &m_doc;
    std::string m_bad;
};

void writePlacement(Writer &w, tinyxml2::XMLElement *e, const Placement &p)
{
    w.number(e, "x_mm", p.x_mm);
    w.number(e, "y_mm", p.y_mm);
    w.number(e, "heading_rad", p.heading_rad);
}

void writeMount(Writer &w, tinyxml2::XMLElement *e, const CameraMount &m)
{
    w.number(e, "offset_x_mm", m.offset_mm.x());
    w.number(e, "offset_y_mm", m.offset_mm.y());
    w.number(e, "offset_z_mm", m.offset_mm.z());
    w.number(e, "tilt_rad", m.tilt_rad);
    w.number(e, "roll_rad", m.roll_rad);
    w.number(e, "yaw_rad", m.yaw_rad);
}

void writeCamera(Writer &w, tinyxml2::XMLElement *root, CameraId id, const CameraTruth &cam)
{
    tinyxml2::XMLElement *e = w.child(root, "camera");
    w.text(e, "name", toString(id));
    w.integer(e, "width_px", cam.intrinsics.width);
    w.integer(e, "height_px", cam.intrinsics.height);
    w.number(e, "fx_px", cam.intrinsics.fx);
    w.number(e, "fy_px", cam.intrinsics.fy);
    w.number(e, "u0_px", cam.intrinsics.u0);
    w.number(e, "v0_px", cam.intrinsics.v0);

    tinyxml2::XMLElement *d = w.child(e, "distortion");
    w.text(d, "model", toString(cam.distortion.model));
    static const char *const kU[3] = {"k1u", "k2u", "k3u"};
    static const char *const kV[3] = {"k1v", "k2v", "k3v"};
    for (int i = 0; i < 3; ++i)
        w.number(d, kU[i], cam.distortion.k_u[i]);
    for (int i = 0; i < 3; ++i)
        w.number(d, kV[i], cam.distortion.k_v[i]);

    writeMount(w, w.child(e, "mount"), cam.mount);
}

// ---------------------------------------------------------------------------------------------
// XML reading. Every element is read through an ElementReader that remembers which attributes
// and children it consumed, so a misspelt attribute ("fx" for "fx_px") is reported instead of
// silently ignored, and every message names file, line and element.

class ReadError
{
public:
    std::string message;
};

class ElementReader
{
public:
    ElementReader(const std::string &path, const tinyxml2::XMLElement *e) : m_path(path), m_e(e) {}

    const tinyxml2::XMLElement *element() const { return m_e; }

    std::string where() const { return m_path + ":" + std::to_string(m_e->GetLineNum()) + ": "; }
    std::string describe() const
    {
        std::string d = std::string("<") + m_e->Name();
        for (const char *key : {"name", "camera"}) {
            if (const char *v = m_e->Attribute(key))
                d += std::string(" ") + key + "='" + v + "'";
        }
        return d + ">";
    }
    Error error(const std::string &what) const { return makeError(where() + describe() + " " + what); }

    const char *raw(const char *name)
    {
        m_used.insert(name);
        return m_e->Attribute(name);
    }

    bool text(const char *name, std::string &out, Error &err)
    {
        const char *v = raw(name);
        if (!v) {
            err = error(std::string("is missing attribute '") + name + "'");
            return false;
        }
        out = v;
        return true;
    }

    bool number(const char *name, double &out, Error &err)
    {
        std::string s;
        if (!text(name, s, err))
            return false;
        // std::from_chars is locale independent (strtod would read "0,5" under a German locale)
        // and gives the exact nearest double, which the exact round trip relies on.
        const char *first = s.data();
        const char *last = s.data() + s.size();
        double v = 0.0;
        const auto res = std::from_chars(first, last, v);
        if (res.ec != std::errc() || res.ptr != last || !std::isfinite(v)) {
            err = error(std::string("attribute '") + name + "' is not a finite number: '" + s + "'");
            return false;
        }
        out = v;
        return true;
    }

    bool integer(const char *name, int &out, Error &err)
    {
        std::string s;
        if (!text(name, s, err))
            return false;
        const char *last = s.data() + s.size();
        int v = 0;
        const auto res = std::from_chars(s.data(), last, v);
        if (res.ec != std::errc() || res.ptr != last) {
            err = error(std::string("attribute '") + name + "' is not an integer: '" + s + "'");
            return false;
        }
        out = v;
        return true;
    }

    /// The single child element of that name; an error when it is missing or repeated.
    const tinyxml2::XMLElement *onlyChild(const char *name, Error &err, bool required = true)
    {
        m_children.insert(name);
        const tinyxml2::XMLElement *c = m_e->FirstChildElement(name);
        if (!c) {
            if (required)
                err = error(std::string("has no <") + name + "> element");
            return nullptr;
        }
        if (const tinyxml2::XMLElement *dup = c->NextSiblingElement(name)) {
            err = makeError(m_path + ":" + std::to_string(dup->GetLineNum()) + ": <" + name
                            + "> appears more than once in " + describe());
            return nullptr;
        }
        return c;
    }
    void allowChildren(const char *name) { m_children.insert(name); }

    /// Unknown attributes or children: a typo or a file from a different format.
    bool finish(Error &err) const
    {
        for (const tinyxml2::XMLAttribute *a = m_e->FirstAttribute(); a; a = a->Next()) {
            if (!m_used.count(a->Name())) {
                err = error(std::string("has unknown attribute '") + a->Name() + "'");
                return false;
            }
        }
        for (const tinyxml2::XMLElement *c = m_e->FirstChildElement(); c; c = c->NextSiblingElement()) {
            if (!m_children.count(c->Name())) {
                err = makeError(m_path + ":" + std::to_string(c->GetLineNum()) + ": unknown element <"
                                + c->Name() + "> in " + describe());
                return false;
            }
        }
        return true;
    }

private:
    const std::string &m_path;
    const tinyxml2::XMLElement *m_e;
    std::set<std::string> m_used;
    std::set<std::string> m_children;
};

bool readPlacement(ElementReader &r, Placement &p, Error &err)
{
    return r.number("x_mm", p.x_mm, err) && r.number("y_mm", p.y_mm, err)
           && r.number("heading_rad", p.heading_rad, err) && r.finish(err);
}

bool readMount(ElementReader &r, CameraMount &m, Error &err)
{
    double x = 0.0, y = 0.0, z = 0.0;
    if (!(r.number("offset_x_mm", x, err) && r.number("offset_y_mm", y, err)
          && r.number("offset_z_mm", z, err) && r.number("tilt_rad", m.tilt_rad, err)
          && r.number("roll_rad", m.roll_rad, err) && r.number("yaw_rad", m.yaw_rad, err)
          && r.finish(err)))
        return false;
    m.offset_mm = Eigen::Vector3d(x, y, z);
    return true;
}

bool readDistortion(ElementReader &r, Distortion &d, Error &err)
{
    std::string model;
    if (!r.text("model", model, err))
        return false;
    const auto m = distortionModelFromString(model);
    if (!m) {
        std::string known;
        for (auto k : {DistortionModel::None, DistortionModel::PerAxisRadial, DistortionModel::Brown})
            known += (known.empty() ? "" : ", ") + toString(k);
        err = r.error("has unknown distortion model '" + model + "' (known: " + known + ")");
        return false;
    }
    d.model = *m;
    static const char *const kU[3] = {"k1u", "k2u", "k3u"};
    static const char *const kV[3] = {"k1v", "k2v", "k3v"};
    for (int i = 0; i < 3; ++i)
        if (!r.number(kU[i], d.k_u[i], err))
            return false;
    for (int i = 0; i < 3; ++i)
        if (!r.number(kV[i], d.k_v[i], err))
            return false;
    if (!r.finish(err))
        return false;
    // The model decides which coefficients mean anything; contradicting ones are a broken file.
    if (d.model == DistortionModel::Brown && d.k_u != d.k_v) {
        err = r.error("uses model 'brown', whose terms are shared by both axes, but k1v..k3v differ "
                      "from k1u..k3u");
        return false;
    }
    if (d.model == DistortionModel::None) {
        const auto zero = [](double k) { return k == 0.0; };
        if (!std::all_of(d.k_u.begin(), d.k_u.end(), zero)
            || !std::all_of(d.k_v.begin(), d.k_v.end(), zero)) {
            err = r.error("uses model 'none' but has non-zero coefficients");
            return false;
        }
    }
    return true;
}

bool readCamera(const std::string &path, const tinyxml2::XMLElement *e, CameraTruth &cam, Error &err)
{
    ElementReader r(path, e);
    Intrinsics &in = cam.intrinsics;
    if (!(r.integer("width_px", in.width, err) && r.integer("height_px", in.height, err)
          && r.number("fx_px", in.fx, err) && r.number("fy_px", in.fy, err)
          && r.number("u0_px", in.u0, err) && r.number("v0_px", in.v0, err)))
        return false;
    r.raw("name"); // already interpreted by the caller
    if (in.width <= 0 || in.height <= 0 || in.fx <= 0.0 || in.fy <= 0.0) {
        err = r.error("needs a positive image size and focal lengths");
        return false;
    }
    const tinyxml2::XMLElement *d = r.onlyChild("distortion", err);
    if (!d)
        return false;
    ElementReader dr(path, d);
    if (!readDistortion(dr, cam.distortion, err))
        return false;
    const tinyxml2::XMLElement *m = r.onlyChild("mount", err);
    if (!m)
        return false;
    ElementReader mr(path, m);
    return readMount(mr, cam.mount, err) && r.finish(err);
}

bool readNominalGeometry(const std::string &path, const tinyxml2::XMLElement *e, HeadGeometry &g,
                         Error &err)
{
    ElementReader r(path, e);
    if (!r.number("neck_height_mm", g.neck_height_mm, err))
        return false;
    r.allowChildren("mount");
    bool seen[2] = {false, false};
    for (const tinyxml2::XMLElement *m = e->FirstChildElement("mount"); m;
         m = m->NextSiblingElement("mount")) {
        ElementReader mr(path, m);
        std::string name;
        if (!mr.text("camera", name, err))
            return false;
        const auto id = cameraIdFromString(name);
        if (!id) {
            err = mr.error("names unknown camera '" + name + "' (top or bottom)");
            return false;
        }
        const int idx = *id == CameraId::Top ? 0 : 1;
        if (seen[idx]) {
            err = mr.error("repeats the " + name + " camera");
            return false;
        }
        seen[idx] = true;
        if (!readMount(mr, g.mount(*id), err))
            return false;
    }
    for (CameraId id : {CameraId::Top, CameraId::Bottom}) {
        if (!seen[id == CameraId::Top ? 0 : 1]) {
            err = r.error("has no <mount camera='" + toString(id) + "'> element");
            return false;
        }
    }
    return r.finish(err);
}

bool readPitchError(const std::string &path, const tinyxml2::XMLElement *e, PitchErrorProfile &p,
                    Error &err)
{
    ElementReader r(path, e);
    if (!(r.number("centre_rad", p.centre_rad, err)
          && r.number("sine_amplitude_rad", p.sine_amplitude_rad, err)
          && r.number("sine_period_rad", p.sine_period_rad, err)
          && r.number("sine_phase_rad", p.sine_phase_rad, err)))
        return false;
    if (p.sine_period_rad <= 0.0) {
        err = r.error("needs a positive sine_period_rad");
        return false;
    }
    r.allowChildren("term");
    p.poly_rad.clear();
    std::vector<bool> seen;
    for (const tinyxml2::XMLElement *t = e->FirstChildElement("term"); t;
         t = t->NextSiblingElement("term")) {
        ElementReader tr(path, t);
        int power = 0;
        double c = 0.0;
        if (!(tr.integer("power", power, err) && tr.number("coefficient_rad", c, err)
              && tr.finish(err)))
            return false;
        // A bound on the degree keeps a corrupt file from allocating gigabytes.
        constexpr int kMaxPower = 32;
        if (power < 0 || power > kMaxPower) {
            err = tr.error("has power " + std::to_string(power) + " outside 0.."
                           + std::to_string(kMaxPower));
            return false;
        }
        if (static_cast<std::size_t>(power) >= p.poly_rad.size()) {
            p.poly_rad.resize(power + 1, 0.0);
            seen.resize(power + 1, false);
        }
        if (seen[power]) {
            err = tr.error("repeats power " + std::to_string(power));
            return false;
        }
        seen[power] = true;
        p.poly_rad[power] = c;
    }
    if (std::find(seen.begin(), seen.end(), false) != seen.end()) {
        err = r.error("skips a power: write every term from 0 to the degree, zeros included");
        return false;
    }
    return r.finish(err);
}

bool readDistractors(const std::string &path, const tinyxml2::XMLElement *e,
                     std::vector<Distractor> &out, Error &err)
{
    ElementReader r(path, e);
    r.allowChildren("robot");
    r.allowChildren("ball");
    for (const tinyxml2::XMLElement *c = e->FirstChildElement(); c; c = c->NextSiblingElement()) {
        const std::string name = c->Name();
        if (name != "robot" && name != "ball")
            continue; // reported by finish()
        ElementReader cr(path, c);
        Distractor d;
        d.kind = name == "robot" ? Distractor::Kind::Robot : Distractor::Kind::Ball;
        double x = 0.0, y = 0.0;
        if (!(cr.number("x_mm", x, err) && cr.number("y_mm", y, err)
              && cr.number("size_mm", d.size_mm, err) && cr.finish(err)))
            return false;
        d.field_xy_mm = Eigen::Vector2d(x, y);
        out.push_back(d);
    }
    return r.finish(err);
}

bool readDocument(const std::string &path, const tinyxml2::XMLDocument &doc, SimTruth &t, Error &err)
{
    const tinyxml2::XMLElement *root = doc.RootElement();
    if (!root) {
        err = makeError(path + ": no root element");
        return false;
    }
    ElementReader r(path, root);
    if (std::strcmp(root->Name(), kRootName) != 0) {
        err = makeError(r.where() + "root element is <" + root->Name() + ">, expected <" + kRootName
                        + ">: not a truth file");
        return false;
    }
    int version = 0;
    if (!r.integer("version", version, err))
        return false;
    if (version > kTruthVersion) {
        err = makeError(r.where() + "truth format version " + std::to_string(version)
                        + " is newer than this hmanager understands (" + std::to_string(kTruthVersion)
                        + "); refusing to read it");
        return false;
    }
    if (version < 1) {
        err = makeError(r.where() + "invalid truth format version " + std::to_string(version));
        return false;
    }

    // <robot>
    const tinyxml2::XMLElement *e = r.onlyChild("robot", err);
    if (!e)
        return false;
    {
        ElementReader rr(path, e);
        if (!(rr.text("id", t.robot_id, err) && rr.text("field_preset", t.field_preset, err)
              && rr.finish(err)))
            return false;
    }
    // <placement>, <nominal-placement>
    for (auto [name, target] : {std::pair<const char *, Placement *>{"placement", &t.placement},
                                {"nominal-placement", &t.nominal_placement}}) {
        e = r.onlyChild(name, err);
        if (!e)
            return false;
        ElementReader pr(path, e);
        if (!readPlacement(pr, *target, err))
            return false;
    }
    // <nominal-geometry>
    e = r.onlyChild("nominal-geometry", err);
    if (!e || !readNominalGeometry(path, e, t.nominal_geometry, err))
        return false;
    // <neck>
    e = r.onlyChild("neck", err);
    if (!e)
        return false;
    {
        ElementReader nr(path, e);
        if (!(nr.number("height_mm", t.neck_height_mm, err) && nr.finish(err)))
            return false;
    }
    // <servo>
    e = r.onlyChild("servo", err);
    if (!e)
        return false;
    {
        ElementReader sr(path, e);
        if (!(sr.number("yaw_error_rad", t.yaw_error_rad, err)
              && sr.number("encoder_noise_rad", t.encoder_noise_rad, err)))
            return false;
        const tinyxml2::XMLElement *pe = sr.onlyChild("pitch-error", err);
        if (!pe || !readPitchError(path, pe, t.pitch_error, err) || !sr.finish(err))
            return false;
    }
    // <detection>
    e = r.onlyChild("detection", err);
    if (!e)
        return false;
    {
        ElementReader dr(path, e);
        if (!(dr.number("pixel_noise_sigma_px", t.pixel_noise_sigma_px, err) && dr.finish(err)))
            return false;
    }
    // <camera name="top">, <camera name="bottom">
    r.allowChildren("camera");
    bool seen[2] = {false, false};
    for (const tinyxml2::XMLElement *c = root->FirstChildElement("camera"); c;
         c = c->NextSiblingElement("camera")) {
        ElementReader cr(path, c);
        std::string name;
        if (!cr.text("name", name, err))
            return false;
        const auto id = cameraIdFromString(name);
        if (!id) {
            err = cr.error("names unknown camera '" + name + "' (top or bottom)");
            return false;
        }
        const int idx = *id == CameraId::Top ? 0 : 1;
        if (seen[idx]) {
            err = cr.error("repeats the " + name + " camera");
            return false;
        }
        seen[idx] = true;
        if (!readCamera(path, c, *id == CameraId::Top ? t.top : t.bottom, err))
            return false;
    }
    for (CameraId id : {CameraId::Top, CameraId::Bottom}) {
        if (!seen[id == CameraId::Top ? 0 : 1]) {
            err = r.error("has no <camera name='" + toString(id) + "'> element");
            return false;
        }
    }
    // <imaging>
    e = r.onlyChild("imaging", err);
    if (!e)
        return false;
    {
        ElementReader ir(path, e);
        ImagingTruth &im = t.imaging;
        if (!(ir.number("noise_sigma_grey", im.noise_sigma, err)
              && ir.number("blur_sigma_px", im.blur_sigma_px, err)
              && ir.number("lighting_gradient_rel", im.lighting_gradient, err)
              && ir.number("lighting_angle_rad", im.lighting_angle_rad, err)
              && ir.number("vignetting_rel", im.vignetting, err)
              && ir.number("carpet_texture_rel", im.carpet_texture, err) && ir.finish(err)))
            return false;
    }
    // <distractors> is optional: a hand-written truth may leave the field empty.
    t.distractors.clear();
    e = r.onlyChild("distractors", err, false);
    if (!e && !err.message.empty())
        return false;
    if (e && !readDistractors(path, e, t.distractors, err))
        return false;
    return r.finish(err);
}

} // namespace

// ---------------------------------------------------------------------------------------------

double PitchErrorProfile::errorRad(double reading_rad) const
{
    const double d = reading_rad - centre_rad;
    double poly = 0.0;
    for (auto it = poly_rad.rbegin(); it != poly_rad.rend(); ++it)
        poly = poly * d + *it; // Horner
    // A non-positive period would divide by zero; such a profile has no sinusoid.
    const double sine = sine_period_rad > 0.0
                            ? sine_amplitude_rad * std::sin(2.0 * kPi * d / sine_period_rad + sine_phase_rad)
                            : 0.0;
    return poly + sine;
}

SimTruth SimTruth::putDownAt(const Placement &nominal) const
{
    const Eigen::Isometry2d error = nominal_placement.fieldFromRobot().inverse() * placement.fieldFromRobot();
    const Eigen::Isometry2d moved = nominal.fieldFromRobot() * error;
    SimTruth t = *this;
    t.nominal_placement = nominal;
    t.placement = {moved.translation().x(), moved.translation().y(),
                   std::atan2(moved.linear()(1, 0), moved.linear()(0, 0))};
    return t;
}

SimTruth SimTruth::nominal(const FieldModel &field)
{
    SimTruth t;
    t.robot_id = "sim-nominal";
    t.field_preset = field.name();
    t.placement = ownPenaltyMarkPlacement(field);
    t.nominal_placement = t.placement;
    t.nominal_geometry = HeadGeometry::naoNominal();
    t.neck_height_mm = t.nominal_geometry.neck_height_mm;
    t.pitch_error = PitchErrorProfile{};
    t.yaw_error_rad = 0.0;
    t.encoder_noise_rad = 0.0;
    t.pixel_noise_sigma_px = 0.0;
    const Intrinsics in = naoV6NominalIntrinsics(kNaoV6Width, kNaoV6Height);
    for (CameraId id : {CameraId::Top, CameraId::Bottom}) {
        CameraTruth &cam = id == CameraId::Top ? t.top : t.bottom;
        cam.intrinsics = in;
        cam.distortion = Distortion::none();
        cam.mount = t.nominal_geometry.mount(id);
    }
    // A perfect picture apart from a faint carpet texture: the texture is part of the scene, not
    // of the camera, and keeps detectors honest on the nominal robot too.
    t.imaging.noise_sigma = 0.0;
    t.imaging.blur_sigma_px = 0.0;
    t.imaging.lighting_gradient = 0.0;
    t.imaging.lighting_angle_rad = 0.0;
    t.imaging.vignetting = 0.0;
    t.imaging.carpet_texture = 0.03;
    t.distractors.clear();
    return t;
}

SimTruth SimTruth::random(std::uint64_t seed, const FieldModel &field)
{
    // The draw order below is part of the format of a seed: changing it changes every seeded
    // robot, so append new draws at the end.
    SimTruth t = nominal(field);
    Draw draw(seed);
    t.robot_id = "sim-" + std::to_string(seed);

    t.pitch_error = randomPitchError(draw);
    t.yaw_error_rad = draw.symmetric(kYawErrorMaxRad);

    // Uniform in the disc: the radius goes with the square root of a uniform number.
    const double r_mm = kPlacementErrorMaxMm * std::sqrt(draw.unit());
    const double angle = draw.uniform(0.0, 2.0 * kPi);
    t.placement.x_mm = t.nominal_placement.x_mm + r_mm * std::cos(angle);
    t.placement.y_mm = t.nominal_placement.y_mm + r_mm * std::sin(angle);
    t.placement.heading_rad = t.nominal_placement.heading_rad + draw.symmetric(kHeadingErrorMaxRad);

    t.neck_height_mm = t.nominal_geometry.neck_height_mm + draw.symmetric(kNeckHeightErrorMaxMm);
    t.top.mount = perturbedMount(draw, t.nominal_geometry.top);
    t.bottom.mount = perturbedMount(draw, t.nominal_geometry.bottom);

    for (CameraTruth *cam : {&t.top, &t.bottom}) {
        cam->intrinsics = perturbedIntrinsics(draw, cam->intrinsics);
        cam->distortion = randomDistortion(draw, cam->intrinsics);
    }

    ImagingTruth &im = t.imaging;
    im.noise_sigma = draw.uniform(1.5, 4.0);
    im.blur_sigma_px = draw.uniform(0.4, 1.0);
    im.lighting_gradient = draw.uniform(0.0, 0.25);
    im.lighting_angle_rad = draw.uniform(0.0, 2.0 * kPi);
    im.vignetting = draw.uniform(0.1, 0.35);
    im.carpet_texture = draw.uniform(0.03, 0.08);

    t.encoder_noise_rad = kEncoderNoiseRad;
    t.pixel_noise_sigma_px = kPixelNoiseSigmaPx;

    t.distractors = randomDistractors(draw, field, t.placement);
    return t;
}

HeadGeometry SimTruth::trueGeometry() const
{
    HeadGeometry g = nominal_geometry;
    g.neck_height_mm = neck_height_mm;
    g.top = top.mount;
    g.bottom = bottom.mount;
    return g;
}

HeadAngles SimTruth::trueAngles(const HeadAngles &reading) const
{
    HeadAngles a;
    a.pitch_rad = reading.pitch_rad + pitch_error.errorRad(reading.pitch_rad);
    a.yaw_rad = reading.yaw_rad + yaw_error_rad;
    return a;
}

CameraView SimTruth::trueView(CameraId cam, const HeadAngles &reading) const
{
    return CameraView(camera(cam).model(), robotFromCamera(trueGeometry(), cam, trueAngles(reading)));
}

double SimTruth::offsetPitchRad() const
{
    return bottom.mount.tilt_rad - top.mount.tilt_rad;
}

double SimTruth::offsetYawRad(const HeadAngles &bottom_reading, const HeadAngles &top_reading) const
{
    // The optical axis's bearing through the true mount, less through the nominal mount, at the
    // true joint angles (the servo's yaw error is common to both cameras).
    const auto turn = [this](CameraId cam, const HeadAngles &reading) {
        HeadGeometry nominal_mount = trueGeometry();
        CameraMount &m = cam == CameraId::Top ? nominal_mount.top : nominal_mount.bottom;
        const CameraMount &n = nominal_geometry.mount(cam);
        m.tilt_rad = n.tilt_rad;
        m.roll_rad = n.roll_rad;
        m.yaw_rad = n.yaw_rad;
        const HeadAngles a = trueAngles(reading);
        const Eigen::Vector3d axis(0.0, 0.0, 1.0); // optical frame
        const Eigen::Vector3d t = robotFromCamera(trueGeometry(), cam, a).linear() * axis;
        const Eigen::Vector3d u = robotFromCamera(nominal_mount, cam, a).linear() * axis;
        return std::remainder(std::atan2(t.y(), t.x()) - std::atan2(u.y(), u.x()), 2.0 * kPi);
    };
    return turn(CameraId::Bottom, bottom_reading) - turn(CameraId::Top, top_reading);
}

CameraMount SimTruth::mountError(CameraId id) const
{
    const CameraMount &m = camera(id).mount, &n = nominal_geometry.mount(id);
    CameraMount e;
    e.offset_mm = m.offset_mm - n.offset_mm;
    e.tilt_rad = m.tilt_rad - n.tilt_rad;
    e.roll_rad = m.roll_rad - n.roll_rad;
    e.yaw_rad = m.yaw_rad - n.yaw_rad;
    return e;
}

double SimTruth::trueCorrectionRad(CameraId id, double reading_rad) const
{
    return pitch_error.errorRad(reading_rad) + mountError(id).tilt_rad;
}

Eigen::Vector2d SimTruth::lensAngleErrorRad(CameraId id, const CameraModel &lens,
                                            const Eigen::Vector2d &pixel) const
{
    const auto angles = [&pixel](const CameraModel &m) -> Eigen::Vector2d {
        auto ideal = m.undistort(pixel);
        if (!ideal)
            return Eigen::Vector2d::Constant(std::numeric_limits<double>::quiet_NaN());
        const Intrinsics &in = m.intrinsics();
        return {std::atan((ideal->x() - in.u0) / in.fx), std::atan((ideal->y() - in.v0) / in.fy)};
    };
    return angles(lens) - angles(camera(id).model());
}

Result<SimTruth> readTruth(const std::string &path)
{
    tinyxml2::XMLDocument doc;
    const tinyxml2::XMLError rc = doc.LoadFile(path.c_str());
    if (rc == tinyxml2::XML_ERROR_FILE_NOT_FOUND || rc == tinyxml2::XML_ERROR_FILE_COULD_NOT_BE_OPENED)
        return makeError(path + ": cannot open the truth file");
    if (rc != tinyxml2::XML_SUCCESS) {
        const char *what = doc.ErrorStr();
        return makeError(path + ":" + std::to_string(doc.ErrorLineNum()) + ": malformed XML: "
                         + (what ? what : "parse error"));
    }
    SimTruth t;
    Error err;
    if (!readDocument(path, doc, t, err))
        return err;
    return t;
}

Status writeTruth(const std::string &path, const SimTruth &t)
{
    tinyxml2::XMLDocument doc;
    doc.InsertEndChild(doc.NewDeclaration());
    doc.InsertEndChild(doc.NewComment(
        " Hidden truth of a simulated robot (docs/simulation.md). Calibration code never reads it. "));
    Writer w(doc);
    tinyxml2::XMLElement *root = doc.NewElement(kRootName);
    doc.InsertEndChild(root);
    w.integer(root, "version", kTruthVersion);

    tinyxml2::XMLElement *e = w.child(root, "robot");
    w.text(e, "id", t.robot_id);
    w.text(e, "field_preset", t.field_preset);

    writePlacement(w, w.child(root, "placement"), t.placement);
    writePlacement(w, w.child(root, "nominal-placement"), t.nominal_placement);

    e = w.child(root, "nominal-geometry");
    w.number(e, "neck_height_mm", t.nominal_geometry.neck_height_mm);
    for (CameraId id : {CameraId::Top, CameraId::Bottom}) {
        tinyxml2::XMLElement *m = w.child(e, "mount");
        w.text(m, "camera", toString(id));
        writeMount(w, m, t.nominal_geometry.mount(id));
    }

    e = w.child(root, "neck");
    w.number(e, "height_mm", t.neck_height_mm);

    e = w.child(root, "servo");
    w.number(e, "yaw_error_rad", t.yaw_error_rad);
    w.number(e, "encoder_noise_rad", t.encoder_noise_rad);
    tinyxml2::XMLElement *pe = w.child(e, "pitch-error");
    w.number(pe, "centre_rad", t.pitch_error.centre_rad);
    w.number(pe, "sine_amplitude_rad", t.pitch_error.sine_amplitude_rad);
    w.number(pe, "sine_period_rad", t.pitch_error.sine_period_rad);
    w.number(pe, "sine_phase_rad", t.pitch_error.sine_phase_rad);
    for (std::size_t i = 0; i < t.pitch_error.poly_rad.size(); ++i) {
        tinyxml2::XMLElement *term = w.child(pe, "term");
        w.integer(term, "power", static_cast<long long>(i));
        w.number(term, "coefficient_rad", t.pitch_error.poly_rad[i]);
    }

    e = w.child(root, "detection");
    w.number(e, "pixel_noise_sigma_px", t.pixel_noise_sigma_px);

    writeCamera(w, root, CameraId::Top, t.top);
    writeCamera(w, root, CameraId::Bottom, t.bottom);

    e = w.child(root, "imaging");
    w.number(e, "noise_sigma_grey", t.imaging.noise_sigma);
    w.number(e, "blur_sigma_px", t.imaging.blur_sigma_px);
    w.number(e, "lighting_gradient_rel", t.imaging.lighting_gradient);
    w.number(e, "lighting_angle_rad", t.imaging.lighting_angle_rad);
    w.number(e, "vignetting_rel", t.imaging.vignetting);
    w.number(e, "carpet_texture_rel", t.imaging.carpet_texture);

    e = w.child(root, "distractors");
    for (const Distractor &d : t.distractors) {
        tinyxml2::XMLElement *c = w.child(e, d.kind == Distractor::Kind::Robot ? "robot" : "ball");
        w.number(c, "x_mm", d.field_xy_mm.x());
        w.number(c, "y_mm", d.field_xy_mm.y());
        w.number(c, "size_mm", d.size_mm);
    }

    if (!w.badValue().empty())
        return makeError(path + ": cannot write the truth: " + w.badValue());

    // Write beside the target and rename over it, so a crash mid-write leaves the old file whole
    // (rename within one directory is atomic on POSIX).
    std::string tmp = path + ".tmp.XXXXXX";
    const int fd = ::mkstemp(tmp.data());
    if (fd < 0)
        return makeError(path + ": cannot create a temporary file: " + std::strerror(errno));
    // mkstemp creates the file 0600; a truth file is not secret, let the usual tools read it.
    (void)::fchmod(fd, 0644);
    FILE *f = ::fdopen(fd, "w");
    if (!f) {
        const int saved = errno;
        ::close(fd);
        std::remove(tmp.c_str());
        return makeError(path + ": cannot open a temporary file: " + std::strerror(saved));
    }
    const bool written = doc.SaveFile(f) == tinyxml2::XML_SUCCESS;
    const bool flushed = std::fflush(f) == 0 && ::fsync(fd) == 0;
    const int saved = errno;
    const bool closed = std::fclose(f) == 0;
    if (!written || !flushed || !closed) {
        std::remove(tmp.c_str());
        return makeError(path + ": writing failed: " + std::strerror(saved));
    }
    if (std::rename(tmp.c_str(), path.c_str()) != 0) {
        const int e2 = errno;
        std::remove(tmp.c_str());
        return makeError(path + ": cannot replace the file: " + std::strerror(e2));
    }
    return Status::success();
}

} // namespace hm
