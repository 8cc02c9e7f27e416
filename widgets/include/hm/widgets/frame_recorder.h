#pragma once

#include "hm/widgets/camera_frame.h"

#include "hm/core/imageset.h"
#include "hm/core/result.h"

#include <QObject>
#include <QString>

#include <condition_variable>
#include <deque>
#include <memory>
#include <mutex>
#include <optional>
#include <thread>

namespace hm::widgets {

/// Records frames as they arrive into an image set, on a thread of its own so the window never
/// waits for the disk: the robot's YUYV bytes as they came (as `calibrate --save-set` writes
/// them), with the head readings, camera height, timestamp and placement of each. Stopping
/// writes the manifest, so the set on disk is valid once stop() returns.
class FrameRecorder : public QObject
{
    Q_OBJECT
public:
    explicit FrameRecorder(QObject *parent = nullptr);
    ~FrameRecorder() override;

    /// Opens the set (refuses a folder that already holds one unless overwrite).
    hm::Status start(const QString &dir, const QString &field_preset, const QString &robot_id,
                     hm::Purpose purpose, bool overwrite);
    bool isRecording() const { return m_writer.has_value(); }
    QString directory() const { return m_dir; }
    hm::Purpose purpose() const { return m_purpose; }
    void setPurpose(hm::Purpose purpose);
    /// Queues a frame (live frames only: Yuyv or Jpeg). Ignored when not recording.
    void record(const RawFrame &frame);
    /// Writes what is queued and the manifest; the number of frames in the set.
    hm::Result<int> stop();
    int queued() const;

signals:
    /// A frame was written (count so far), from the recording thread, delivered queued.
    void frameWritten(int count);
    /// Writing failed; recording stops taking frames. The frames written so far stay.
    void failed(const QString &message);

private:
    void run();

    std::optional<hm::ImageSetWriter> m_writer;
    QString m_dir;
    std::string m_robot_id;
    hm::Purpose m_purpose = hm::Purpose::Free;
    mutable std::mutex m_mutex;
    std::condition_variable m_wake;
    std::deque<RawFrame> m_queue;
    bool m_stop = false;
    int m_written = 0;
    hm::Status m_status;
    std::thread m_thread;
};

} // namespace hm::widgets
