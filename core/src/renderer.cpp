#include "hm/core/renderer.h"

#include "hm/core/yuyv.h"

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>
#include <limits>
#include <memory>
#include <mutex>

namespace hm {

namespace {

// Scene colours (BGR, 0..255). They are the look of a typical SPL venue, not field dimensions.
const cv::Vec3f kCarpet(38.f, 128.f, 46.f);
const cv::Vec3f kPaint(232.f, 236.f, 234.f);
const cv::Vec3f kFloor(88.f, 92.f, 96.f);
const cv::Vec3f kWallLow(150.f, 158.f, 168.f);
const cv::Vec3f kWallHigh(205.f, 200.f, 196.f);
const cv::Vec3f kRobotBody(205.f, 208.f, 210.f);
const cv::Vec3f kRobotBand(60.f, 40.f, 190.f);
const cv::Vec3f kBallWhite(235.f, 235.f, 235.f);
const cv::Vec3f kBallBlack(25.f, 25.f, 25.f);

constexpr double kRobotHeightMm = 574.0;
constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr int kEdgeSubsamples = 4; // per axis, for edges of goals, robots and the ball

// The per-pixel loop works in square tiles of pixels: which paint primitives and 3-D objects can
// reach a pixel is decided once per tile, conservatively, so culling never changes a pixel.
constexpr int kTile = 8;

// A cone (camera frame) holding every ray through a tile: all rays within the angle whose
// cosine/sine are cos_a/sin_a of axis. all: no usable bound (a corner outside the lens, or too wide).
struct TileCone {
    Eigen::Vector3d axis = Eigen::Vector3d::UnitZ();
    double cos_a = -1.0, sin_a = 0.0;
    bool all = true;
};

// Camera-frame rays of every pixel centre and corner for one lens. Undistorting 600k pixels is the
// expensive part of a frame, and it depends on the lens only, so it is cached.
struct RayGrid {
    Intrinsics intrinsics;
    Distortion distortion;
    std::vector<Eigen::Vector3f> centres; ///< width x height, NaN outside the lens
    std::vector<Eigen::Vector3f> corners; ///< (width+1) x (height+1), NaN outside the lens
    std::vector<TileCone> cones;          ///< per kTile x kTile tile, row-major
    int tiles_u = 0, tiles_v = 0;

