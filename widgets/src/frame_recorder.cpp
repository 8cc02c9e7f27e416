#include "hm/widgets/frame_recorder.h"

#include <QMetaObject>

#include <opencv2/imgcodecs.hpp>

namespace hm::widgets {

namespace {

// Frames waiting for the disk beyond this are a disk that cannot keep up: an error, not memory.
constexpr std::size_t kMaxQueuedFrames = 240;

} // namespace

FrameRecorder::FrameRecorder(QObject *parent) : QObject(parent) {}

FrameRecorder::~FrameRecorder()
{
    if (isRecording())
        (void)stop();
}

hm::Status FrameRecorder::start(const QString &dir, const QString &field_preset, const QString &robot_id,
                                hm::Purpose purpose, bool overwrite)
{
    if (isRecording())
        return hm::makeError("already recording into " + m_dir.toStdString());
    auto writer = hm::ImageSetWriter::create(dir.toStdString(), field_preset.toStdString(),
                                             robot_id.toStdString(), overwrite);
    if (!writer)
        return writer.error();
    m_writer.emplace(std::move(*writer));
    m_dir = dir;
    m_robot_id = robot_id.toStdString();
    m_purpose = purpose;
    m_written = 0;
    m_status = hm::Status::success();
    m_stop = false;
    m_thread = std::thread([this] { run(); });
    return hm::Status::success();
}

void FrameRecorder::setPurpose(hm::Purpose purpose)
{
    std::lock_guard<std::mutex> lock(m_mutex);
    m_purpose = purpose;
}

void FrameRecorder::record(const RawFrame &frame)
{
    if (!isRecording() || frame.kind == RawFrame::Kind::SetFile)
        return;
    bool overflow = false;
    {
        std::lock_guard<std::mutex> lock(m_mutex);
        if (!m_status)
            return;
        if (m_queue.size() >= kMaxQueuedFrames) {
            m_status = hm::makeError("the disk does not keep up with the frames: " +
                                     std::to_string(kMaxQueuedFrames) + " frames waiting");
            overflow = true;
        } else {
            RawFrame copy = frame;
            copy.meta.purpose = m_purpose;
            m_queue.push_back(std::move(copy));
        }
    }
    if (overflow)
        emit failed(QString::fromStdString(m_status.message()));
    m_wake.notify_all();
}

int FrameRecorder::queued() const
{
    std::lock_guard<std::mutex> lock(m_mutex);
    return int(m_queue.size());
}

void FrameRecorder::run()
{
    std::unique_lock<std::mutex> lock(m_mutex);
    for (;;) {
        m_wake.wait(lock, [this] { return m_stop || !m_queue.empty(); });
        if (m_queue.empty() && m_stop)
            return;
        RawFrame f = std::move(m_queue.front());
        m_queue.pop_front();
        lock.unlock();

        hm::FrameInfo info;
        info.camera = f.meta.camera;
        info.head = f.meta.head;
        info.camera_height_mm = f.meta.camera_height_mm;
        info.timestamp_s = f.meta.timestamp_s;
        info.robot_id = m_robot_id;
        info.placement = f.meta.placement;
        info.purpose = f.meta.purpose;
        hm::Status s;
        if (f.kind == RawFrame::Kind::Yuyv) {
            if (f.bytes.size() != qsizetype(f.width) * f.height * 2) {
                s = hm::makeError("a YUYV frame of " + std::to_string(f.bytes.size()) + " bytes is not " +
                                  std::to_string(f.width) + "x" + std::to_string(f.height));
            } else {
                info.format = hm::ImageFormat::Yuyv;
                const cv::Mat yuyv(f.height, f.width, CV_8UC2, const_cast<char *>(f.bytes.constData()));
                s = m_writer->addFrame(info, yuyv);
            }
        } else {
            const std::vector<std::uint8_t> bytes(f.bytes.begin(), f.bytes.end());
            const cv::Mat bgr = cv::imdecode(bytes, cv::IMREAD_COLOR);
            if (bgr.empty()) {
                s = hm::makeError("a JPEG frame from the robot does not decode");
            } else {
                info.format = hm::ImageFormat::Png;
                s = m_writer->addFrame(info, bgr);
            }
        }

        lock.lock();
        if (!s) {
            m_status = s;
            m_queue.clear();
            QMetaObject::invokeMethod(this, [this, msg = QString::fromStdString(s.message())] { emit failed(msg); },
                                      Qt::QueuedConnection);
            continue;
        }
        const int count = ++m_written;
        QMetaObject::invokeMethod(this, [this, count] { emit frameWritten(count); }, Qt::QueuedConnection);
    }
}

hm::Result<int> FrameRecorder::stop()
{
    if (!isRecording())
        return hm::makeError("not recording");
    {
        std::lock_guard<std::mutex> lock(m_mutex);
        m_stop = true;
    }
    m_wake.notify_all();
    m_thread.join();
    const hm::Status status = m_status;
    auto set = m_writer->finish(); // the frames written so far make a valid set even after a failure
    m_writer.reset();
    if (!set)
        return set.error();
    if (!status)
        return hm::makeError(status.message() + " (" + std::to_string(set->frames.size()) +
                             " frames before it are saved)");
    return int(set->frames.size());
}

} // namespace hm::widgets
