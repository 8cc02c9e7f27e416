#include "hm/widgets/frame_processor.h"

#include "hm/widgets/mat_image.h"

#include "hm/core/pitch_profile.h"
#include "hm/core/segmentation.h"
#include "hm/core/yuyv.h"

#include <QMetaObject>

#include <opencv2/imgcodecs.hpp>

#include <chrono>
#include <condition_variable>
#include <mutex>
#include <thread>

namespace hm::widgets {

namespace {

double msSince(std::chrono::steady_clock::time_point start)
{
    return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
}

// Columns scanned for line crossings in the lines overlay.
constexpr int kLineScanStepPx = 16;
// Field lines are sampled this densely before projection (mm): the lens bends them.
constexpr double kProjectionStepMm = 40.0;

} // namespace

hm::Result<CameraFramePtr> decodeFrame(const RawFrame &raw)
{
    auto frame = std::make_shared<CameraFrame>();
    frame->meta = raw.meta;
    switch (raw.kind) {
    case RawFrame::Kind::Yuyv: {
        if (raw.width <= 0 || raw.height <= 0 || raw.width % 2 != 0 ||
            raw.bytes.size() != qsizetype(raw.width) * raw.height * 2)
            return hm::makeError("YUYV frame of " + std::to_string(raw.bytes.size()) + " bytes does not match " +
                                 std::to_string(raw.width) + "x" + std::to_string(raw.height));
        cv::Mat wrapped(raw.height, raw.width, CV_8UC2, const_cast<char *>(raw.bytes.constData()));
        frame->yuyv = wrapped.clone();
        frame->bgr = hm::yuyvToBgr(frame->yuyv);
        break;
    }
    case RawFrame::Kind::Jpeg: {
        const std::vector<std::uint8_t> bytes(raw.bytes.begin(), raw.bytes.end());
        frame->bgr = cv::imdecode(bytes, cv::IMREAD_COLOR);
        if (frame->bgr.empty())
            return hm::makeError("the JPEG frame does not decode");
        break;
    }
    case RawFrame::Kind::SetFile: {
        if (!raw.set)
            return hm::makeError("no image set");
        if (raw.info.format == hm::ImageFormat::Yuyv) {
            auto yuyv = raw.set->loadYuyv(raw.info);
            if (!yuyv)
                return yuyv.error();
            frame->yuyv = *yuyv;
            frame->bgr = hm::yuyvToBgr(frame->yuyv);
        } else {
            auto bgr = raw.set->loadBgr(raw.info);
            if (!bgr)
                return bgr.error();
            frame->bgr = *bgr;
        }
        break;
    }
    }
    frame->image = toQImage(frame->bgr);
    return CameraFramePtr(frame);
}

QImage segmentationImage(const hm::ColourLut &lut, const cv::Mat &classes)
{
    QImage img(classes.cols, classes.rows, QImage::Format_ARGB32);
    std::vector<QRgb> palette(std::size_t(lut.classes().size()), 0u);
    for (int i = 1; i < lut.classes().size(); ++i) {
        const hm::ColourClass &c = lut.classes().at(hm::ClassId(i));
        palette[std::size_t(i)] = qRgba(c.display_r, c.display_g, c.display_b, 255);
    }
    for (int r = 0; r < classes.rows; ++r) {
        const auto *src = classes.ptr<std::uint8_t>(r);
        auto *dst = reinterpret_cast<QRgb *>(img.scanLine(r));
        for (int c = 0; c < classes.cols; ++c)
            dst[c] = src[c] < palette.size() ? palette[src[c]] : 0u;
    }
    return img;
}

hm::CameraView frameView(const hm::RobotConfig *config, const FrameMeta &meta, int width, int height)
{
    static const hm::RobotConfig nominal;
    return hm::calibratedView(config ? *config : nominal, meta.camera, meta.head, width, height);
}

FieldProjection projectField(const hm::FieldModel &field, const hm::CameraView &view,
                             const hm::Placement &placement)
{
    FieldProjection out;
    const double margin = 0.25 * view.model().intrinsics().width;
    auto trace = [&](const std::function<Eigen::Vector2d(double)> &at, double length_mm) {
        QPolygonF piece;
        const int steps = std::max(2, int(std::ceil(length_mm / kProjectionStepMm)));
        for (int i = 0; i <= steps; ++i) {
            const Eigen::Vector2d robot = placement.toRobot(at(double(i) / steps));
            std::optional<Eigen::Vector2d> px;
            if (robot.norm() > 100.0) // under the robot's feet the ray is steep and off-image
                px = view.groundToPixel(robot);
            if (px && view.inImage(*px, -margin)) {
                piece << QPointF(px->x(), px->y());
            } else if (!piece.isEmpty()) {
                if (piece.size() > 1)
                    out.lines.push_back(piece);
                piece.clear();
            }
        }
        if (piece.size() > 1)
            out.lines.push_back(piece);
    };
    for (const hm::FieldLine &l : field.lines())
        trace([&](double t) { return Eigen::Vector2d(l.a + t * (l.b - l.a)); }, (l.b - l.a).norm());
    for (const hm::FieldCircle &c : field.circles())
        trace([&](double t) {
            const double a = 2.0 * M_PI * t;
            return Eigen::Vector2d(c.centre + c.radius_mm * Eigen::Vector2d(std::cos(a), std::sin(a)));
        }, 2.0 * M_PI * c.radius_mm);
    for (const hm::PaintStrip &s : field.paintStrips())
        if ((s.b - s.a).norm() < 400.0) // the marks' bars (lines came above)
            trace([&](double t) { return Eigen::Vector2d(s.a + t * (s.b - s.a)); }, (s.b - s.a).norm());
    return out;
}

/// One camera's thread: the newest raw frame, the inputs it was last processed with, the loop.
class FrameProcessor::Worker
{
public:
    explicit Worker(FrameProcessor *owner) : m_owner(owner), m_thread([this] { run(); }) {}
    ~Worker()
    {
        {
            std::lock_guard<std::mutex> lock(m_mutex);
            m_stop = true;
        }
        m_wake.notify_all();
        m_thread.join();
    }

