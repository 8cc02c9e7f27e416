#include "hm/core/lut_seed.h"

#include <Eigen/Dense>

#include <algorithm>
#include <array>
#include <cmath>

namespace hm {

namespace {

struct Sample {
    float y, u, v; // u, v: chroma offsets from 128
};

// Quantile of a copy (q in [0, 1]).
float quantile(std::vector<float> values, double q)
{
    if (values.empty())
        return 0.0f;
    const auto k = std::size_t(std::clamp(q, 0.0, 1.0) * double(values.size() - 1));
    std::nth_element(values.begin(), values.begin() + std::ptrdiff_t(k), values.end());
    return values[k];
}

// Pixels of one frame that see the ground near the robot, on a sampling grid.
void collectGround(const SeedFrame &frame, const SeedOptions &options, std::vector<Sample> &out)
{
    const cv::Mat &img = frame.image;
    const bool yuyv = img.type() == CV_8UC2;
    const int step = std::max(1, options.sample_step_px);
    for (int v = step / 2; v < img.rows; v += step) {
        const std::uint8_t *row = img.ptr<std::uint8_t>(v);
        for (int u = step / 2; u < img.cols; u += step) {
            if (frame.view) {
                // The image the view describes may be another size (a half-size frame): scale.
                const Intrinsics &in = frame.view->model().intrinsics();
                const double su = double(in.width) / img.cols, sv = double(in.height) / img.rows;
                const GroundPoint g = frame.view->pixelToGround(
                    {(u + 0.5) * su - 0.5, (v + 0.5) * sv - 0.5});
                if (!g.onGround() || g.distance_mm > options.max_ground_distance_mm)
                    continue;
            } else if (v < img.rows / 2) {
                continue;
            }
            Yuv c;
            if (yuyv) {
                const std::uint8_t *pair = row + 4 * (u / 2);
                c = Yuv{row[2 * u], pair[1], pair[3]};
            } else {
                c = yuvFromBgr(row[3 * u], row[3 * u + 1], row[3 * u + 2]);
            }
            out.push_back({float(c.y), float(c.u) - 128.f, float(c.v) - 128.f});
        }
    }
}

// Sensor noise on a chroma channel (a few levels) plus half a 6-bit cell (2 levels).
constexpr double kChromaSlackLevels = 4.0;

Eigen::Vector2d chromaticity(double y, double u, double v)
{
    return Eigen::Vector2d(u, v) / std::max(y, 1.0);
}

} // namespace

Result<ColourLut> seedLut(const ColourClasses &classes, const std::vector<SeedFrame> &frames,
                          const SeedOptions &options, SeedReport *report)
{
    SeedReport rep;
    auto field_id = classes.require("field");
    auto line_id = classes.require("line");
    if (!field_id || !line_id)
        return makeError("seeding needs classes 'field' and 'line': " +
                         (field_id ? line_id.message() : field_id.message()));
    auto lut = ColourLut::create(classes, options.bits);
    if (!lut)
        return lut.error();
    if (frames.empty())
        return makeError("seeding needs at least one frame");

    std::vector<Sample> samples;
    for (std::size_t i = 0; i < frames.size(); ++i) {
        const cv::Mat &img = frames[i].image;
        if (img.empty() || (img.type() != CV_8UC2 && img.type() != CV_8UC3) ||
            (img.type() == CV_8UC2 && img.cols % 2))
            return makeError("seed frame " + std::to_string(i) +
                             " is neither YUYV (CV_8UC2, even width) nor BGR (CV_8UC3)");
        collectGround(frames[i], options, samples);
    }
    rep.frames = frames.size();
    rep.ground_samples = samples.size();
    if (samples.size() < 500)
        return makeError("only " + std::to_string(samples.size()) +
                         " ground samples in the frames (the camera looks above the horizon?)");

    // 1. The dominant chroma among saturated ground samples: a 64 x 64 histogram over (U, V),
    //    smoothed over 3 x 3 bins. Near-neutral bins are left out, so a grey floor or white paint
    //    filling the frame cannot pose as the carpet.
    constexpr int kBins = 64;
    std::vector<float> hist(kBins * kBins, 0.f);
    for (const Sample &s : samples) {
        if (s.y < 16 || s.y > 245 || std::hypot(s.u, s.v) < 8.f)
            continue;
        const int bu = std::clamp(int(s.u + 128) / 4, 0, kBins - 1);
        const int bv = std::clamp(int(s.v + 128) / 4, 0, kBins - 1);
        hist[std::size_t(bu * kBins + bv)] += 1.f;
    }
    int best_u = -1, best_v = -1;
    float best = 0.f;
    for (int bu = 1; bu < kBins - 1; ++bu)
        for (int bv = 1; bv < kBins - 1; ++bv) {
            float sum = 0.f;
            for (int du = -1; du <= 1; ++du)
                for (int dv = -1; dv <= 1; ++dv)
                    sum += hist[std::size_t((bu + du) * kBins + bv + dv)];
            if (sum > best) {
                best = sum;
                best_u = bu;
                best_v = bv;
            }
        }
    if (best_u < 0 || best < 0.05f * float(samples.size()))
        return makeError("no dominant ground colour: the frames show no carpet below the horizon");
    const double peak_u = (best_u + 0.5) * 4 - 128, peak_v = (best_v + 0.5) * 4 - 128;

    // 2. The carpet in chromaticity: start from the samples near the peak chroma, then iterate a
    //    Mahalanobis gate in q (3 sigma) so shadows and bright spots of the same carpet join.
    std::vector<Eigen::Vector2d> q(samples.size());
    for (std::size_t i = 0; i < samples.size(); ++i)
        q[i] = chromaticity(samples[i].y, samples[i].u, samples[i].v);
    std::vector<char> is_field(samples.size(), 0);
    for (std::size_t i = 0; i < samples.size(); ++i)
        is_field[i] = std::hypot(samples[i].u - peak_u, samples[i].v - peak_v) < 12.0 &&
                      samples[i].y >= 16;
    Eigen::Vector2d q_f = Eigen::Vector2d::Zero();
    Eigen::Matrix2d cov_f = Eigen::Matrix2d::Identity();
    for (int iteration = 0; iteration < 4; ++iteration) {
        Eigen::Vector2d sum = Eigen::Vector2d::Zero();
        Eigen::Matrix2d sum2 = Eigen::Matrix2d::Zero();
        double n = 0;
        for (std::size_t i = 0; i < samples.size(); ++i)
            if (is_field[i]) {
                sum += q[i];
                sum2 += q[i] * q[i].transpose();
                n += 1;
            }
        if (n < 100)
            return makeError("too few carpet samples (" + std::to_string(int(n)) + ")");
        q_f = sum / n;
        cov_f = sum2 / n - q_f * q_f.transpose();
        // Never thinner than the quantisation of a chroma level at the carpet's luma.
        cov_f += Eigen::Matrix2d::Identity() * 1e-5;
        const Eigen::Matrix2d inv = cov_f.inverse();
        for (std::size_t i = 0; i < samples.size(); ++i) {
            const Eigen::Vector2d d = q[i] - q_f;
            is_field[i] = samples[i].y >= 16 && d.dot(inv * d) <= 9.0;
        }
    }
    std::vector<float> field_y, field_u, field_v;
    for (std::size_t i = 0; i < samples.size(); ++i)
        if (is_field[i]) {
            field_y.push_back(samples[i].y);
            field_u.push_back(samples[i].u);
            field_v.push_back(samples[i].v);
        }
    rep.field_samples = field_y.size();
    const double yf = quantile(field_y, 0.5);
    const double yf_lo = quantile(field_y, 0.005), yf_hi = quantile(field_y, 0.995);
    rep.field_median = Yuv{std::uint8_t(yf), std::uint8_t(quantile(field_u, 0.5) + 128),
                           std::uint8_t(quantile(field_v, 0.5) + 128)};

    // 3. Paint: bright, unsaturated ground samples (chromaticity far from the carpet's, towards
    //    neutral) clearly brighter than the carpet.
    std::vector<float> line_y;
    Eigen::Vector2d q_sum = Eigen::Vector2d::Zero();
    const double q_f_norm = q_f.norm();
    for (std::size_t i = 0; i < samples.size(); ++i)
        if (!is_field[i] && samples[i].y > 1.3 * yf && q[i].norm() < 0.35 * q_f_norm) {
            line_y.push_back(samples[i].y);
            q_sum += q[i];
        }
    rep.line_samples = line_y.size();
    double yl = 0.0;
    Eigen::Vector2d q_l = Eigen::Vector2d::Zero();
    if (line_y.size() >= 50) {
        yl = quantile(line_y, 0.5);
        q_l = q_sum / double(line_y.size());
    } else {
        yl = std::min(250.0, 2.4 * yf);
        rep.notes.push_back("no line pixels in the ground samples: paint assumed neutral at luma " +
                            std::to_string(int(yl)));
    }
    rep.line_median = Yuv{std::uint8_t(yl), std::uint8_t(std::lround(q_l.x() * yl + 128)),
                          std::uint8_t(std::lround(q_l.y() * yl + 128))};

    // 4. The mixing model. A pixel covering carpet and paint in proportions (1 - a, a) under a
    //    light of gain g has luma g((1-a) yf + a yl) and chroma g((1-a) cf + a cl), so its
    //    chromaticity lies on the segment q_f -> q_l at t = a yl / ((1-a) yf + a yl), whatever g.
    //    Half coverage, where the label image switches to line, is t = yl / (yf + yl).
    const double split_t = yl / (yf + yl);
    const double gain_lo = yf_lo / yf, gain_hi = yf_hi / yf;
    const double margin = std::max(0.0, options.field_margin);
    const int field_luma_min = int(std::floor(yf_lo * (1.0 - margin)));
    // A carpet pixel with some paint in it is brighter than the carpet: allow the brightest
    // field-labelled mix (just under half paint) at the brightest light seen.
    const int field_luma_max = int(std::min(255.0, gain_hi * 0.5 * (yf + yl) * (1.0 + margin)));
    const int line_luma_min = int(std::floor(gain_lo * 0.5 * (yf + yl) * (1.0 - margin)));
    const double gate = 4.0 * (1.0 + margin);
    // The paint's spread in q: what the line samples show, at least the carpet's.
    Eigen::Matrix2d cov_l = cov_f;
    if (line_y.size() >= 50) {
        Eigen::Matrix2d s2 = Eigen::Matrix2d::Zero();
        double n = 0;
        for (std::size_t i = 0; i < samples.size(); ++i)
            if (!is_field[i] && samples[i].y > 1.3 * yf && q[i].norm() < 0.35 * q_f_norm) {
                const Eigen::Vector2d d = q[i] - q_l;
                s2 += d * d.transpose();
                n += 1;
            }
        cov_l = s2 / n + Eigen::Matrix2d::Identity() * 1e-5;
        if (cov_l.trace() < cov_f.trace())
            cov_l = cov_f;
    }
    const Eigen::Vector2d seg = q_l - q_f;
    const double seg2 = std::max(seg.squaredNorm(), 1e-9);

    std::size_t field_cells = 0, line_cells = 0;
    for (std::size_t i = 0; i < lut->cellCount(); ++i) {
        const Yuv c = lut->cellCentre(i);
        if (c.y < 8)
            continue;
        const Eigen::Vector2d qc = chromaticity(c.y, c.u - 128.0, c.v - 128.0);
        // Chroma noise and the cell's own width (a pixel may sit anywhere in its cell) blur the
        // chromaticity by about kChromaSlackLevels / Y: more in the dark, whatever the frames
        // that seeded the table happened to show.
        // The slack adds to the gated spread rather than being gated itself: multiplying it by
        // the gate would let dark neutral colours (shadows, black ball patches) into the field.
        const double slack = kChromaSlackLevels / double(c.y);
        const Eigen::Matrix2d slack2 = Eigen::Matrix2d::Identity() * (slack * slack);
        const Eigen::Matrix2d field_region = (gate * gate * cov_f + slack2).inverse();
        const Eigen::Matrix2d line_region = (gate * gate * cov_l + slack2).inverse();
        const double t = (qc - q_f).dot(seg) / seg2;
        if (t < split_t) {
            if (c.y < field_luma_min || c.y > field_luma_max)
                continue;
            const Eigen::Vector2d d = qc - (q_f + std::clamp(t, 0.0, split_t) * seg);
            if (d.dot(field_region * d) <= 1.0) {
                lut->setCell(i, *field_id);
                ++field_cells;
            }
        } else {
            if (c.y < line_luma_min)
                continue;
            const Eigen::Vector2d d = qc - (q_f + std::clamp(t, split_t, 1.0) * seg);
            if (d.dot(line_region * d) <= 1.0) {
                lut->setCell(i, *line_id);
                ++line_cells;
            }
        }
    }
    rep.field_q_u = q_f.x();
    rep.field_q_v = q_f.y();
    rep.line_q_u = q_l.x();
    rep.line_q_v = q_l.y();
    rep.field_gate_sigma = gate;
    rep.split_t = split_t;
    rep.field_luma_min = field_luma_min;
    rep.field_luma_max = field_luma_max;
    rep.line_luma_min = line_luma_min;
    rep.field_cells = field_cells;
    rep.line_cells = line_cells;
    if (report)
        *report = rep;
    return lut;
}

CameraView nominalView(const FrameInfo &frame)
{
    const HeadGeometry geometry = HeadGeometry::naoNominal();
    return CameraView(CameraModel(naoV6NominalIntrinsics(frame.width, frame.height)),
                      robotFromCamera(geometry, frame.camera, frame.head));
}

Result<ColourLut> seedLutFromSet(const ImageSet &set, const ColourClasses &classes,
                                 const SeedOptions &options, SeedReport *report)
{
    std::vector<SeedFrame> frames;
    for (const FrameInfo &f : set.frames) {
        auto image = f.format == ImageFormat::Yuyv ? set.loadYuyv(f) : set.loadBgr(f);
        if (!image)
            return makeError(set.dir + "/" + f.file + ": " + image.message());
        frames.push_back({*image, nominalView(f)});
    }
    return seedLut(classes, frames, options, report);
}

} // namespace hm
