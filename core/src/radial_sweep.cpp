#include "hm/core/radial_sweep.h"

#include "hm/core/parallel.h"
#include "hm/core/units.h"

#include <algorithm>
#include <chrono>
#include <ctime>
#include <cmath>
#include <limits>
#include <map>
#include <random>

namespace hm {

namespace {

// Along a field arm, the image direction is measured over this length (mm): long enough to be
// well defined, short enough to stay near the corner where the detector fits the arms.
constexpr double kArmProbeMm = 200.0;
// Detected arm directions must agree with the predicted ones to within this angle.
constexpr double kArmAngleTolRad = 0.45;
// Spacing of simulated arm samples in the image, like the detector's trace step.
constexpr double kSimArmSpacingPx = 3.0;
// The detector fits arms only from where the other line's paint is clear; the simulation skips
// the same neighbourhood of the corner.
constexpr double kSimArmStartPx = 15.0;
// Junctions other than the swept corner are used when they lie this far inside the image, where
// the detector sees enough of their arms.
constexpr double kLandmarkMarginPx = 20.0;
// How far outside the image (fraction of its width) a predicted corner is still looked for.
constexpr double kPredictionMarginFraction = 0.2;
// A detected junction is taken for a field junction when it has the same type and lies within
// this distance of the prediction corrected by the swept corner's offset in the same frame, and
// no other junction of the field is predicted within twice the distance (no ambiguity).
constexpr double kLandmarkGatePx = 25.0;

// Assignment of two detected arm directions to two predicted ones; -1 if they do not agree.
std::array<int, 2> matchArms(const DetectedJunction &d, const std::array<Eigen::Vector2d, 2> &pred)
{
    std::array<int, 2> best{-1, -1};
    if (d.arms.size() != 2)
        return best;
    auto angle = [](const Eigen::Vector2d &a, const Eigen::Vector2d &b) {
        return std::acos(std::clamp(a.normalized().dot(b.normalized()), -1.0, 1.0));
    };
    const double straight = angle(d.arms[0].direction, pred[0]) + angle(d.arms[1].direction, pred[1]);
    const double crossed = angle(d.arms[1].direction, pred[0]) + angle(d.arms[0].direction, pred[1]);
    const std::array<int, 2> order = straight <= crossed ? std::array<int, 2>{0, 1}
                                                         : std::array<int, 2>{1, 0};
    for (int k = 0; k < 2; ++k)
        if (angle(d.arms[std::size_t(order[std::size_t(k)])].direction, pred[std::size_t(k)]) >
            kArmAngleTolRad)
            return best;
    return order;
}

// Pixel distance from the corner to where arm k's paint ends, minus a margin for the nominal
// model's error; unbounded when the end is outside the image or behind the camera.
double armReachPx(const FieldModel &field, const CameraView &view, const Placement &placement,
                  const Junction &corner, int k, const CornerPrediction &pred)
{
    double len = 0.0;
    for (double s = 10.0; s < 12000.0; s += 10.0) {
        if (field.signedDistanceToPaint(corner.position + s * corner.arms[std::size_t(k)]) >
            -0.4 * field.lineWidthMm())
            break;
        len = s;
    }
    auto end = view.groundToPixel(placement.toRobot(corner.position + len * corner.arms[std::size_t(k)]));
    if (!end || !view.inImage(*end))
        return 1e18;
    return 0.9 * (*end - pred.pixel).norm() - 15.0;
}

// The field's other junctions found in a frame: each predicted (nominal model, shifted by the
// swept corner's offset) in the image, matched to the nearest detection of its type within the
// gate when no other field junction is predicted nearby.
std::vector<RadialLandmark> matchLandmarks(const FieldModel &field, const CameraView &view,
                                           const Placement &placement, const Junction &corner,
                                           const std::vector<DetectedJunction> &detections,
                                           std::size_t corner_detection,
                                           const Eigen::Vector2d &offset)
{
    struct Predicted {
        const Junction *junction;
        Eigen::Vector2d px;
    };
    std::vector<Predicted> predicted;
    for (const Junction &j : field.junctions()) {
        if ((j.position - corner.position).norm() < 1.0)
            continue;
        auto px = view.groundToPixel(placement.toRobot(j.position));
        if (px && view.inImage(*px + offset, -2.0 * kLandmarkGatePx))
            predicted.push_back({&j, *px + offset});
    }
    std::vector<RadialLandmark> out;
    std::vector<bool> used(detections.size(), false);
    used[corner_detection] = true;
    for (const Predicted &p : predicted) {
        if (!view.inImage(p.px, kLandmarkMarginPx))
            continue;
        const bool ambiguous = std::any_of(predicted.begin(), predicted.end(), [&](const Predicted &q) {
            return q.junction != p.junction && (q.px - p.px).norm() < 2.0 * kLandmarkGatePx;
        });
        if (ambiguous)
            continue;
        int best = -1;
        double best_d = kLandmarkGatePx;
        for (std::size_t i = 0; i < detections.size(); ++i) {
            const double d = (detections[i].pixel - p.px).norm();
            if (!used[i] && detections[i].type == p.junction->type && d < best_d) {
                best_d = d;
                best = int(i);
            }
        }
        if (best < 0)
            continue;
        used[std::size_t(best)] = true;
        out.push_back({p.junction->position, detections[std::size_t(best)].pixel,
                       detections[std::size_t(best)].sigma_px});
    }
    return out;
}

} // namespace

CornerPrediction predictCorner(const CameraView &view, const Placement &placement,
                               const Junction &corner)
{
    CornerPrediction p;
    auto c = view.groundToPixel(placement.toRobot(corner.position));
    if (!c)
        return p;
    p.pixel = *c;
    for (std::size_t k = 0; k < 2 && k < corner.arms.size(); ++k) {
        auto a = view.groundToPixel(placement.toRobot(corner.position + kArmProbeMm * corner.arms[k]));
        if (!a)
            return p;
        p.arm_dir_px[k] = (*a - *c).normalized();
    }
    // The nominal model misses the true pixel by tens of pixels (placement, servo, lens), and the
    // plan aims past the image edges on purpose: a corner predicted a little outside may be in.
    const Intrinsics &in = view.model().intrinsics();
    p.visible = view.inImage(p.pixel, -kPredictionMarginFraction * in.width);
    return p;
}

std::vector<int> trackCorner(const std::vector<std::vector<DetectedJunction>> &detections,
                             const std::vector<CornerPrediction> &predictions, double gate_px)
{
    std::vector<int> match(detections.size(), -1);
    std::vector<std::size_t> matched;
    std::vector<Eigen::Vector2d> offset(detections.size(), Eigen::Vector2d::Zero());
    for (std::size_t v = 0; v < detections.size() && v < predictions.size(); ++v) {
        const CornerPrediction &pr = predictions[v];
        if (!pr.visible)
            continue;
        // Offset of the matched view whose prediction lies nearest: lens and servo errors vary
        // smoothly over the image, so a neighbour's offset is the best guess.
        Eigen::Vector2d off = Eigen::Vector2d::Zero();
        double nearest = 1e18;
        for (std::size_t m : matched) {
            const double d = (predictions[m].pixel - pr.pixel).norm();
            if (d < nearest) {
                nearest = d;
                off = offset[m];
            }
        }
        // Before anything is matched the placement error alone may move the corner far.
        const double gate = matched.empty() ? 2.0 * gate_px : gate_px;
        const Eigen::Vector2d expect = pr.pixel + off;
        double best = gate;
        for (std::size_t i = 0; i < detections[v].size(); ++i) {
            const DetectedJunction &d = detections[v][i];
            if (d.type != JunctionType::L)
                continue;
            const double dist = (d.pixel - expect).norm();
            if (dist < best && matchArms(d, pr.arm_dir_px)[0] >= 0) {
                best = dist;
                match[v] = int(i);
            }
        }
        if (match[v] >= 0) {
            offset[v] = detections[v][std::size_t(match[v])].pixel - pr.pixel;
            matched.push_back(v);
        }
    }
    return match;
}

namespace {

// Consecutive frames recorded at one nominal placement are one put-down. A manifest may have
// rounded the numbers; two placements this close are one in any case.
bool samePlacement(const Placement &a, const Placement &b)
{
    return std::abs(a.x_mm - b.x_mm) < 1.0 && std::abs(a.y_mm - b.y_mm) < 1.0 &&
           std::abs(std::remainder(a.heading_rad - b.heading_rad, 2.0 * kPi)) < 1e-3;
}

struct CentredJunction {
    Junction junction;
    double distance_px = 0.0; ///< of its nominal prediction from the image centre
};

// The L junction whose nominal prediction lies nearest the image centre of this view.
std::optional<CentredJunction> centredL(const FieldModel &field, const CameraView &view,
                                        const Placement &placement)
{
    std::optional<CentredJunction> best;
    const Intrinsics &in = view.model().intrinsics();
    for (const Junction &j : field.junctions()) {
        if (j.type != JunctionType::L)
            continue;
        const CornerPrediction p = predictCorner(view, placement, j);
        if (!p.visible)
            continue;
        const double d = (p.pixel - Eigen::Vector2d(in.u0, in.v0)).norm();
        if (!best || d < best->distance_px)
            best = CentredJunction{j, d};
    }
    return best;
}

} // namespace

Result<std::vector<RadialSweepFrames>> radialSweeps(const ImageSet &set, CameraId camera)
{
    std::vector<RadialSweepFrames> out;
    // Put-downs are counted over every frame that records a placement, whatever its camera and
    // purpose: the robot moved whenever the placement changes from one such frame to the next.
    const Placement *last = nullptr;
    int put_down = -1, out_put_down = -1;
    for (std::size_t i = 0; i < set.frames.size(); ++i) {
        const FrameInfo &f = set.frames[i];
        const bool ours = f.camera == camera && f.purpose == Purpose::RadialSweep;
        if (ours && !f.placement)
            return makeError(set.dir + "/" + f.file +
                             ": a radial-sweep frame must record the robot's placement");
        if (!f.placement)
            continue;
        const Placement &p = f.placement->placement;
        if (!last || !samePlacement(*last, p))
            ++put_down;
        last = &p;
        if (!ours)
            continue;
        if (out.empty() || out_put_down != put_down) {
            out.push_back(RadialSweepFrames{p, {}});
            out_put_down = put_down;
        }
        out.back().frames.push_back(i);
    }
    return out;
}

std::optional<Junction> sweepTarget(const FieldModel &field, const CameraView &first_view,
                                    const Placement &placement)
{
    auto c = centredL(field, first_view, placement);
    return c ? std::optional<Junction>(c->junction) : std::nullopt;
}

Result<RadialSweepMeasurement> measureRadialSweep(const ImageSet &set, CameraId camera,
                                            const FieldModel &field, int sweep_id,
                                            const Intrinsics &nominal,
                                            const HeadGeometry &geometry,
                                            const std::vector<std::size_t> &only)
{
    RadialSweepMeasurement m;
    std::vector<const FrameInfo *> frames;
    if (only.empty()) {
        for (const FrameInfo &f : set.frames)
            if (f.camera == camera && f.purpose == Purpose::RadialSweep)
                frames.push_back(&f);
    } else {
        for (std::size_t i : only) {
            if (i >= set.frames.size())
                return makeError(set.dir + ": radial sweep frame index " + std::to_string(i) +
                                 " is beyond the set's " + std::to_string(set.frames.size()) +
                                 " frames");
            frames.push_back(&set.frames[i]);
        }
    }
    m.frames = int(frames.size());
    if (frames.empty())
        return m;
    const CameraModel pinhole(nominal);
    auto viewOf = [&](const FrameInfo &f) {
        return CameraView(pinhole, robotFromCamera(geometry, camera, f.head));
    };
    for (const FrameInfo *f : frames)
        if (!f->placement)
            return makeError(set.dir + "/" + f->file +
                             ": a radial-sweep frame must record the robot's placement");
    // The swept corner is the one a view centres, whichever frame that is: a capture tool may
    // take the shots in any order (by head travel, say). Another corner of the field may pass
    // through the image centre in some view as well (spl2020 robot 1's top camera: the field
    // corner 1.9 px from the centre in one view, the swept corner 0.3-1.9 px in the first, and in
    // one noise draw of three the field corner won and 28 views of 95 were kept). So of the
    // corners a view centres about as well as the best (within a tenth of the image width), the
    // one the sweep keeps in view most often; then the one nearer the centre.
    struct Candidate {
        CentredJunction centred;
        int in_view = 0;
    };
    std::vector<Candidate> candidates;
    for (const FrameInfo *f : frames) {
        auto c = centredL(field, viewOf(*f), f->placement->placement);
        if (!c)
            continue;
        auto same = std::find_if(candidates.begin(), candidates.end(), [&](const Candidate &k) {
            return (k.centred.junction.position - c->junction.position).norm() < 1.0;
        });
        if (same == candidates.end())
            candidates.push_back({*c});
        else
            same->centred.distance_px = std::min(same->centred.distance_px, c->distance_px);
    }
    if (candidates.empty())
        return makeError(set.dir + ": no L corner of the field is in view of any " +
                         toString(camera) + " radial-sweep frame");
    double nearest_px = std::numeric_limits<double>::infinity();
    for (const Candidate &k : candidates)
        nearest_px = std::min(nearest_px, k.centred.distance_px);
    const Candidate *target = nullptr;
    for (Candidate &k : candidates) {
        if (k.centred.distance_px > nearest_px + 0.1 * nominal.width)
            continue;
        for (const FrameInfo *f : frames)
            k.in_view += predictCorner(viewOf(*f), f->placement->placement, k.centred.junction).visible ? 1 : 0;
        if (!target || k.in_view > target->in_view ||
            (k.in_view == target->in_view && k.centred.distance_px < target->centred.distance_px))
            target = &k;
    }
    m.corner = target->centred.junction;

    // Frames are loaded and searched on all cores, each into its own slot (the same result
    // whatever the thread count); problems are then reported in frame order.
    std::vector<std::vector<DetectedJunction>> detections(frames.size());
    std::vector<std::string> load_errors(frames.size());
    parallelFor(int(frames.size()), [&](int i) {
        auto bgr = set.loadBgr(*frames[std::size_t(i)]);
        if (!bgr)
            load_errors[std::size_t(i)] = frames[std::size_t(i)]->file + ": " + bgr.message();
        else
            detections[std::size_t(i)] = detectJunctions(*bgr);
    });
    std::vector<CornerPrediction> predictions;
    for (std::size_t i = 0; i < frames.size(); ++i) {
        if (!load_errors[i].empty())
            m.problems.push_back(load_errors[i]);
        predictions.push_back(predictCorner(viewOf(*frames[i]), frames[i]->placement->placement, m.corner));
    }
    const std::vector<int> match = trackCorner(detections, predictions);
    for (std::size_t v = 0; v < frames.size(); ++v) {
        const FrameInfo &f = *frames[v];
        if (!predictions[v].visible) {
            m.problems.push_back(f.file + ": the corner is predicted outside the image");
            continue;
        }
        if (match[v] < 0) {
            // Say whether nothing was there or an L whose arms run elsewhere (another junction
            // of the field, or the swept corner hidden and a neighbour seen).
            const DetectedJunction *near = nullptr;
            double near_px = 160.0; // twice the tracker's gate
            for (const DetectedJunction &d : detections[v]) {
                const double dist = (d.pixel - predictions[v].pixel).norm();
                if (d.arms.size() == 2 && dist < near_px) {
                    near = &d;
                    near_px = dist;
                }
            }
            const std::string at = std::to_string(int(predictions[v].pixel.x())) + ", " +
                                   std::to_string(int(predictions[v].pixel.y()));
            m.problems.push_back(
                f.file + ": lost the L corner " +
                (near ? "(an L junction at " + std::to_string(int(near->pixel.x())) + ", " +
                            std::to_string(int(near->pixel.y())) + " near the predicted " + at +
                            ", but its arms do not run along the corner's lines: another junction, "
                            "or the corner hidden)"
                      : "(no L junction near " + at + ")"));
            continue;
        }
        const DetectedJunction &d = detections[v][std::size_t(match[v])];
        const std::array<int, 2> arms = matchArms(d, predictions[v].arm_dir_px);
        RadialObservation o;
        o.frame = set.dir + "/" + f.file;
        o.sweep = sweep_id;
        o.camera = camera;
        o.head = f.head;
        o.nominal_placement = f.placement->placement;
        o.corner_field_mm = m.corner.position;
        o.arm_field_dir = {m.corner.arms[0], m.corner.arms[1]};
        o.corner_px = d.pixel;
        o.corner_sigma_px = d.sigma_px;
        const CameraView nominal_view = viewOf(f);
        o.landmarks = matchLandmarks(field, nominal_view, f.placement->placement, m.corner,
                                     detections[v], std::size_t(match[v]),
                                     d.pixel - predictions[v].pixel);
        for (int k = 0; k < 2; ++k) {
            // A trace may run on past the arm's end into the next line at a junction; keep only
            // points well short of where the field says the arm's paint ends.
            const double reach = armReachPx(field, nominal_view, f.placement->placement, m.corner, k,
                                            predictions[v]);
            for (const Eigen::Vector2d &p : d.arms[std::size_t(arms[std::size_t(k)])].points_px)
                if ((p - d.pixel).norm() <= reach)
                    o.arm_px[std::size_t(k)].push_back(p);
        }
        m.views.push_back(std::move(o));
    }
    return m;
}

std::vector<RadialObservation> simulateRadialObservations(const SimTruth &truth,
                                                          const FieldModel &field, CameraId camera,
                                                          const Junction &corner,
                                                          const std::vector<HeadAngles> &commands,
                                                          double sigma_px, std::uint64_t seed)
{
    std::mt19937_64 rng(seed);
    std::normal_distribution<double> noise(0.0, 1.0);
    std::vector<RadialObservation> out;
    int index = 0;
    for (const HeadAngles &command : commands) {
        const CameraView view = truth.trueView(camera, command);
        RadialObservation o;
        o.frame = "sim-" + std::to_string(index++);
        o.camera = camera;
        o.head = command;
        o.head.yaw_rad += truth.encoder_noise_rad * noise(rng);
        o.head.pitch_rad += truth.encoder_noise_rad * noise(rng);
        o.nominal_placement = truth.nominal_placement;
        o.corner_field_mm = corner.position;
        o.arm_field_dir = {corner.arms[0], corner.arms[1]};
        auto c = view.groundToPixel(truth.placement.toRobot(corner.position));
        if (!c || !view.inImage(*c, 3.0))
            continue;
        o.corner_px = *c + sigma_px * Eigen::Vector2d(noise(rng), noise(rng));
        o.corner_sigma_px = sigma_px;
        for (int k = 0; k < 2; ++k) {
            Eigen::Vector2d last = *c;
            for (double s = 5.0; s < 8000.0; s += 5.0) {
                const Eigen::Vector2d f = corner.position + s * corner.arms[std::size_t(k)];
                if (field.signedDistanceToPaint(f) > -0.4 * field.lineWidthMm())
                    break; // the arm's line ended
                auto px = view.groundToPixel(truth.placement.toRobot(f));
                if (!px || !view.inImage(*px, 3.0))
                    break;
                if ((*px - *c).norm() < kSimArmStartPx || (*px - last).norm() < kSimArmSpacingPx)
                    continue;
                last = *px;
                o.arm_px[std::size_t(k)].push_back(*px + sigma_px * Eigen::Vector2d(noise(rng), noise(rng)));
            }
            // An arm that leaves the image at once carries nothing; the corner still counts.
            if (o.arm_px[std::size_t(k)].size() < 4)
                o.arm_px[std::size_t(k)].clear();
        }
        // The other junctions in view, as the detector reports them away from the image edge.
        for (const Junction &j : field.junctions()) {
            if ((j.position - corner.position).norm() < 1.0)
                continue;
            auto px = view.groundToPixel(truth.placement.toRobot(j.position));
            if (!px || !view.inImage(*px, kLandmarkMarginPx))
                continue;
            o.landmarks.push_back({j.position, *px + sigma_px * Eigen::Vector2d(noise(rng), noise(rng)),
                                   sigma_px});
        }
        out.push_back(std::move(o));
    }
    return out;
}

namespace {

// Why frames gave no view, for a fit that failed for want of views: each kind of problem with
// its count and first frame ("lost the L corner (no L junction ...)" and the like).
std::string summariseFrameProblems(const std::vector<std::string> &problems, int frames)
{
    if (problems.empty())
        return "";
    std::map<std::string, std::pair<int, std::string>> kinds; // kind -> (count, first example)
    std::vector<std::string> order;
    for (const std::string &p : problems) {
        // "DIR/frames/0007.png: lost the L corner (an L junction at ...": the kind is the text
        // after the frame up to the first digit or parenthesis.
        const std::size_t colon = p.find(": ");
        std::string kind = colon == std::string::npos ? p : p.substr(colon + 2);
        const std::size_t cut = kind.find_first_of("(0123456789");
        if (cut != std::string::npos)
            kind = kind.substr(0, cut);
        while (!kind.empty() && kind.back() == ' ')
            kind.pop_back();
        auto [it, fresh] = kinds.try_emplace(kind, 0, p);
        if (fresh)
            order.push_back(kind);
        ++it->second.first;
    }
    std::string out = "; of " + std::to_string(frames) + " frames";
    for (const std::string &k : order)
        out += ", " + std::to_string(kinds[k].first) + " " + k + " (first: " + kinds[k].second + ")";
    return out;
}

} // namespace

Result<IntrinsicCalibration> calibrateIntrinsics(const std::vector<std::string> &dirs,
                                                 const std::optional<RobotConfig> &existing,
                                                 const std::function<void(int, int)> &progress,
                                                 const std::optional<CameraId> &only,
                                                 ImageSetDigests *digests)
{
    if (dirs.empty())
        return makeError("intrinsic fit: no image set given");
    IntrinsicCalibration cal;
    if (existing)
        cal.config = *existing;
    std::vector<ImageSet> sets;
    for (const std::string &d : dirs) {
        auto set = ImageSet::read(d);
        if (!set)
            return set.error();
        if (cal.config.robot_id.empty())
            cal.config.robot_id = set->robot_id;
        sets.push_back(std::move(*set));
    }
    int total = 0;
    for (const ImageSet &s : sets)
        for (const FrameInfo &f : s.frames)
            total += f.purpose == Purpose::RadialSweep && (!only || f.camera == *only) ? 1 : 0;
    if (total == 0)
        return makeError(only ? "intrinsic fit: none of the image sets has radial-sweep frames of the " +
                                    toString(*only) + " camera"
                              : "intrinsic fit: none of the image sets has radial-sweep frames");

    int done = 0;
    Provenance prov;
    prov.fit = "intrinsic";
#ifdef HM_VERSION
    prov.tool_version = HM_VERSION;
#endif
    {
        const std::time_t now = std::chrono::system_clock::to_time_t(std::chrono::system_clock::now());
        char buf[32];
        std::strftime(buf, sizeof buf, "%Y-%m-%dT%H:%M:%SZ", std::gmtime(&now));
        prov.date_utc = buf;
    }
    for (const std::string &d : dirs) {
        auto digest = digests ? digests->of(d) : imageSetDigest(d);
        if (digest)
            prov.imageset_digests.push_back(*digest);
    }
    for (CameraId cam : {CameraId::Bottom, CameraId::Top}) {
        if (only && cam != *only)
            continue;
        CameraIntrinsicResult res;
        res.camera = cam;
        std::vector<RadialObservation> views;
        std::optional<Intrinsics> start;
        int sweep_id = 0;
        for (std::size_t i = 0; i < sets.size(); ++i) {
            const ImageSet &set = sets[i];
            auto field = FieldModel::preset(set.field_preset);
            if (!field)
                return Error{set.dir + ": " + field.message()};
            int w = 640, h = 480;
            for (const FrameInfo &f : set.frames)
                if (f.camera == cam && f.purpose == Purpose::RadialSweep) {
                    w = f.width;
                    h = f.height;
                    break;
                }
            Intrinsics nominal = naoV6NominalIntrinsics(w, h);
            const auto &lens = cal.config.camera(cam).lens;
            if (lens && lens->intrinsics.width == w && lens->intrinsics.height == h)
                nominal = lens->intrinsics;
            if (!start)
                start = nominal;
            auto sweeps = radialSweeps(set, cam);
            if (!sweeps)
                return sweeps.error();
            // Each put-down of each set is its own sweep: its own corner and put-down error.
            for (const RadialSweepFrames &sweep : *sweeps) {
                auto m = measureRadialSweep(set, cam, *field, sweep_id++, nominal,
                                            HeadGeometry::naoNominal(), sweep.frames);
                if (!m)
                    return m.error();
                res.frames += m->frames;
                ++res.sweeps;
                done += m->frames;
                if (progress && m->frames > 0)
                    progress(done, total);
                for (auto &p : m->problems)
                    res.problems.push_back(set.dir + "/" + p);
                for (auto &v : m->views)
                    views.push_back(std::move(v));
            }
        }
        if (res.frames == 0)
            continue;
        RadialFitOptions options;
        options.camera = cam;
        options.initial = *start;
        auto choice = fitRadialChoosingModel(views, options, 3);
        if (!choice) {
            cal.problems.push_back(toString(cam) + " camera: " + choice.message() +
                                   summariseFrameProblems(res.problems, res.frames));
            continue;
        }
        res.choice = std::move(*choice);
        const RadialFit &fit = res.choice.chosen;
        LensCalibration lc;
        lc.intrinsics = fit.intrinsics;
        lc.distortion = fit.distortion;
        lc.intrinsics_std = fit.intrinsics_std;
        lc.k_u_std = fit.k_u_std;
        lc.k_v_std = fit.k_v_std;
        lc.rms_px = fit.rms_px;
        lc.views = fit.views;
        cal.config.camera(cam).lens = lc;
        prov.figures[toString(cam) + "_rms_px"] = fit.rms_px;
        prov.figures[toString(cam) + "_arm_rms_px"] = fit.arm_rms_px;
        prov.figures[toString(cam) + "_cv_rms_px"] = fit.cv_rms_px;
        prov.figures[toString(cam) + "_views"] = fit.views;
        cal.cameras.push_back(std::move(res));
    }
    if (cal.cameras.empty()) {
        std::string why = "intrinsic fit: no camera could be calibrated";
        for (const auto &p : cal.problems)
            why += "; " + p;
        return makeError(why);
    }
    // One provenance entry per fit kind: a re-fit replaces the previous intrinsic entry.
    std::vector<Provenance> kept;
    for (const Provenance &p : cal.config.provenance)
        if (p.fit != "intrinsic")
            kept.push_back(p);
    kept.push_back(prov);
    cal.config.provenance = kept;
    return cal;
}

} // namespace hm