    struct Inputs {
        std::shared_ptr<const hm::ColourLut> lut;
        std::uint64_t lut_generation = 0;
        std::shared_ptr<const hm::LandmarkProfiles> profiles;
        std::shared_ptr<const hm::RobotConfig> config;
        std::shared_ptr<const hm::FieldModel> field;
        std::optional<hm::Placement> live_placement;
        Overlays overlays;
        std::uint64_t generation = 0; ///< counts every change of the above
    };

    void submit(RawFrame raw)
    {
        {
            std::lock_guard<std::mutex> lock(m_mutex);
            m_raw = std::move(raw);
            m_dirty = true;
        }
        m_wake.notify_all();
    }
    template <typename F>
    void change(F &&edit)
    {
        {
            std::lock_guard<std::mutex> lock(m_mutex);
            edit(m_inputs);
            ++m_inputs.generation;
            // A frame being decoded right now counts too: its analysis would use the old inputs.
            m_dirty = m_dirty || m_frame != nullptr || m_busy || m_raw.has_value();
        }
        m_wake.notify_all();
    }
    void clear()
    {
        std::lock_guard<std::mutex> lock(m_mutex);
        m_raw.reset();
        m_frame.reset();
        m_dirty = false;
    }
    bool idle() const
    {
        std::lock_guard<std::mutex> lock(m_mutex);
        return !m_dirty && !m_busy;
    }

private:
    void run()
    {
        std::unique_lock<std::mutex> lock(m_mutex);
        for (;;) {
            m_wake.wait(lock, [this] { return m_stop || m_dirty; });
            if (m_stop)
                return;
            std::optional<RawFrame> raw = std::move(m_raw);
            m_raw.reset();
            m_dirty = false;
            m_busy = true;
            const Inputs inputs = m_inputs;
            CameraFramePtr frame = m_frame;
            lock.unlock();
            process(raw, frame, inputs);
            lock.lock();
            if (raw && frame)
                m_frame = frame;
            m_busy = false;
        }
    }

    /// The inputs changed since `generation` (a click on the table): the analysis of this frame
    /// would be stale. A newer frame alone does not count, or a stream faster than the analysis
    /// would never get one completed.
    bool inputsChangedSince(std::uint64_t generation) const
    {
        std::lock_guard<std::mutex> lock(m_mutex);
        return m_stop || m_inputs.generation != generation;
    }

    void emitResult(std::shared_ptr<ProcessedFrame> result)
    {
        ProcessedFramePtr done = std::move(result);
        QMetaObject::invokeMethod(m_owner, [owner = m_owner, done] { emit owner->processed(done); },
                                  Qt::QueuedConnection);
    }

