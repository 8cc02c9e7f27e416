#include "hm/core/camera_offset.h"

#include "hm/core/head_aiming.h"
#include "hm/core/pitch_profile.h"
#include "hm/core/robust_stats.h"
#include "hm/core/units.h"

#include <Eigen/QR>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>

namespace hm {

namespace {

// The pose a calibrated camera has: the bottom profile's corrected pitch when there is one.
CameraView modelView(const OffsetModel &m, CameraId camera, const HeadAngles &reading)
{
    if (m.bottom_profile && m.bottom_profile->form == PitchProfile::Form::AngleCorrection) {
        // The bottom profile includes the bottom camera's own tilt error (searchView looks for
        // the mark in the top camera through the top's own profile).
        return adjustedView(m.nominal, camera, reading, m.lens(camera), *m.bottom_profile);
    }
    return CameraView(m.lens(camera), robotFromCamera(m.nominal, camera, reading));
}

// Where to look for the mark: through the camera's own profile where there is one.
CameraView searchView(const OffsetModel &m, CameraId camera, const HeadAngles &reading)
{
    if (camera == CameraId::Top && m.top_profile &&
        m.top_profile->form == PitchProfile::Form::AngleCorrection)
        return adjustedView(m.nominal, camera, reading, m.lens(camera), *m.top_profile);
    return modelView(m, camera, reading);
}

// Area in pixels a mark of the field covers when seen at a pixel: paint area in mm^2 divided by
// the ground area of one pixel there.
double expectedMarkArea(const CameraView &view, const Eigen::Vector2d &px, double size_mm,
                        double line_width_mm)
{
    const GroundPoint a = view.pixelToGround(px);
    const GroundPoint b = view.pixelToGround(px + Eigen::Vector2d(1, 0));
    const GroundPoint c = view.pixelToGround(px + Eigen::Vector2d(0, 1));
    if (!a.onGround() || !b.onGround() || !c.onGround())
        return 0.0;
    Eigen::Matrix2d J;
    J.col(0) = b.robot_xy_mm - a.robot_xy_mm;
    J.col(1) = c.robot_xy_mm - a.robot_xy_mm;
    const double mm2_per_px = std::abs(J.determinant());
    const double paint = 2.0 * size_mm * line_width_mm - line_width_mm * line_width_mm;
    return mm2_per_px > 0 ? paint / mm2_per_px : 0.0;
}

// A camera's views as centred ones: the least-squares plane of a value over the mark's offsets
// from the principal point (tangent units) over the views `use` keeps, taken at offset 0, with
// its standard error. An offset enters only where it spreads, beyond what the offsets before it
// in the list explain, by kMinOffsetSpread; with none, the plane is the plain mean.
struct CentrePlane {
    double at_centre = 0.0;
    double std = 0.0;
    std::vector<std::size_t> offsets;   ///< which of the offsets entered
    std::vector<double> slopes;          ///< their slopes, in that order
    double operator()(const std::vector<const std::vector<double> *> &offset, std::size_t i) const
    {
        double v = at_centre;
        for (std::size_t k = 0; k < offsets.size(); ++k)
            v += slopes[k] * (*offset[offsets[k]])[i];
        return v;
    }
};

// Offsets must spread at least this much (about 5 px at a Nao's focal length) to carry a slope.
constexpr double kMinOffsetSpread = 0.01;

CentrePlane centrePlane(const std::vector<const std::vector<double> *> &offset,
                        const std::vector<double> &value, const std::vector<bool> &use)
{
    std::vector<std::size_t> rows;
    for (std::size_t i = 0; i < value.size(); ++i)
        if (use[i])
            rows.push_back(i);
    const Eigen::Index n = Eigen::Index(rows.size());
    CentrePlane plane;
    // Greedy Gram-Schmidt over the centred offsets: each enters if what it adds spreads enough.
    std::vector<Eigen::VectorXd> basis;
    for (std::size_t k = 0; k < offset.size(); ++k) {
        Eigen::VectorXd x(n);
        for (Eigen::Index r = 0; r < n; ++r)
            x[r] = (*offset[k])[rows[std::size_t(r)]];
        x.array() -= x.mean();
        for (const Eigen::VectorXd &b : basis)
            x -= b.dot(x) / b.squaredNorm() * b;
        if (n >= Eigen::Index(plane.offsets.size()) + 4 && std::sqrt(x.squaredNorm() / double(n)) >= kMinOffsetSpread) {
            basis.push_back(x);
            plane.offsets.push_back(k);
        }
    }
    const Eigen::Index p = Eigen::Index(plane.offsets.size()) + 1;
    Eigen::MatrixXd A(n, p);
    Eigen::VectorXd b(n);
    for (Eigen::Index r = 0; r < n; ++r) {
        const std::size_t i = rows[std::size_t(r)];
        A(r, 0) = 1.0;
        for (Eigen::Index k = 1; k < p; ++k)
            A(r, k) = (*offset[plane.offsets[std::size_t(k - 1)]])[i];
        b[r] = value[i];
    }
    if (n == 0)
        return plane;
    const Eigen::ColPivHouseholderQR<Eigen::MatrixXd> qr(A);
    const Eigen::VectorXd sol = qr.solve(b);
    plane.at_centre = sol[0];
    plane.slopes.assign(sol.data() + 1, sol.data() + p);
    if (n > p) {
        const double var = (A * sol - b).squaredNorm() / double(n - p);
        const Eigen::MatrixXd cov = (A.transpose() * A).inverse() * var;
        plane.std = std::sqrt(std::max(0.0, cov(0, 0)));
    }
    return plane;
}

// A view whose depression or bearing error lies this many robust standard deviations off its
// camera's line saw another blob than the mark (a distractor, another mark, a line's piece).
constexpr double kOutlierSigmas = 4.0;
// Below this the views agree to the encoder's resolution; nothing is rejected for less.
constexpr double kOutlierFloorRad = 0.05 * kPi / 180.0;

// robustSigma of the residuals of the views `use` keeps.
double keptSigma(const std::vector<double> &residual, const std::vector<bool> &use)
{
    std::vector<double> kept;
    for (std::size_t i = 0; i < residual.size(); ++i)
        if (use[i])
            kept.push_back(residual[i]);
    return robustSigma(std::move(kept));
}

// Readings averaged once a camera has centred the mark.
constexpr int kSettledReadings = 8;

const FieldMark *markAt(const FieldModel &field, const Eigen::Vector2d &xy)
{
    for (const FieldMark &m : field.marks())
        if ((m.centre - xy).norm() < 1.0)
            return &m;
    return nullptr;
}

} // namespace

std::optional<MarkDetection> detectMark(const cv::Mat &bgr, const Eigen::Vector2d &predicted_px,
                                        double search_radius_px, double expected_area_px)
{
    if (bgr.empty() || bgr.type() != CV_8UC3)
        return std::nullopt;
    const int x0 = std::max(0, int(predicted_px.x() - search_radius_px));
    const int y0 = std::max(0, int(predicted_px.y() - search_radius_px));
    const int x1 = std::min(bgr.cols, int(predicted_px.x() + search_radius_px) + 1);
    const int y1 = std::min(bgr.rows, int(predicted_px.y() + search_radius_px) + 1);
    if (x1 - x0 < 4 || y1 - y0 < 4)
        return std::nullopt;
    const cv::Mat roi = bgr(cv::Rect(x0, y0, x1 - x0, y1 - y0));
    cv::Mat grey;
    cv::cvtColor(roi, grey, cv::COLOR_BGR2GRAY);
    // The carpet's brightness: the median of the window (the mark is a small part of it).
    std::vector<std::uint8_t> values(grey.begin<std::uint8_t>(), grey.end<std::uint8_t>());
    std::nth_element(values.begin(), values.begin() + long(values.size() / 2), values.end());
    const double carpet = values[values.size() / 2];
    const double threshold = carpet + std::max(20.0, 0.35 * (255.0 - carpet));
    cv::Mat mask;
    cv::threshold(grey, mask, threshold, 255, cv::THRESH_BINARY);
    cv::Mat labels, stats, centroids;
    const int n = cv::connectedComponentsWithStats(mask, labels, stats, centroids, 8, CV_32S);
    // The same at half the margin: a faint line (far away, thinner than a pixel) crosses the
    // threshold only in pieces, each as compact as a mark, but at the lower threshold the pieces
    // join into the line they are part of (random robot 38's top camera took a piece of the goal
    // line 50 px above the penalty mark in 17 of 27 views).
    cv::Mat low_mask, low_labels, low_stats, low_centroids;
    cv::threshold(grey, low_mask, carpet + 0.5 * (threshold - carpet), 255, cv::THRESH_BINARY);
    cv::connectedComponentsWithStats(low_mask, low_labels, low_stats, low_centroids, 8, CV_32S);
    auto touchesBorder = [&roi](const cv::Mat &st, int i) {
        const int bx = st.at<int>(i, cv::CC_STAT_LEFT), by = st.at<int>(i, cv::CC_STAT_TOP);
        const int bw = st.at<int>(i, cv::CC_STAT_WIDTH), bh = st.at<int>(i, cv::CC_STAT_HEIGHT);
        return bx == 0 || by == 0 || bx + bw >= roi.cols || by + bh >= roi.rows;
    };
    std::optional<MarkDetection> best;
    double best_d = 1e18;
    for (int i = 1; i < n; ++i) {
        const double area = stats.at<int>(i, cv::CC_STAT_AREA);
        if (expected_area_px > 0 && (area < expected_area_px / 4.0 || area > expected_area_px * 4.0))
            continue;
        if (area < 3)
            continue;
        // Touching the window border: part of a longer line, not a mark.
        if (touchesBorder(stats, i))
            continue;
        const int bx = stats.at<int>(i, cv::CC_STAT_LEFT), by = stats.at<int>(i, cv::CC_STAT_TOP);
        const int bw = stats.at<int>(i, cv::CC_STAT_WIDTH), bh = stats.at<int>(i, cv::CC_STAT_HEIGHT);
        // Its piece of the lower threshold's mask: a line's when that reaches the window border
        // or covers far more than a mark would.
        int low = 0;
        for (int v = by; v < by + bh && low == 0; ++v)
            for (int u = bx; u < bx + bw; ++u)
                if (labels.at<int>(v, u) == i) {
                    low = low_labels.at<int>(v, u);
                    break;
                }
        const double low_area = low_stats.at<int>(low, cv::CC_STAT_AREA);
        if (low == 0 || touchesBorder(low_stats, low) ||
            low_area > 4.0 * std::max(area, expected_area_px))
            continue;
        // Intensity-weighted centre over the blob grown by a pixel (the anti-aliased rim).
        double sw = 0, su = 0, sv = 0;
        for (int v = std::max(0, by - 1); v < std::min(roi.rows, by + bh + 1); ++v)
            for (int u = std::max(0, bx - 1); u < std::min(roi.cols, bx + bw + 1); ++u) {
                const double w = std::max(0.0, grey.at<std::uint8_t>(v, u) - carpet);
                sw += w;
                su += w * u;
                sv += w * v;
            }
        if (sw <= 0)
            continue;
        const Eigen::Vector2d c(x0 + su / sw, y0 + sv / sw);
        const double d = (c - predicted_px).norm();
        if (d < best_d) {
            best_d = d;
            best = MarkDetection{c, area};
        }
    }
    return best;
}

int OffsetResult::usedSamples() const
{
    return int(std::count_if(samples.begin(), samples.end(), [](const OffsetSample &s) { return s.used; }));
}

std::optional<Eigen::Vector2d> offsetTargetMark(const FieldModel &field, const Placement &placement)
{
    std::optional<Eigen::Vector2d> best;
    double best_d = 1e18;
    // A mark painted across a line (spl2020's centre mark on the centre line) is no blob of its
    // own: detectMark cannot tell it from the line (the bottom camera never found it from 1.1 m).
    auto onALine = [&field](const FieldMark &m) {
        for (const PaintStrip &s : field.paintStrips()) {
            if (std::any_of(field.marks().begin(), field.marks().end(),
                            [&s](const FieldMark &o) { return o.name == s.element; }))
                continue;
            const Eigen::Vector2d ab = s.b - s.a;
            const double t = std::clamp((m.centre - s.a).dot(ab) / std::max(ab.squaredNorm(), 1e-9), 0.0, 1.0);
            if ((m.centre - (s.a + t * ab)).norm() < 0.5 * m.size_mm + field.lineWidthMm())
                return true;
        }
        return false;
    };
    for (const FieldMark &m : field.marks()) {
        const Eigen::Vector2d r = placement.toRobot(m.centre);
        const double d = r.norm();
        if (d < 1000.0 || d > 3500.0 || std::abs(std::atan2(r.y(), r.x())) > degToRad(60.0) || onALine(m))
            continue;
        if (d < best_d) {
            best_d = d;
            best = m.centre;
        }
    }
    return best;
}

OffsetSample offsetSample(const OffsetModel &model, CameraId camera, const HeadAngles &reading,
                          const Eigen::Vector2d &pixel, const Eigen::Vector2d &target_field_xy)
{
    OffsetSample s;
    s.camera = camera;
    s.reading = reading;
    s.pixel = pixel;
    // What the nominal chain reads from the pixel...
    const CameraView nominal(model.lens(camera), robotFromCamera(model.nominal, camera, reading));
    auto ray = nominal.rayInRobot(pixel);
    if (!ray)
        return s;
    const double dep_observed = std::asin(std::clamp(-ray->z(), -1.0, 1.0));
    const double bearing_observed = std::atan2(ray->y(), ray->x());
    // ...against the direction of the mark from where the camera really is.
    const Eigen::Vector3d centre = modelView(model, camera, reading).robotFromCamera().translation();
    const Eigen::Vector2d p = model.placement.toRobot(target_field_xy);
    const Eigen::Vector2d d = p - centre.head<2>();
    s.pitch_error_rad = std::atan2(centre.z(), d.norm()) - dep_observed;
    s.yaw_error_rad = std::remainder(std::atan2(d.y(), d.x()) - bearing_observed, 2 * kPi);
    return s;
}

Result<OffsetResult> combineOffsetSamples(const OffsetModel &model,
                                          const std::vector<OffsetSample> &samples)
{
    OffsetResult out;
    out.samples = samples;
    // Per camera (bottom, top): the tilt and yaw errors and head readings of its views, and the
    // mark's offset from the principal point in each (right, down; tangent units).
    struct Views {
        std::vector<double> tilt, yaw, pitch_reading, yaw_reading, right, down;
        std::vector<std::size_t> index; ///< into samples
    } views[2];
    const bool have_profile =
        model.bottom_profile && model.bottom_profile->form == PitchProfile::Form::AngleCorrection;
    int outside = 0; // views whose reading lies outside the bottom profile's swept range
    double outside_lo = std::numeric_limits<double>::infinity(), outside_hi = -outside_lo;
    for (std::size_t k = 0; k < samples.size(); ++k) {
        const OffsetSample &s = samples[k];
        Views &v = views[s.camera == CameraId::Top ? 1 : 0];
        v.index.push_back(k);
        // The servo's error at this reading; its constant part cancels in the difference.
        const double servo = have_profile
                                 ? evaluateProfilePolynomial(*model.bottom_profile, s.reading.pitch_rad)
                                 : 0.0;
        const CameraModel &lens = model.lens(s.camera);
        const auto undistorted = lens.undistort(s.pixel);
        const Eigen::Vector2d ideal = undistorted ? Eigen::Vector2d(*undistorted) : s.pixel;
        v.tilt.push_back(s.pitch_error_rad - servo);
        v.yaw.push_back(s.yaw_error_rad);
        v.pitch_reading.push_back(s.reading.pitch_rad);
        v.yaw_reading.push_back(s.reading.yaw_rad);
        v.right.push_back((ideal.x() - lens.intrinsics().u0) / lens.intrinsics().fx);
        v.down.push_back((ideal.y() - lens.intrinsics().v0) / lens.intrinsics().fy);
        if (have_profile && (s.reading.pitch_rad < model.bottom_profile->min_alpha_rad - 1e-9 ||
                             s.reading.pitch_rad > model.bottom_profile->max_alpha_rad + 1e-9)) {
            ++outside;
            outside_lo = std::min(outside_lo, s.reading.pitch_rad);
            outside_hi = std::max(outside_hi, s.reading.pitch_rad);
        }
    }
    if (outside > 0) {
        // One warning for all such views: they share the cause, the sweep's bottom camera saw no
        // line where the top camera centres the mark.
        char text[400];
        std::snprintf(text, sizeof text,
                      "%d of %zu offset views, at head pitch %.1f..%.1f deg, lie outside the bottom "
                      "profile's swept range (%.1f..%.1f deg): the offset there rests on the profile "
                      "extrapolated. A sweep whose bottom camera sees a line where the top camera "
                      "centres the mark (near the feet) carries it",
                      outside, samples.size(), radToDeg(outside_lo), radToDeg(outside_hi),
                      radToDeg(model.bottom_profile->min_alpha_rad),
                      radToDeg(model.bottom_profile->max_alpha_rad));
        out.warnings.push_back(text);
    }
    if (views[0].tilt.empty() || views[1].tilt.empty())
        return makeError(std::string("top/bottom offset: the target was seen by the ") +
                         (views[0].tilt.empty() ? "top" : "bottom") + " camera only; both are needed");
    if (!have_profile)
        out.warnings.push_back("no pitch profile: the servo's error is assumed equal at both "
                               "cameras' readings");
    // A mount's roll turns a pixel's depression by the roll times its column's offset and its
    // bearing by the roll times its row's: each error is taken where a centred mark would be.
    // Views far off are set aside: first against the median (a line through every view would
    // follow a cluster of wrong ones), then against the lines through the views kept, unless that
    // would leave fewer than half of a camera's views.
    CentrePlane tilt[2], yaw[2];
    int rejected = 0;
    for (std::size_t c = 0; c < 2; ++c) {
        const Views &v = views[c];
        // Depression errors follow the roll along the columns. Bearing errors follow it along the
        // rows, and the depression's own error along the columns (a column's bearing depends on
        // the axis's depression).
        const std::vector<const std::vector<double> *> by_column = {&v.right};
        const std::vector<const std::vector<double> *> by_row_column = {&v.down, &v.right};
        const std::size_t n = v.tilt.size();
        std::vector<bool> use(n, true);
        for (int pass = 0; pass < 3; ++pass) {
            if (pass == 0) {
                tilt[c] = CentrePlane{median(v.tilt), 0.0, {}, {}};
                yaw[c] = CentrePlane{median(v.yaw), 0.0, {}, {}};
            } else {
                tilt[c] = centrePlane(by_column, v.tilt, use);
                yaw[c] = centrePlane(by_row_column, v.yaw, use);
            }
            std::vector<double> rt(n), ry(n);
            for (std::size_t i = 0; i < n; ++i) {
                rt[i] = v.tilt[i] - tilt[c](by_column, i);
                ry[i] = v.yaw[i] - yaw[c](by_row_column, i);
            }
            const double lt = std::max(kOutlierSigmas * keptSigma(rt, use), kOutlierFloorRad);
            const double ly = std::max(kOutlierSigmas * keptSigma(ry, use), kOutlierFloorRad);
            std::vector<bool> keep(n);
            std::size_t kept = 0;
            for (std::size_t i = 0; i < n; ++i)
                kept += (keep[i] = std::abs(rt[i]) <= lt && std::abs(ry[i]) <= ly);
            if (2 * kept < n || (pass > 0 && keep == use))
                break;
            use = keep;
        }
        tilt[c] = centrePlane(by_column, v.tilt, use);
        yaw[c] = centrePlane(by_row_column, v.yaw, use);
        out.centred_readings[c].pitch_rad = centrePlane(by_row_column, v.pitch_reading, use).at_centre;
        out.centred_readings[c].yaw_rad = centrePlane(by_row_column, v.yaw_reading, use).at_centre;
        rejected += int(std::count(use.begin(), use.end(), false));
        for (std::size_t i = 0; i < n; ++i)
            out.samples[v.index[i]].used = use[i];
    }
    if (rejected > 0)
        out.warnings.push_back(std::to_string(rejected) + " of " + std::to_string(samples.size()) +
                               " offset views set aside: the mark found there lies far off the "
                               "other views' (another blob taken for it)");
    const double nominal_offset = model.nominal.bottom.tilt_rad - model.nominal.top.tilt_rad;
    // tilt error of a camera = (geometric - observed) - servo error; offset = bottom - top tilt.
    out.pitch_rad = nominal_offset + tilt[0].at_centre - tilt[1].at_centre;
    out.yaw_rad = yaw[0].at_centre - yaw[1].at_centre;
    out.pitch_std_rad = std::hypot(tilt[0].std, tilt[1].std);
    out.yaw_std_rad = std::hypot(yaw[0].std, yaw[1].std);
    return out;
}

Result<OffsetResult> offsetFromImageSet(const ImageSet &set, const FieldModel &field,
                                        const OffsetModel &model)
{
    auto target = offsetTargetMark(field, model.placement);
    if (!target)
        return makeError(set.dir + ": no field mark 1-3.5 m in front of the placement to centre");
    const FieldMark *mark = markAt(field, *target);
    std::vector<OffsetSample> samples;
    int missed = 0, total = 0;
    for (std::size_t i = 0; i < set.frames.size(); ++i) {
        const FrameInfo &f = set.frames[i];
        if (f.purpose != Purpose::Offset)
            continue;
        ++total;
        auto image = set.loadBgr(f);
        if (!image)
            return image.error();
        const CameraView view = searchView(model, f.camera, f.head);
        auto predicted = view.groundToPixel(model.placement.toRobot(*target));
        if (!predicted || !view.inImage(*predicted, -100.0)) {
            ++missed;
            continue;
        }
        const double area = expectedMarkArea(view, *predicted, mark ? mark->size_mm : 100.0,
                                             field.lineWidthMm());
        auto det = detectMark(*image, *predicted, 150.0, area);
        if (!det) {
            ++missed;
            continue;
        }
        OffsetSample s = offsetSample(model, f.camera, f.head, det->pixel, *target);
        s.frame = int(i);
        samples.push_back(s);
    }
    if (total == 0)
        return makeError(set.dir + ": no offset frames");
    auto result = combineOffsetSamples(model, samples);
    if (!result)
        return Error{set.dir + ": " + result.message()};
    if (missed > 0)
        result->warnings.push_back(std::to_string(missed) + " of " + std::to_string(total) +
                                   " offset frames did not show the target mark");
    return result;
}

Result<OffsetResult> centreAndMeasureOffset(CameraHead &robot, const FieldModel &field,
                                            const OffsetModel &model,
                                            const Eigen::Vector2d &target_field_xy,
                                            double tolerance_px, int max_iterations)
{
    const FieldMark *mark = markAt(field, target_field_xy);
    const Eigen::Vector2d p_robot = model.placement.toRobot(target_field_xy);
    std::vector<OffsetSample> samples;
    int iterations[2] = {0, 0};
    for (CameraId cam : {CameraId::Bottom, CameraId::Top}) {
        const CameraModel &lens = model.lens(cam);
        const Intrinsics &in = lens.intrinsics();
        const Eigen::Vector2d centre(in.u0, in.v0);
        auto aim = aimCamera(model.nominal, lens, cam, {p_robot.x(), p_robot.y(), 0.0}, centre);
        if (!aim)
            return Error{"closed loop (" + toString(cam) + " camera): " + aim.message()};
        HeadAngles command = *aim;
        bool centred = false;
        for (int it = 0; it < max_iterations; ++it) {
            auto reading = robot.moveHead(command);
            if (!reading)
                return Error{"closed loop: head command failed: " + reading.message()};
            auto grab = robot.grab(cam);
            if (!grab)
                return Error{"closed loop: no image from the " + toString(cam) + " camera: " + grab.message()};
            const CameraView view = searchView(model, cam, grab->reading);
            auto predicted = view.groundToPixel(p_robot);
            const Eigen::Vector2d guess = predicted ? *predicted : centre;
            const double area = expectedMarkArea(view, guess, mark ? mark->size_mm : 100.0, field.lineWidthMm());
            auto det = detectMark(grab->bgr, guess, 150.0, area);
            if (!det)
                return makeError("closed loop: lost the target mark in the " + toString(cam) +
                                 " camera after " + std::to_string(it) + " corrections");
            iterations[cam == CameraId::Top ? 1 : 0] = it + 1;
            const Eigen::Vector2d err = det->pixel - centre;
            if (err.norm() <= tolerance_px) {
                // Centred. The encoder's noise is per reading: average several readings (and
                // detections) at this position.
                samples.push_back(offsetSample(model, cam, grab->reading, det->pixel, target_field_xy));
                for (int k = 1; k < kSettledReadings; ++k) {
                    auto again = robot.moveHead(command);
                    auto g2 = again ? robot.grab(cam) : Result<CameraHead::Grab>(again.error());
                    if (!g2)
                        return Error{"closed loop: " + g2.message()};
                    auto d2 = detectMark(g2->bgr, det->pixel, 30.0, area);
                    if (d2)
                        samples.push_back(offsetSample(model, cam, g2->reading, d2->pixel, target_field_xy));
                }
                centred = true;
                break;
            }
            // Small-angle correction: a pixel below the centre needs the head further down.
            auto ideal = lens.undistort(det->pixel);
            const Eigen::Vector2d e = ideal ? Eigen::Vector2d(*ideal - centre) : err;
            // From the previous command, not the reading: the reading carries encoder noise of
            // about a pixel, which would keep the loop from settling.
            command.pitch_rad += std::atan(e.y() / in.fy);
            command.yaw_rad -= std::atan(e.x() / in.fx);
        }
        if (!centred)
            return makeError("closed loop: the " + toString(cam) + " camera did not centre the mark within " +
                             std::to_string(tolerance_px) + " px in " + std::to_string(max_iterations) +
                             " iterations");
    }
    auto result = combineOffsetSamples(model, samples);
    if (!result)
        return result;
    result->loop_iterations_bottom = iterations[0];
    result->loop_iterations_top = iterations[1];
    return result;
}

} // namespace hm
