#include "hm/widgets/calibration_runner.h"

#include "hm/widgets/mat_image.h"

#include <QMetaObject>
#include <QThread>

#include <chrono>

namespace hm::widgets {

namespace {

// The live view during a capture: a frame every 100 ms is plenty and keeps the UI thread free.
constexpr double kFramePeriodS = 0.1;

} // namespace

CalibrationRunner::CalibrationRunner(QObject *parent) : QObject(parent)
{
    qRegisterMetaType<CalibrationOutcomePtr>();
    qRegisterMetaType<hm::CameraId>();
}

CalibrationRunner::~CalibrationRunner()
{
    if (m_thread) {
        m_cancel = true;
        m_thread->wait();
        delete m_thread;
    }
}

bool CalibrationRunner::isRunning() const
{
    return m_thread && m_thread->isRunning();
}

hm::net::CalibrationObserver CalibrationRunner::observer()
{
    hm::net::CalibrationObserver o;
    o.note = [this](const std::string &line) { emit note(QString::fromStdString(line)); };
    o.progress = [this](const std::string &label, int done, int total) {
        emit progress(QString::fromStdString(label), done, total);
    };
    o.stepFinished = [this](const std::string &label) { emit stepFinished(QString::fromStdString(label)); };
    o.cancelled = [this] { return m_cancel.load(); };
    auto last = std::make_shared<std::chrono::steady_clock::time_point>();
    o.frame = [this, last](const hm::net::Image &image, const cv::Mat &bgr) {
        const auto now = std::chrono::steady_clock::now();
        if (std::chrono::duration<double>(now - *last).count() < kFramePeriodS)
            return;
        *last = now;
        emit frameCaptured(image.camera, toQImage(bgr));
    };
    o.putDownByHand = [this](const hm::Placement &at, const std::string &label) -> hm::Status {
        if (!m_placer)
            return hm::Status(hm::makeError("nobody can be asked to put the robot down"));
        bool placed = false;
        // The worker waits while the person is asked on the UI thread.
        QMetaObject::invokeMethod(
            this, [&] { placed = m_placer(at, QString::fromStdString(label)); }, Qt::BlockingQueuedConnection);
        if (!placed)
            return hm::Status(hm::makeError("the robot was not put down at " + hm::placementArgument(at)));
        return {};
    };
    return o;
}

void CalibrationRunner::launch(std::function<void()> work)
{
    if (m_thread) {
        m_thread->wait();
        delete m_thread;
    }
    m_cancel = false;
    m_thread = QThread::create(std::move(work));
    m_thread->start();
}

void CalibrationRunner::startLive(const QString &host, quint16 port, hm::net::CalibrationRequest request)
{
    launch([this, host, port, request]() mutable {
        hm::net::RobotClient client; // of this thread: its socket lives here
        hm::net::CalibrationSession session(client, std::move(request), observer());
        auto outcome = session.run(host, port);
        client.disconnectFromRobot();
        if (outcome)
            emit finished(std::make_shared<const hm::net::CalibrationOutcome>(std::move(*outcome)), {});
        else
            emit finished(std::make_shared<const hm::net::CalibrationOutcome>(session.outcome()),
                          QString::fromStdString(outcome.message()));
    });
}

void CalibrationRunner::startFromSets(const QString &set_dir, const QString &extra_dir,
                                      std::optional<hm::RobotConfig> existing)
{
    launch([this, set_dir, extra_dir, existing] {
        auto outcome = std::make_shared<hm::net::CalibrationOutcome>();
        const hm::Status st = hm::net::fitCalibrationSets(set_dir.toStdString(), extra_dir.toStdString(), existing,
                                                          HM_VERSION, observer(), {}, *outcome);
        emit finished(outcome, st ? QString() : QString::fromStdString(st.message()));
    });
}

} // namespace hm::widgets
