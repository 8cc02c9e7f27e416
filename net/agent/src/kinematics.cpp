#include "hm/agent/kinematics.h"

#include "xml_scan.h"

#include <cmath>
#include <cstdlib>
#include <fstream>
#include <iterator>
#include <map>

namespace hm::agent {

namespace {

constexpr std::size_t kMaxLinksBytes = 64 * 1024;

struct Vec3 {
    double v[3] = {0.0, 0.0, 0.0};
};
struct Mat3 {
    double m[3][3] = {{1, 0, 0}, {0, 1, 0}, {0, 0, 1}};
};
/// A rigid transform: p' = r * p + t.
struct Pose {
    Mat3 r;
    Vec3 t;
};

Mat3 mul(const Mat3 &a, const Mat3 &b)
{
    Mat3 c;
    for (int i = 0; i < 3; ++i)
        for (int j = 0; j < 3; ++j) {
            c.m[i][j] = 0.0;
            for (int k = 0; k < 3; ++k)
                c.m[i][j] += a.m[i][k] * b.m[k][j];
        }
    return c;
}

Vec3 mul(const Mat3 &a, const Vec3 &p)
{
    Vec3 q;
    for (int i = 0; i < 3; ++i)
        q.v[i] = a.m[i][0] * p.v[0] + a.m[i][1] * p.v[1] + a.m[i][2] * p.v[2];
    return q;
}

Pose compose(const Pose &a, const Pose &b)
{
    Pose c;
    c.r = mul(a.r, b.r);
    const Vec3 bt = mul(a.r, b.t);
    for (int i = 0; i < 3; ++i)
        c.t.v[i] = bt.v[i] + a.t.v[i];
    return c;
}

Pose inverse(const Pose &a)
{
    Pose inv;
    for (int i = 0; i < 3; ++i)
        for (int j = 0; j < 3; ++j)
            inv.r.m[i][j] = a.r.m[j][i];
    const Vec3 t = mul(inv.r, a.t);
    for (int i = 0; i < 3; ++i)
        inv.t.v[i] = -t.v[i];
    return inv;
}

Pose translation(double x, double y, double z)
{
    Pose p;
    p.t.v[0] = x;
    p.t.v[1] = y;
    p.t.v[2] = z;
    return p;
}

/// Rotation about a unit axis (Rodrigues).
Pose rotation(double ax, double ay, double az, double angle)
{
    const double c = std::cos(angle), s = std::sin(angle), k = 1.0 - c;
    Pose p;
    p.r.m[0][0] = c + ax * ax * k;
    p.r.m[0][1] = ax * ay * k - az * s;
    p.r.m[0][2] = ax * az * k + ay * s;
    p.r.m[1][0] = ay * ax * k + az * s;
    p.r.m[1][1] = c + ay * ay * k;
    p.r.m[1][2] = ay * az * k - ax * s;
    p.r.m[2][0] = az * ax * k - ay * s;
    p.r.m[2][1] = az * ay * k + ax * s;
    p.r.m[2][2] = c + az * az * k;
    return p;
}

Pose rotX(double a) { return rotation(1, 0, 0, a); }
Pose rotY(double a) { return rotation(0, 1, 0, a); }
Pose rotZ(double a) { return rotation(0, 0, 1, a); }

/// Torso -> sole of one leg (left: side +1). Pitch joints turn about +y (positive bends the leg
/// backwards, as LoLA's angles do), roll joints about +x; the hip yaw-pitch joint turns about an
/// axis in the y-z plane at 45 degrees, mirrored between the legs.
Pose torsoFromSole(const NaoLinks &l, const JointArray &q, bool left)
{
    const double side = left ? 1.0 : -1.0;
    const double h = std::sqrt(0.5);
    const double hipYawPitch = q[LHipYawPitch]; // one motor drives both legs' joint
    const double hipRoll = q[left ? LHipRoll : RHipRoll];
    const double hipPitch = q[left ? LHipPitch : RHipPitch];
    const double knee = q[left ? LKneePitch : RKneePitch];
    const double anklePitch = q[left ? LAnklePitch : RAnklePitch];
    const double ankleRoll = q[left ? LAnkleRoll : RAnkleRoll];
    Pose p = translation(0.0, side * l.hip_offset_y_mm, -l.hip_offset_z_mm);
    p = compose(p, rotation(0.0, side * h, h, -hipYawPitch));
    p = compose(p, rotX(hipRoll));
    p = compose(p, rotY(hipPitch));
    p = compose(p, translation(0.0, 0.0, -l.thigh_length_mm));
    p = compose(p, rotY(knee));
    p = compose(p, translation(0.0, 0.0, -l.tibia_length_mm));
    p = compose(p, rotY(anklePitch));
    p = compose(p, rotX(ankleRoll));
    return compose(p, translation(0.0, 0.0, -l.foot_height_mm));
}

std::optional<double> number(const std::map<std::string, std::string> &attributes, const std::string &name)
{
    auto it = attributes.find(name);
    if (it == attributes.end() || it->second.empty())
        return std::nullopt;
    char *end = nullptr;
    const double v = std::strtod(it->second.c_str(), &end);
    if (end != it->second.c_str() + it->second.size() || !std::isfinite(v))
        return std::nullopt;
    return v;
}

} // namespace

Result<NaoLinks> parseNaoLinks(const std::string &text)
{
    if (text.size() > kMaxLinksBytes)
        return makeError("links file exceeds " + std::to_string(kMaxLinksBytes) + " bytes");
    std::string why;
    auto elements = xml::scan(text, &why);
    if (!elements)
        return makeError(why);
    NaoLinks links;
    std::map<std::string, double *> lengths{{"NeckOffsetZ", &links.neck_offset_z_mm},
                                            {"HipOffsetY", &links.hip_offset_y_mm},
                                            {"HipOffsetZ", &links.hip_offset_z_mm},
                                            {"ThighLength", &links.thigh_length_mm},
                                            {"TibiaLength", &links.tibia_length_mm},
                                            {"FootHeight", &links.foot_height_mm}};
    std::map<std::string, int> seen;
    bool root = false;
    for (const auto &e : *elements) {
        const std::string at = "line " + std::to_string(e.line) + ": ";
        if (e.name == "nao-links") {
            root = true;
        } else if (e.name == "link") {
            auto name = e.attributes.find("name");
            if (name == e.attributes.end() || !lengths.count(name->second))
                return makeError(at + "<link> without a known name");
            auto mm = number(e.attributes, "mm");
            if (!mm || *mm <= 0.0 || *mm > 1000.0)
                return makeError(at + "<link name=\"" + name->second + "\"> needs mm in (0, 1000]");
            if (seen[name->second]++)
                return makeError(at + "link " + name->second + " given twice");
            *lengths[name->second] = *mm;
        } else if (e.name == "camera") {
            auto name = e.attributes.find("name");
            if (name == e.attributes.end() || (name->second != "top" && name->second != "bottom"))
                return makeError(at + "<camera> needs name top or bottom");
            auto x = number(e.attributes, "x_mm"), y = number(e.attributes, "y_mm"),
                 z = number(e.attributes, "z_mm");
            if (!x || !y || !z || std::abs(*x) > 500.0 || std::abs(*y) > 500.0 || std::abs(*z) > 500.0)
                return makeError(at + "<camera name=\"" + name->second + "\"> needs x_mm, y_mm, z_mm within 500");
            if (seen["camera " + name->second]++)
                return makeError(at + "camera " + name->second + " given twice");
            const bool top = name->second == "top";
            (top ? links.top_x_mm : links.bottom_x_mm) = *x;
            (top ? links.top_y_mm : links.bottom_y_mm) = *y;
            (top ? links.top_z_mm : links.bottom_z_mm) = *z;
        }
    }
    if (!root)
        return makeError("no <nao-links> element");
    for (const auto &[name, value] : lengths) {
        (void)value;
        if (!seen.count(name))
            return makeError("link " + name + " missing");
    }
    for (const char *camera : {"camera top", "camera bottom"})
        if (!seen.count(camera))
            return makeError(std::string(camera) + " missing");
    return links;
}

Result<NaoLinks> loadNaoLinks(const std::string &path)
{
    std::ifstream in(path, std::ios::binary);
    if (!in)
        return makeError("cannot read " + path);
    std::string text;
    text.resize(kMaxLinksBytes + 1);
    in.read(text.data(), std::streamsize(text.size()));
    text.resize(std::size_t(in.gcount()));
    auto links = parseNaoLinks(text);
    if (!links)
        return makeError(path + ": " + links.message());
    return links;
}

double cameraHeightMm(const NaoLinks &l, Camera camera, const JointArray &q)
{
    const bool top = camera == Camera::Top;
    Pose head = translation(0.0, 0.0, l.neck_offset_z_mm);
    head = compose(head, rotZ(q[HeadYaw]));
    head = compose(head, rotY(q[HeadPitch]));
    const Pose torsoFromCamera =
        compose(head, top ? translation(l.top_x_mm, l.top_y_mm, l.top_z_mm)
                          : translation(l.bottom_x_mm, l.bottom_y_mm, l.bottom_z_mm));
    // The robot rests on the foot whose sole is lowest below the torso: the one giving the
    // camera the greater height.
    double best = -1e9;
    for (bool left : {true, false}) {
        const Pose groundFromTorso = inverse(torsoFromSole(l, q, left));
        best = std::max(best, compose(groundFromTorso, torsoFromCamera).t.v[2]);
    }
    return best;
}

} // namespace hm::agent