    bool matches(const CameraModel &m) const
    {
        const Intrinsics &a = intrinsics, &b = m.intrinsics();
        const Distortion &d = m.distortion();
        return a.width == b.width && a.height == b.height && a.fx == b.fx && a.fy == b.fy &&
               a.u0 == b.u0 && a.v0 == b.v0 && distortion.model == d.model &&
               distortion.k_u == d.k_u && distortion.k_v == d.k_v;
    }
};

Eigen::Vector3f rayOrNan(const CameraModel &model, double u, double v)
{
    auto r = model.ray({u, v});
    if (!r)
        return Eigen::Vector3f::Constant(std::numeric_limits<float>::quiet_NaN());
    return r->cast<float>();
}

std::shared_ptr<const RayGrid> buildRayGrid(const CameraModel &model)
{
    auto grid = std::make_shared<RayGrid>();
    const Intrinsics &in = model.intrinsics();
    grid->intrinsics = in;
    grid->distortion = model.distortion();
    grid->centres.resize(std::size_t(in.width) * in.height);
    grid->corners.resize(std::size_t(in.width + 1) * (in.height + 1));
    for (int v = 0; v < in.height; ++v)
        for (int u = 0; u < in.width; ++u)
            grid->centres[std::size_t(v) * in.width + u] = rayOrNan(model, u, v);
    for (int v = 0; v <= in.height; ++v)
        for (int u = 0; u <= in.width; ++u)
            grid->corners[std::size_t(v) * (in.width + 1) + u] =
                rayOrNan(model, u - 0.5, v - 0.5);
    // Cones of the tiles from their pixel corners. The tile's rays fill the spherical region the
    // corner rays outline; a margin covers the curvature between sampled corners and float rays.
    grid->tiles_u = (in.width + kTile - 1) / kTile;
    grid->tiles_v = (in.height + kTile - 1) / kTile;
    grid->cones.resize(std::size_t(grid->tiles_u) * grid->tiles_v);
    const int CW = in.width + 1;
    for (int tv = 0; tv < grid->tiles_v; ++tv)
        for (int tu = 0; tu < grid->tiles_u; ++tu) {
            TileCone &cone = grid->cones[std::size_t(tv) * grid->tiles_u + tu];
            const int u0 = tu * kTile, u1 = std::min(u0 + kTile, in.width);
            const int v0 = tv * kTile, v1 = std::min(v0 + kTile, in.height);
            Eigen::Vector3d sum = Eigen::Vector3d::Zero();
            bool finite = true;
            for (int v = v0; v <= v1 && finite; ++v)
                for (int u = u0; u <= u1; ++u) {
                    const Eigen::Vector3f &r = grid->corners[std::size_t(v) * CW + u];
                    if (!std::isfinite(r.x())) {
                        finite = false;
                        break;
                    }
                    sum += r.cast<double>().normalized();
                }
            if (!finite || sum.norm() < 1e-9)
                continue;
            cone.axis = sum.normalized();
            double min_cos = 1.0;
            for (int v = v0; v <= v1; ++v)
                for (int u = u0; u <= u1; ++u)
                    min_cos = std::min(min_cos, cone.axis.dot(
                                                    grid->corners[std::size_t(v) * CW + u]
                                                        .cast<double>()
                                                        .normalized()));
            const double angle = std::acos(std::clamp(min_cos, -1.0, 1.0)) + 1e-4;
            if (angle >= 1.4) // ~80 degrees: the sphere test below assumes a cap
                continue;
            cone.cos_a = std::cos(angle);
            cone.sin_a = std::sin(angle);
            cone.all = false;
        }
    return grid;
}

std::shared_ptr<const RayGrid> rayGridFor(const CameraModel &model)
{
    // A tiny cache: the simulator alternates between two cameras.
    static std::mutex mutex;
    static std::array<std::shared_ptr<const RayGrid>, 4> cache;
    static std::size_t next = 0;
    std::lock_guard<std::mutex> lock(mutex);
    for (const auto &g : cache)
        if (g && g->matches(model))
            return g;
    auto grid = buildRayGrid(model);
    cache[next++ % cache.size()] = grid;
    return grid;
}

// Overlap of the box [c - s/2, c + s/2] with [lo, hi], as a fraction of s.
inline double boxCoverage(double c, double s, double lo, double hi)
{
    if (s <= 1e-9)
        return (c >= lo && c <= hi) ? 1.0 : 0.0;
    const double a = std::max(c - 0.5 * s, lo);
    const double b = std::min(c + 0.5 * s, hi);
    return std::clamp((b - a) / s, 0.0, 1.0);
}

// A straight strip of paint: centre segment from a along t for length len, with square caps.
struct Strip {
    Eigen::Vector2d a;
    Eigen::Vector2d t; ///< unit tangent
    Eigen::Vector2d n; ///< unit normal
    double len;
};

struct Ring {
    Eigen::Vector2d c;
    double r;
};

// Paint primitives of the field in a form the per-pixel loop can use without allocating.
struct Paint {
    std::vector<Strip> strips;
    std::vector<Ring> rings;
    double half_width;
};

Strip makeStrip(const Eigen::Vector2d &a, const Eigen::Vector2d &b)
{
    Strip s;
    const Eigen::Vector2d d = b - a;
    s.len = d.norm();
    s.t = s.len > 0 ? Eigen::Vector2d(d / s.len) : Eigen::Vector2d(1, 0);
    s.n = Eigen::Vector2d(-s.t.y(), s.t.x());
    s.a = a;
    return s;
}

Paint paintOf(const FieldModel &field)
{
    Paint p;
    p.half_width = 0.5 * field.lineWidthMm();
    for (const PaintStrip &s : field.paintStrips()) // lines, and two bars per mark
        p.strips.push_back(makeStrip(s.a, s.b));
    for (const FieldCircle &c : field.circles())
        p.rings.push_back({c.centre, c.radius_mm});
    return p;
}

// Fraction of a pixel covered by paint. g is the ground point of the pixel centre, ju/jv the
// ground displacement of one pixel step in u and v. The pixel's footprint along a direction e is
// approximated by the box |e.ju| + |e.jv| wide, which makes edges sub-pixel exact to first order.
// Only the primitives listed (indices into paint.strips / paint.rings, in order) are considered:
// the caller culls those that cannot reach the pixel, which leaves the result unchanged.
double paintCoverage(const Paint &paint, const int *strips, int n_strips, const int *rings,
                     int n_rings, const Eigen::Vector2d &g, const Eigen::Vector2d &ju,
                     const Eigen::Vector2d &jv)
{
    const double w = paint.half_width;
    double uncovered = 1.0;
    for (int i = 0; i < n_strips; ++i) {
        const Strip &s = paint.strips[std::size_t(strips[i])];
        const Eigen::Vector2d d = g - s.a;
        const double along = d.dot(s.t);
        const double across = d.dot(s.n);
        const double sn = std::abs(s.n.dot(ju)) + std::abs(s.n.dot(jv));
        if (std::abs(across) > w + sn)
            continue;
        const double st = std::abs(s.t.dot(ju)) + std::abs(s.t.dot(jv));
        if (along < -w - st || along > s.len + w + st)
            continue;
        const double c = boxCoverage(across, sn, -w, w) * boxCoverage(along, st, -w, s.len + w);
        uncovered *= 1.0 - c;
    }
    for (int i = 0; i < n_rings; ++i) {
        const Ring &r = paint.rings[std::size_t(rings[i])];
        const Eigen::Vector2d d = g - r.c;
        const double dist = d.norm();
        if (dist < 1e-9)
            continue;
        const Eigen::Vector2d e = d / dist;
        const double s = std::abs(e.dot(ju)) + std::abs(e.dot(jv));
        const double off = dist - r.r;
        if (std::abs(off) > w + s)
            continue;
        uncovered *= 1.0 - boxCoverage(off, s, -w, w);
    }
    return 1.0 - uncovered;
}

// Smooth deterministic value noise in [-1, 1] on the ground plane (carpet texture), from the 24
// hash bits of each lattice point (scaled: bits / 0x7fffff - 1).
inline std::uint32_t hashBits(int x, int y)
{
    std::uint32_t h = std::uint32_t(x) * 374761393u + std::uint32_t(y) * 668265263u;
    h = (h ^ (h >> 13)) * 1274126177u;
    h ^= h >> 16;
    return h & 0xffffff;
}

// The lattice cell last looked up, with its corner bits: neighbouring pixels mostly fall into
// the same cell, so its four hashes are reused.
struct NoiseCell {
    int ix = std::numeric_limits<int>::min(), iy = 0;
    double a = 0, b = 0, c = 0, d = 0;
};

inline double valueNoise(double x, double y, NoiseCell &cell)
{
    // floor() without the libm call (no SSE4.1 at -O2): exact for the carpet's coordinate range.
    int ix = int(x), iy = int(y);
    ix -= x < ix;
    iy -= y < iy;
    if (ix != cell.ix || iy != cell.iy) {
        cell.ix = ix;
        cell.iy = iy;
        cell.a = hashBits(ix, iy);
        cell.b = hashBits(ix + 1, iy);
        cell.c = hashBits(ix, iy + 1);
        cell.d = hashBits(ix + 1, iy + 1);
    }
    const double tx = x - ix, ty = y - iy;
    const double sx = tx * tx * (3 - 2 * tx), sy = ty * ty * (3 - 2 * ty);
    const double a = cell.a, b = cell.b, c = cell.c, d = cell.d;
    const double top = a + (b - a) * sx;
    return (top + ((c + (d - c) * sx) - top) * sy) * (1.0 / double(0x7fffff)) - 1.0;
}

// The carpet texture's lookup state within one frame: one cell per octave.
struct CarpetCells {
    NoiseCell fine, coarse;
};

inline double carpetTexture(const Eigen::Vector2d &g, CarpetCells &cells)
{
    // Fine fibres plus larger patches, as on a real artificial turf.
    // Multiplying by the reciprocals (instead of dividing) shortens the per-pixel dependency chain.
    constexpr double kFine = 1.0 / 18.0, kCoarse = 1.0 / 260.0;
    return 0.6 * valueNoise(g.x() * kFine, g.y() * kFine, cells.fine) +
           0.4 * valueNoise(g.x() * kCoarse, g.y() * kCoarse, cells.coarse);
}

// --- 3-D objects: vertical cylinders (posts, robots), horizontal cylinders (crossbars), spheres.

struct Hit {
    double t = kInf;
    cv::Vec3f colour;
    Label label = Label::Background;
};

struct Object {
    enum class Kind { VerticalCylinder, Segment, Sphere } kind = Kind::VerticalCylinder;
    Eigen::Vector3d a = Eigen::Vector3d::Zero(); ///< base / segment start / sphere centre (mm)
    Eigen::Vector3d b = Eigen::Vector3d::Zero(); ///< segment end
    double radius = 0.0;
    double height = 0.0; ///< vertical cylinder height
    cv::Vec3f colour;
    Label label = Label::Goal;
    bool robot = false;
    bool ball = false;
};

const Eigen::Vector3d kLight = Eigen::Vector3d(-0.3, 0.4, 0.87).normalized();

cv::Vec3f shade(const cv::Vec3f &c, const Eigen::Vector3d &normal)
{
    const double k = 0.72 + 0.28 * std::max(0.0, normal.dot(kLight));
    return c * float(k);
}

void hitVerticalCylinder(const Object &o, const Eigen::Vector3d &c, const Eigen::Vector3d &d,
                         Hit &best)
{
    const double ox = c.x() - o.a.x(), oy = c.y() - o.a.y();
    const double A = d.x() * d.x() + d.y() * d.y();
    if (A < 1e-12)
        return;
    const double B = 2 * (ox * d.x() + oy * d.y());
    const double C = ox * ox + oy * oy - o.radius * o.radius;
    const double disc = B * B - 4 * A * C;
    if (disc < 0)
        return;
    const double t = (-B - std::sqrt(disc)) / (2 * A);
    if (t <= 0 || t >= best.t)
        return;
    const Eigen::Vector3d p = c + t * d;
    if (p.z() < 0 || p.z() > o.height)
        return;
    const Eigen::Vector3d normal = Eigen::Vector3d(p.x() - o.a.x(), p.y() - o.a.y(), 0).normalized();
    best.t = t;
    best.label = o.label;
    cv::Vec3f col = o.colour;
    if (o.robot && p.z() > 0.55 * o.height && p.z() < 0.65 * o.height)
        col = kRobotBand;
    best.colour = shade(col, normal);
}

void hitSegment(const Object &o, const Eigen::Vector3d &c, const Eigen::Vector3d &d, Hit &best)
{
    // Infinite cylinder about the segment axis, clipped to the segment.
    const Eigen::Vector3d axis = (o.b - o.a).normalized();
    const double len = (o.b - o.a).norm();
    const Eigen::Vector3d oc = c - o.a;
    const Eigen::Vector3d dp = d - d.dot(axis) * axis;
    const Eigen::Vector3d op = oc - oc.dot(axis) * axis;
    const double A = dp.squaredNorm();
    if (A < 1e-12)
        return;
    const double B = 2 * dp.dot(op);
    const double C = op.squaredNorm() - o.radius * o.radius;
    const double disc = B * B - 4 * A * C;
    if (disc < 0)
        return;
    const double t = (-B - std::sqrt(disc)) / (2 * A);
    if (t <= 0 || t >= best.t)
        return;
    const Eigen::Vector3d p = c + t * d;
    const double s = (p - o.a).dot(axis);
    if (s < 0 || s > len)
        return;
    const Eigen::Vector3d normal = (p - o.a - s * axis).normalized();
    best.t = t;
    best.label = o.label;
    best.colour = shade(o.colour, normal);
}

void hitSphere(const Object &o, const Eigen::Vector3d &c, const Eigen::Vector3d &d, Hit &best)
{
    const Eigen::Vector3d oc = c - o.a;
    const double B = oc.dot(d);
    const double C = oc.squaredNorm() - o.radius * o.radius;
    const double disc = B * B - C;
    if (disc < 0)
        return;
    const double t = -B - std::sqrt(disc);
    if (t <= 0 || t >= best.t)
        return;
    const Eigen::Vector3d normal = (c + t * d - o.a).normalized();
    // Black patches around the twelve vertices of an icosahedron, like a classic football.
    static const std::array<Eigen::Vector3d, 12> vertices = [] {
        const double phi = (1 + std::sqrt(5.0)) / 2;
        std::array<Eigen::Vector3d, 12> v = {
            Eigen::Vector3d(-1, phi, 0), Eigen::Vector3d(1, phi, 0),  Eigen::Vector3d(-1, -phi, 0),
            Eigen::Vector3d(1, -phi, 0), Eigen::Vector3d(0, -1, phi), Eigen::Vector3d(0, 1, phi),
            Eigen::Vector3d(0, -1, -phi), Eigen::Vector3d(0, 1, -phi), Eigen::Vector3d(phi, 0, -1),
            Eigen::Vector3d(phi, 0, 1),  Eigen::Vector3d(-phi, 0, -1), Eigen::Vector3d(-phi, 0, 1)};
        for (auto &x : v)
            x.normalize();
        return v;
    }();
    bool black = false;
    for (const auto &v : vertices)
        black = black || normal.dot(v) > 0.93;
    best.t = t;
    best.label = Label::Ball;
    best.colour = shade(black ? kBallBlack : kBallWhite, normal);
}

std::vector<Object> sceneObjects(const FieldModel &field, const SimTruth &truth)
{
    std::vector<Object> objects;
    for (const Goal &g : field.goals()) {
        const cv::Vec3f col(float(g.colour_bgr.x()), float(g.colour_bgr.y()), float(g.colour_bgr.z()));
        const double r = 0.5 * g.post_diameter_mm;
        for (const Eigen::Vector2d &p : {g.left_post, g.right_post}) {
            Object o{Object::Kind::VerticalCylinder, {p.x(), p.y(), 0}, Eigen::Vector3d::Zero(), r, g.height_mm, col};
            objects.push_back(o);
        }
        Object bar{Object::Kind::Segment,
                   {g.left_post.x(), g.left_post.y(), g.height_mm - r},
                   {g.right_post.x(), g.right_post.y(), g.height_mm - r},
                   r, 0.0, col};
        objects.push_back(bar);
    }
    for (const Distractor &d : truth.distractors) {
        if (d.kind == Distractor::Kind::Ball) {
            Object o{Object::Kind::Sphere, {d.field_xy_mm.x(), d.field_xy_mm.y(), 0.5 * d.size_mm},
                     Eigen::Vector3d::Zero(), 0.5 * d.size_mm, 0.0, kBallWhite, Label::Ball};
            o.ball = true;
            objects.push_back(o);
        } else {
            Object o{Object::Kind::VerticalCylinder, {d.field_xy_mm.x(), d.field_xy_mm.y(), 0},
                     Eigen::Vector3d::Zero(),
                     0.5 * d.size_mm, kRobotHeightMm, kRobotBody, Label::Robot};
            o.robot = true;
            objects.push_back(o);
        }
    }
    return objects;
}

void traceObjects(const std::vector<Object> &objects, const int *which, int n,
                  const Eigen::Vector3d &c, const Eigen::Vector3d &d, Hit &best)
{
    for (int i = 0; i < n; ++i) {
        const Object &o = objects[std::size_t(which[i])];
        switch (o.kind) {
        case Object::Kind::VerticalCylinder:
            hitVerticalCylinder(o, c, d, best);
            break;
        case Object::Kind::Segment:
            hitSegment(o, c, d, best);
            break;
        case Object::Kind::Sphere:
            hitSphere(o, c, d, best);
            break;
        }
    }
}

cv::Vec3f backgroundColour(const Eigen::Vector3d &d)
{
    // Walls and spectators: brighter higher up.
    const double k = std::clamp(0.5 + 2.0 * d.z(), 0.0, 1.0);
    return kWallLow * float(1 - k) + kWallHigh * float(k);
}


// Bounding spheres of an object's surface: the whole object, and chunks along its axis.
struct Sphere {
    Eigen::Vector3d centre;
    double radius;
};

struct ObjectBounds {
    Sphere whole;
    std::vector<Sphere> parts;
};

Sphere boundOfSpan(const Eigen::Vector3d &a, const Eigen::Vector3d &b, double r)
{
    return {0.5 * (a + b), std::hypot(r, 0.5 * (b - a).norm()) * (1 + 1e-9) + 1e-3};
}

ObjectBounds boundsOf(const Object &o)
{
    ObjectBounds bounds;
    if (o.kind == Object::Kind::Sphere) {
        bounds.whole = {o.a, o.radius * (1 + 1e-9) + 1e-3};
        bounds.parts = {bounds.whole};
        return bounds;
    }
    const Eigen::Vector3d a = o.a;
    const Eigen::Vector3d b =
        o.kind == Object::Kind::Segment ? o.b : Eigen::Vector3d(o.a + Eigen::Vector3d(0, 0, o.height));
    bounds.whole = boundOfSpan(a, b, o.radius);
    const int k = std::max(1, int(std::ceil((b - a).norm() / std::max(2.0 * o.radius, 100.0))));
    for (int i = 0; i < k; ++i)
        bounds.parts.push_back(boundOfSpan(a + (b - a) * (double(i) / k),
                                           a + (b - a) * (double(i + 1) / k), o.radius));
    return bounds;
}

// Whether any ray inside the cone from the camera (origin) can meet the sphere (camera frame).
bool coneMeetsSphere(const TileCone &cone, const Eigen::Vector3d &centre, double radius)
{
    if (cone.all)
        return true;
    const double d2 = centre.squaredNorm();
    if (d2 <= radius * radius)
        return true;
    const double dist = std::sqrt(d2);
    const double sb = radius / dist, cb = std::sqrt(1.0 - sb * sb);
    // angle(centre, axis) <= cone angle + angular radius of the sphere.
    return centre.dot(cone.axis) >= dist * (cone.cos_a * cb - cone.sin_a * sb);
}

// Frame-sized buffers, reused from frame to frame by each rendering thread (allocating them
// afresh cost more in page faults than rendering some of them).
struct Scratch {
    std::vector<Eigen::Vector2d> corner_ground;
    std::vector<char> corner_ok;
    std::vector<char> object_mask;
    std::vector<int> tile_begin;   ///< per tile, into tile_objects (one more entry at the end)
    std::vector<int> tile_objects; ///< indices of the objects each tile's rays can meet
    std::vector<int> strips, rings;
    cv::Mat img, blurred, labels, noise;
};

Scratch &scratch()
{
    thread_local Scratch s;
    return s;
}
} // namespace

Renderer::Renderer(FieldModel field) : m_field(std::move(field)) {}

RenderedFrame Renderer::render(const SimTruth &truth, CameraId camera, const HeadAngles &reading,
                               std::uint64_t seed, const RenderOptions &options) const
{
    return renderView(truth.trueView(camera, reading), truth.placement, truth, seed, options);
}

RenderedFrame Renderer::renderView(const CameraView &view, const Placement &placement,
                                   const SimTruth &truth, std::uint64_t seed,
                                   const RenderOptions &options) const
{
    const CameraModel &model = view.model();
    const Intrinsics &in = model.intrinsics();
    const int W = in.width, H = in.height;
    const auto grid = rayGridFor(model);
    Scratch &sc = scratch();

    // T_field_camera: the robot's placement lifted to 3-D, times T_robot_camera.
    Eigen::Isometry3d field_from_robot = Eigen::Isometry3d::Identity();
    field_from_robot.translation() = Eigen::Vector3d(placement.x_mm, placement.y_mm, 0.0);
    field_from_robot.linear() =
        Eigen::AngleAxisd(placement.heading_rad, Eigen::Vector3d::UnitZ()).toRotationMatrix();
    const Eigen::Isometry3d field_from_camera = field_from_robot * view.robotFromCamera();
    const Eigen::Matrix3d R = field_from_camera.linear();
    const Eigen::Vector3d C = field_from_camera.translation();

    const bool degrade = options.degrade;
    const ImagingTruth &im = truth.imaging;
    const Paint paint = paintOf(m_field);
    const std::vector<Object> objects = sceneObjects(m_field, truth);
    const double carpet_x = 0.5 * m_field.lengthMm() + m_field.borderMm();
    const double carpet_y = 0.5 * m_field.widthMm() + m_field.borderMm();
    // FieldModel::onCarpet, inlined for the per-pixel loop.
    auto onCarpet = [carpet_x, carpet_y](const Eigen::Vector2d &g) {
        return std::abs(g.x()) <= carpet_x && std::abs(g.y()) <= carpet_y;
    };

    // Ground points of the pixel corners, for the pixel footprint on the ground.
    const std::size_t n_corners = grid->corners.size();
    sc.corner_ground.resize(n_corners);
    sc.corner_ok.assign(n_corners, 0);
    Eigen::Vector2d *const corner_ground = sc.corner_ground.data();
    char *const corner_ok = sc.corner_ok.data();
    for (std::size_t i = 0; i < n_corners; ++i) {
        const Eigen::Vector3f &rc = grid->corners[i];
        if (!std::isfinite(rc.x()))
            continue;
        const Eigen::Vector3d d = R * rc.cast<double>();
        if (d.z() > -1e-6)
            continue;
        const double t = -C.z() / d.z();
        corner_ground[i] = (C + t * d).head<2>();
        corner_ok[i] = 1;
    }

    // Which objects each tile's rays can meet: the tile's cone against the objects' bounding
    // spheres, in the camera frame (where the cones are cached with the lens).
    const int TU = grid->tiles_u, TV = grid->tiles_v;
    sc.tile_begin.assign(std::size_t(TU) * TV + 1, 0);
    sc.tile_objects.clear();
    {
        const Eigen::Matrix3d Rt = R.transpose();
        std::vector<ObjectBounds> bounds;
        bounds.reserve(objects.size());
        for (const Object &o : objects) {
            ObjectBounds b = boundsOf(o);
            b.whole.centre = Rt * (b.whole.centre - C);
            for (Sphere &p : b.parts)
                p.centre = Rt * (p.centre - C);
            bounds.push_back(std::move(b));
        }
        for (std::size_t t = 0; t < grid->cones.size(); ++t) {
            sc.tile_begin[t] = int(sc.tile_objects.size());
            const TileCone &cone = grid->cones[t];
            for (std::size_t k = 0; k < bounds.size(); ++k) {
                const ObjectBounds &b = bounds[k];
                if (!coneMeetsSphere(cone, b.whole.centre, b.whole.radius))
                    continue;
                bool meets = b.parts.size() == 1;
                for (std::size_t p = 0; p < b.parts.size() && !meets; ++p)
                    meets = coneMeetsSphere(cone, b.parts[p].centre, b.parts[p].radius);
                if (meets)
                    sc.tile_objects.push_back(int(k));
            }
        }
        sc.tile_begin[grid->cones.size()] = int(sc.tile_objects.size());
    }

    cv::Mat &img = sc.img;
    img.create(H, W, CV_32FC3);
    cv::Mat &labels = sc.labels;
    labels.create(H, W, CV_8UC1);
    labels.setTo(cv::Scalar(0));
    sc.object_mask.assign(std::size_t(W) * H, 0);
    char *const object_mask = sc.object_mask.data();
    const int CW = W + 1;
    const double w = paint.half_width;
    CarpetCells cells;
    // Bounding box of the object pixels, where anti-aliasing has to look for silhouettes.
    int mask_u0 = W, mask_u1 = -1, mask_v0 = H, mask_v1 = -1;

    for (int tv = 0; tv < TV; ++tv) {
        const int v0 = tv * kTile, v1 = std::min(v0 + kTile, H);
        for (int tu = 0; tu < TU; ++tu) {
            const int u0 = tu * kTile, u1 = std::min(u0 + kTile, W);
            // Paint that can touch the tile. A painted pixel has its four corners on the ground;
            // its centre's ground point lies within (the bounding box of) those corners, and
            // paintCoverage looks at most |ju| + |jv| past the paint's edge. Both are bounded by
            // m, the longest horizontal plus the longest vertical corner-to-corner step.
            double lo_x = kInf, lo_y = kInf, hi_x = -kInf, hi_y = -kInf;
            double step_u2 = 0.0, step_v2 = 0.0;
            for (int v = v0; v <= v1; ++v)
                for (int u = u0; u <= u1; ++u) {
                    const std::size_t i = std::size_t(v) * CW + u;
                    if (!corner_ok[i])
                        continue;
                    const Eigen::Vector2d &g = corner_ground[i];
                    lo_x = std::min(lo_x, g.x());
                    hi_x = std::max(hi_x, g.x());
                    lo_y = std::min(lo_y, g.y());
                    hi_y = std::max(hi_y, g.y());
                    if (u < u1 && corner_ok[i + 1])
                        step_u2 = std::max(step_u2, (corner_ground[i + 1] - g).squaredNorm());
                    if (v < v1 && corner_ok[i + CW])
                        step_v2 = std::max(step_v2, (corner_ground[i + CW] - g).squaredNorm());
                }
            sc.strips.clear();
            sc.rings.clear();
            if (lo_x <= hi_x) {
                const double m = (std::sqrt(step_u2) + std::sqrt(step_v2)) * 1.01 + 1e-3;
                const double cx = 0.5 * (lo_x + hi_x), cy = 0.5 * (lo_y + hi_y);
                const double hx = 0.5 * (hi_x - lo_x) + m, hy = 0.5 * (hi_y - lo_y) + m;
                const double reach = w + m;
                for (std::size_t k = 0; k < paint.strips.size(); ++k) {
                    const Strip &s = paint.strips[k];
                    const double dx = cx - s.a.x(), dy = cy - s.a.y();
                    const double across = dx * s.n.x() + dy * s.n.y();
                    const double across_h = hx * std::abs(s.n.x()) + hy * std::abs(s.n.y());
                    if (std::abs(across) - across_h > reach)
                        continue;
                    const double along = dx * s.t.x() + dy * s.t.y();
                    const double along_h = hx * std::abs(s.t.x()) + hy * std::abs(s.t.y());
                    if (along + along_h < -reach || along - along_h > s.len + reach)
                        continue;
                    sc.strips.push_back(int(k));
                }
                for (std::size_t k = 0; k < paint.rings.size(); ++k) {
                    const Ring &r = paint.rings[k];
                    const double ex = std::abs(r.c.x() - cx), ey = std::abs(r.c.y() - cy);
                    const double near = std::hypot(std::max(0.0, ex - hx), std::max(0.0, ey - hy));
                    const double far = std::hypot(ex + hx, ey + hy);
                    if (near > r.r + reach || far < r.r - reach)
                        continue;
                    sc.rings.push_back(int(k));
                }
            }
            const int *const strips = sc.strips.data();
            const int *const rings = sc.rings.data();
            const int n_strips = int(sc.strips.size()), n_rings = int(sc.rings.size());
            const bool any_paint = n_strips + n_rings > 0;
            const std::size_t tile = std::size_t(tv) * TU + tu;
            const int *const tile_objects = sc.tile_objects.data() + sc.tile_begin[tile];
            const int n_objects = sc.tile_begin[tile + 1] - sc.tile_begin[tile];

            for (int v = v0; v < v1; ++v) {
                auto *row = img.ptr<cv::Vec3f>(v);
                auto *lab = labels.ptr<std::uint8_t>(v);
                for (int u = u0; u < u1; ++u) {
                    const Eigen::Vector3f &rc = grid->centres[std::size_t(v) * W + u];
                    if (!std::isfinite(rc.x())) {
                        row[u] = kFloor * 0.2f;
                        continue;
                    }
                    const Eigen::Vector3d d = R * rc.cast<double>();
                    cv::Vec3f colour;
                    Label label = Label::Background;
                    double t_ground = kInf;
                    if (d.z() < -1e-6) {
                        t_ground = -C.z() / d.z();
                        const Eigen::Vector2d g = (C + t_ground * d).head<2>();
                        if (onCarpet(g)) {
                            double tex = degrade ? im.carpet_texture * carpetTexture(g, cells) : 0.0;
                            colour = kCarpet * float(1.0 + tex);
                            label = Label::Field;
                            const std::size_t c00 = std::size_t(v) * CW + u;
                            const std::size_t c10 = c00 + 1, c01 = c00 + CW, c11 = c01 + 1;
                            if (any_paint && corner_ok[c00] && corner_ok[c10] && corner_ok[c01] &&
                                corner_ok[c11]) {
                                const Eigen::Vector2d ju =
                                    0.5 * ((corner_ground[c10] - corner_ground[c00]) +
                                           (corner_ground[c11] - corner_ground[c01]));
                                const Eigen::Vector2d jv =
                                    0.5 * ((corner_ground[c01] - corner_ground[c00]) +
                                           (corner_ground[c11] - corner_ground[c10]));
                                const double cov =
                                    paintCoverage(paint, strips, n_strips, rings, n_rings, g, ju, jv);
                                if (cov > 0) {
                                    colour = colour * float(1 - cov) + kPaint * float(cov);
                                    if (cov >= 0.5)
                                        label = Label::Line;
                                }
                            }
                        } else {
                            colour = kFloor;
                        }
                    } else {
                        colour = backgroundColour(d);
                    }
                    if (n_objects > 0) {
                        Hit hit;
                        hit.t = t_ground;
                        traceObjects(objects, tile_objects, n_objects, C, d, hit);
                        if (hit.label != Label::Background && hit.t < t_ground) {
                            colour = hit.colour;
                            label = hit.label;
                            object_mask[std::size_t(v) * W + u] = 1;
                            mask_u0 = std::min(mask_u0, u);
                            mask_u1 = std::max(mask_u1, u);
                            mask_v0 = std::min(mask_v0, v);
                            mask_v1 = std::max(mask_v1, v);
                        }
                    }
                    row[u] = colour;
                    lab[u] = std::uint8_t(label);
                }
            }
        }
    }

    // Anti-alias the silhouettes of 3-D objects: re-render pixels on an object's edge from a
    // grid of sub-pixel rays. Edges lie within one pixel of an object pixel.
    if (mask_u1 >= 0) {
        for (int v = std::max(0, mask_v0 - 1); v <= std::min(H - 1, mask_v1 + 1); ++v)
            for (int u = std::max(0, mask_u0 - 1); u <= std::min(W - 1, mask_u1 + 1); ++u) {
                const char m = object_mask[std::size_t(v) * W + u];
                const std::uint8_t l = labels.at<std::uint8_t>(v, u);
                bool edge = false;
                for (int dv = -1; dv <= 1 && !edge; ++dv)
                    for (int du = -1; du <= 1; ++du) {
                        const int uu = u + du, vv = v + dv;
                        if (uu < 0 || vv < 0 || uu >= W || vv >= H)
                            continue;
                        if (object_mask[std::size_t(vv) * W + uu] != m ||
                            (m && labels.at<std::uint8_t>(vv, uu) != l)) {
                            edge = true;
                            break;
                        }
                    }
                if (!edge)
                    continue;
                // The sub-pixel rays stay inside the pixel, hence inside its tile's cone.
                const std::size_t tile = std::size_t(v / kTile) * TU + u / kTile;
                const int *const tile_objects = sc.tile_objects.data() + sc.tile_begin[tile];
                const int n_objects = sc.tile_begin[tile + 1] - sc.tile_begin[tile];
                // Sub-pixel rays: bilinear between the pixel's corner rays (a pixel is small
                // enough for the lens to be linear across it), exact where a corner is missing.
                const std::size_t c00 = std::size_t(v) * CW + u;
                const Eigen::Vector3d k00 = grid->corners[c00].cast<double>();
                const Eigen::Vector3d k10 = grid->corners[c00 + 1].cast<double>();
                const Eigen::Vector3d k01 = grid->corners[c00 + CW].cast<double>();
                const Eigen::Vector3d k11 = grid->corners[c00 + CW + 1].cast<double>();
                const bool interpolate = std::isfinite(k00.x()) && std::isfinite(k10.x()) &&
                                         std::isfinite(k01.x()) && std::isfinite(k11.x());
                cv::Vec3f sum(0, 0, 0);
                int n = 0;
                for (int sv = 0; sv < kEdgeSubsamples; ++sv)
                    for (int su = 0; su < kEdgeSubsamples; ++su) {
                        const double fu = (su + 0.5) / kEdgeSubsamples;
                        const double fv = (sv + 0.5) / kEdgeSubsamples;
                        Eigen::Vector3d ray_camera;
                        if (interpolate) {
                            ray_camera = ((1 - fv) * ((1 - fu) * k00 + fu * k10) +
                                          fv * ((1 - fu) * k01 + fu * k11))
                                             .normalized();
                        } else {
                            auto ray = model.ray({u - 0.5 + fu, v - 0.5 + fv});
                            if (!ray)
                                continue;
                            ray_camera = *ray;
                        }
                        const Eigen::Vector3d d = R * ray_camera;
                        Hit hit;
                        cv::Vec3f base;
                        if (d.z() < -1e-6) {
                            hit.t = -C.z() / d.z();
                            const Eigen::Vector2d g = (C + hit.t * d).head<2>();
                            if (onCarpet(g)) {
                                const bool on_paint = m_field.signedDistanceToPaint(g) < 0;
                                const double tex =
                                    degrade ? im.carpet_texture * carpetTexture(g, cells) : 0.0;
                                base = on_paint ? kPaint : kCarpet * float(1.0 + tex);
                            } else {
                                base = kFloor;
                            }
                        } else {
                            base = backgroundColour(d);
                        }
                        const double t_ground = hit.t;
                        traceObjects(objects, tile_objects, n_objects, C, d, hit);
                        sum += (hit.label != Label::Background && hit.t < t_ground) ? hit.colour
                                                                                    : base;
                        ++n;
                    }
                if (n > 0)
                    img.at<cv::Vec3f>(v, u) = sum * (1.0f / n);
            }
    }

    if (degrade) {
        // Lighting gradient and vignetting act on the light reaching the sensor, then the optics
        // blur it, then the sensor adds noise.
        const double cu = std::cos(im.lighting_angle_rad), cv_ = std::sin(im.lighting_angle_rad);
        const double half_diag = 0.5 * std::hypot(W, H);
        for (int v = 0; v < H; ++v) {
            auto *row = img.ptr<cv::Vec3f>(v);
            const double dv = (v - in.v0) / half_diag;
            for (int u = 0; u < W; ++u) {
                const double du = (u - in.u0) / half_diag;
                const double gain = (1.0 + im.lighting_gradient * 0.5 * (du * cu + dv * cv_)) *
                                    (1.0 - im.vignetting * (du * du + dv * dv));
                row[u] *= float(gain);
            }
        }
        if (im.blur_sigma_px > 0.05) {
            cv::GaussianBlur(img, sc.blurred, cv::Size(0, 0), im.blur_sigma_px);
            cv::swap(img, sc.blurred);
        }
        if (im.noise_sigma > 0) {
            cv::Mat &noise = sc.noise;
            noise.create(H, W, CV_32FC3);
            cv::RNG rng(seed ^ 0x9e3779b97f4a7c15ULL);
            rng.fill(noise, cv::RNG::NORMAL, 0.0, im.noise_sigma);
            img += noise;
        }
    }

    RenderedFrame frame;
    img.convertTo(frame.bgr, CV_8UC3); // saturating, rounds to nearest
    frame.yuyv = bgrToYuyv(frame.bgr);
    if (options.labels)
        frame.labels = labels.clone();
    return frame;
}

} // namespace hm