    void process(const std::optional<RawFrame> &raw, CameraFramePtr &frame, const Inputs &in)
    {
        auto result = std::make_shared<ProcessedFrame>();
        result->lut_generation = in.lut_generation;
        result->inputs_generation = in.generation;
        if (raw) {
            auto decoded = decodeFrame(*raw);
            if (!decoded) {
                auto failed = std::make_shared<CameraFrame>();
                failed->meta = raw->meta;
                result->frame = failed;
                result->error = QString::fromStdString(decoded.message());
                result->complete = true;
                emitResult(result);
                frame.reset();
                return;
            }
            frame = *decoded;
            m_analysis_frame.reset();
        }
        if (!frame)
            return;
        result->frame = frame;
        const cv::Mat &pixels = frame->yuyv.empty() ? frame->bgr : frame->yuyv;

        // Stage 1: the segmentation.
        const auto t0 = std::chrono::steady_clock::now();
        if (in.lut) {
            hm::Status s = hm::classifyFrame(*in.lut, pixels, hm::Resolution::Full, result->classes);
            if (!s)
                result->error = QString::fromStdString(s.message());
            else if (in.overlays.segmentation)
                result->segmentation = segmentationImage(*in.lut, result->classes);
        }
        result->classify_ms = msSince(t0);
        emitResult(std::make_shared<ProcessedFrame>(*result));
        if (inputsChangedSince(in.generation))
            return;

        // Stage 2: what is shown of blobs, landmarks, lines and the field.
        const auto t1 = std::chrono::steady_clock::now();
        const int w = frame->bgr.cols, h = frame->bgr.rows;
        const hm::CameraView view = frameView(in.config.get(), frame->meta, w, h);
        if (in.overlays.blobs && !result->classes.empty()) {
            m_blobs.find(result->classes, 6);
            result->blobs = m_blobs.blobs();
        }
        if (in.lut && in.profiles && !result->classes.empty()) {
            auto landmarks = hm::recogniseLandmarks(*in.profiles, *in.lut, result->classes,
                                                    in.overlays.landmarks ? frame->bgr : cv::Mat(), view);
            if (landmarks)
                result->landmarks = std::move(*landmarks);
            else
                result->error = QString::fromStdString(landmarks.message());
        }
        if (in.overlays.lines) {
            // Lines and junctions do not depend on the table: computed once per frame and view.
            if (m_analysis_frame != frame || m_analysis_config != in.config) {
                m_line_points.clear();
                hm::LineScanOptions options;
                for (int u = kLineScanStepPx / 2; u < w; u += kLineScanStepPx)
                    for (const hm::LineCrossingPx &c : hm::scanColumnForLines(frame->bgr, u, options))
                        m_line_points.push_back(c);
                m_junctions = hm::detectJunctions(frame->bgr);
                m_analysis_frame = frame;
                m_analysis_config = in.config;
            }
            result->line_points = m_line_points;
            result->junctions = m_junctions;
        }
        const std::optional<hm::Placement> placement =
            frame->meta.placement ? std::optional<hm::Placement>(frame->meta.placement->placement) : in.live_placement;
        if (in.overlays.field_model && in.field && placement)
            result->field = projectField(*in.field, view, *placement);
        result->analyse_ms = msSince(t1);
        result->complete = true;
        emitResult(result);
    }

    FrameProcessor *m_owner;
    mutable std::mutex m_mutex;
    std::condition_variable m_wake;
    bool m_stop = false;
    bool m_dirty = false;
    bool m_busy = false;
    std::optional<RawFrame> m_raw;
    CameraFramePtr m_frame;
    Inputs m_inputs;
    // Worker-thread only.
    hm::BlobFinder m_blobs;
    CameraFramePtr m_analysis_frame;
    std::shared_ptr<const hm::RobotConfig> m_analysis_config;
    std::vector<hm::LineCrossingPx> m_line_points;
    std::vector<hm::DetectedJunction> m_junctions;
    std::thread m_thread; // last: starts once everything above is built
};

FrameProcessor::FrameProcessor(QObject *parent) : QObject(parent)
{
    qRegisterMetaType<ProcessedFramePtr>();
    for (auto &w : m_workers)
        w = std::make_unique<Worker>(this);
}

FrameProcessor::~FrameProcessor() = default;

void FrameProcessor::submit(RawFrame raw)
{
    m_workers[raw.meta.camera == hm::CameraId::Top ? 0 : 1]->submit(std::move(raw));
}

void FrameProcessor::setLut(std::shared_ptr<const hm::ColourLut> lut, std::uint64_t generation)
{
    for (auto &w : m_workers)
        w->change([&](Worker::Inputs &in) {
            in.lut = lut;
            in.lut_generation = generation;
        });
}

void FrameProcessor::setProfiles(std::shared_ptr<const hm::LandmarkProfiles> profiles)
{
    for (auto &w : m_workers)
        w->change([&](Worker::Inputs &in) { in.profiles = profiles; });
}

void FrameProcessor::setConfig(std::shared_ptr<const hm::RobotConfig> config)
{
    for (auto &w : m_workers)
        w->change([&](Worker::Inputs &in) { in.config = config; });
}

void FrameProcessor::setField(std::shared_ptr<const hm::FieldModel> field)
{
    for (auto &w : m_workers)
        w->change([&](Worker::Inputs &in) { in.field = field; });
}

void FrameProcessor::setLivePlacement(std::optional<hm::Placement> placement)
{
    for (auto &w : m_workers)
        w->change([&](Worker::Inputs &in) { in.live_placement = placement; });
}

void FrameProcessor::setOverlays(const Overlays &overlays)
{
    for (auto &w : m_workers)
        w->change([&](Worker::Inputs &in) { in.overlays = overlays; });
}

void FrameProcessor::clear()
{
    for (auto &w : m_workers)
        w->clear();
}

bool FrameProcessor::isIdle() const
{
    for (const auto &w : m_workers)
        if (!w->idle())
            return false;
    return true;
}

} // namespace hm::widgets
