#pragma once

#include "hm/net/calibration_session.h"

#include <QImage>
#include <QObject>
#include <QString>

#include <atomic>
#include <functional>
#include <memory>
#include <optional>

class QThread;

namespace hm::widgets {

using CalibrationOutcomePtr = std::shared_ptr<const hm::net::CalibrationOutcome>;

/// Runs a calibration off the UI thread: a live CalibrationSession on a thread of its own, with a
/// RobotClient of that thread (the window's own connection keeps streaming), or only the fits of
/// saved image sets. Everything it learns comes to the UI thread as signals.
class CalibrationRunner : public QObject
{
    Q_OBJECT
public:
    /// Asks a person to put a real robot down at a placement; true once it stands there. Runs on
    /// the UI thread while the calibration waits.
    using HandPlacer = std::function<bool(const hm::Placement &at, const QString &label)>;

    explicit CalibrationRunner(QObject *parent = nullptr);
    ~CalibrationRunner() override; ///< cancels and waits for the thread

    void setHandPlacer(HandPlacer placer) { m_placer = std::move(placer); }
    void startLive(const QString &host, quint16 port, hm::net::CalibrationRequest request);
    void startFromSets(const QString &set_dir, const QString &extra_dir, std::optional<hm::RobotConfig> existing);
    /// Stops at the next shot; the frames so far stay a valid set and nothing is fitted.
    void cancel() { m_cancel = true; }
    bool isRunning() const;

signals:
    void note(const QString &line);
    void progress(const QString &label, int done, int total);
    void stepFinished(const QString &label);
    /// Frames as the capture takes them (at most ten a second).
    void frameCaptured(hm::CameraId camera, const QImage &image);
    /// error is empty on success, "cancelled" after cancel().
    void finished(hm::widgets::CalibrationOutcomePtr outcome, const QString &error);

private:
    hm::net::CalibrationObserver observer();
    void launch(std::function<void()> work);

    QThread *m_thread = nullptr;
    std::atomic<bool> m_cancel{false};
    HandPlacer m_placer;
};

} // namespace hm::widgets

Q_DECLARE_METATYPE(hm::widgets::CalibrationOutcomePtr)
Q_DECLARE_METATYPE(hm::CameraId)
