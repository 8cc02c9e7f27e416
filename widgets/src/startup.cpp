#include "hm/widgets/startup.h"

#include "hm/widgets/calibration_wizard.h"
#include "hm/widgets/frame_processor.h"
#include "hm/widgets/main_window.h"
#include "hm/widgets/robot_panel.h"

#include "hm/core/units.h"
#include "hm/net/robot_client.h"

#include <QApplication>
#include <QTimer>

#include <cstdio>

namespace hm::widgets {

namespace {

// Complete frames of each camera the screenshot waits for after the last change: the first
// may have been taken while the head still moved.
constexpr int kFramesBeforeShot = 2;

bool parseNumbers(const QString &text, int count, std::vector<double> &out)
{
    const QStringList parts = text.split(',');
    if (parts.size() != count)
        return false;
    out.clear();
    for (const QString &p : parts) {
        bool ok = false;
        const double v = p.trimmed().toDouble(&ok);
        if (!ok || !std::isfinite(v))
            return false;
        out.push_back(v);
    }
    return true;
}

} // namespace

bool parseStartupPlan(const QString &robot, const QString &open, const QString &placement, const QString &head,
                      const QString &overlays, const QString &frame, const QString &size, StartupPlan &plan,
                      QString &error)
{
    if (!robot.isEmpty() && !open.isEmpty()) {
        error = "--robot and --open exclude each other: a robot or a saved set";
        return false;
    }
    if (!robot.isEmpty()) {
        const int colon = robot.lastIndexOf(':');
        plan.robot_host = colon > 0 ? robot.left(colon) : robot;
        if (colon > 0) {
            bool ok = false;
            const uint port = robot.mid(colon + 1).toUInt(&ok);
            if (!ok || port == 0 || port > 65535) {
                error = "--robot " + robot + ": the port is not a number in 1..65535";
                return false;
            }
            plan.robot_port = quint16(port);
        }
    }
    plan.set_dir = open;
    std::vector<double> v;
    if (!placement.isEmpty()) {
        if (!parseNumbers(placement, 3, v)) {
            error = "--placement " + placement + ": expected X_MM,Y_MM,HEADING_DEG";
            return false;
        }
        plan.placement = hm::Placement{v[0], v[1], hm::degToRad(v[2])};
    }
    if (!head.isEmpty()) {
        if (!parseNumbers(head, 2, v)) {
            error = "--head " + head + ": expected YAW_DEG,PITCH_DEG";
            return false;
        }
        plan.head = hm::HeadAngles{hm::degToRad(v[0]), hm::degToRad(v[1])};
    }
    if (!overlays.isEmpty()) {
        Overlays o;
        for (const QString &name : overlays.split(',')) {
            const QString n = name.trimmed();
            if (n == "segmentation")
                o.segmentation = true;
            else if (n == "blobs")
                o.blobs = true;
            else if (n == "landmarks")
                o.landmarks = true;
            else if (n == "lines")
                o.lines = true;
            else if (n == "field")
                o.field_model = true;
            else if (n != "none") {
                error = "--overlays: '" + n + "' is not one of segmentation, blobs, landmarks, lines, field, none";
                return false;
            }
        }
        plan.overlays = o;
    }
    if (!frame.isEmpty()) {
        bool ok = false;
        plan.frame = frame.toInt(&ok) - 1;
        if (!ok || plan.frame < 0) {
            error = "--frame " + frame + ": expected a frame number from 1";
            return false;
        }
    }
    const QStringList wh = size.split('x');
    bool okw = false, okh = false;
    if (wh.size() == 2)
        plan.size = QSize(wh[0].toInt(&okw), wh[1].toInt(&okh));
    if (!okw || !okh || plan.size.width() < 400 || plan.size.height() < 300) {
        error = "--size " + size + ": expected WIDTHxHEIGHT, at least 400x300";
        return false;
    }
    return true;
}

StartupSession::StartupSession(MainWindow *window, StartupPlan plan, QObject *parent)
    : QObject(parent), m_window(window), m_plan(std::move(plan))
{
}

bool StartupSession::start()
{
    MainWindow *w = m_window;
    if (m_plan.overlays)
        w->setOverlays(*m_plan.overlays);
    if (m_plan.layout == "top")
        w->setCameraLayout(MainWindow::Layout::TopLarge);
    else if (m_plan.layout == "bottom")
        w->setCameraLayout(MainWindow::Layout::BottomLarge);
    if (!m_plan.dock.isEmpty())
        w->raiseDock(m_plan.dock);
    if (!m_plan.screenshot.isEmpty())
        w->resize(m_plan.size);
    if (m_plan.placement)
        w->setPlacement(*m_plan.placement);

    connect(w, &MainWindow::frameShown, this, [this](hm::CameraId camera, bool complete) {
        if (complete && m_phase == Phase::Frames)
            ++m_complete[camera == hm::CameraId::Top ? 0 : 1];
    });
    connect(w->client(), &hm::net::RobotClient::robotPlaced, this, [this](const hm::net::PlaceRobot &) { m_placed = true; });
    connect(w->client(), &hm::net::RobotClient::headSettled, this, [this](const hm::net::HeadState &) { m_settled = true; });

    if (!m_plan.set_dir.isEmpty()) {
        if (!w->openImageSet(m_plan.set_dir)) {
            std::fprintf(stderr, "hmanager: %s\n", qPrintable(w->lastError()));
            return m_plan.screenshot.isEmpty(); // the window stays open to show the error
        }
        if (m_plan.frame >= 0)
            w->showSetFrame(m_plan.frame);
    } else if (!m_plan.robot_host.isEmpty()) {
        w->connectToRobot(m_plan.robot_host, m_plan.robot_port);
    }
    if (m_plan.screenshot.isEmpty()) {
        // Without a screenshot, placement and head are sent once the robot is there.
        connect(w->client(), &hm::net::RobotClient::connected, this, [this] {
            if (m_plan.placement && (m_window->client()->hello().capabilities & hm::net::CapPlace))
                m_window->placeRobot(*m_plan.placement);
            if (m_plan.head)
                m_window->robotPanel()->setHeadTarget(*m_plan.head);
            m_plan.placement.reset();
            m_plan.head.reset();
        });
        if (m_plan.calibrate)
            openWizard();
        return true;
    }
    if (m_plan.set_dir.isEmpty() && m_plan.robot_host.isEmpty()) {
        std::fprintf(stderr, "hmanager: --screenshot needs --robot or --open\n");
        return false;
    }
    enter(m_plan.set_dir.isEmpty() ? Phase::Connecting : Phase::Frames);
    auto *timer = new QTimer(this);
    connect(timer, &QTimer::timeout, this, &StartupSession::poll);
    timer->start(50);
    // A live capture and its fits take minutes: a screenshot of their results waits for them.
    if (m_plan.calibrate && (m_plan.wizard_page == "results" || m_plan.wizard_page == "push"))
        m_plan.timeout_ms = std::max(m_plan.timeout_ms, 1800000);
    QTimer::singleShot(m_plan.timeout_ms, this, [this] {
        if (m_phase != Phase::Done)
            finish(false, QString("the screenshot timed out after %1 s waiting for %2")
                              .arg(m_plan.timeout_ms / 1000)
                              .arg(m_phase == Phase::Connecting ? "the connection"
                                   : m_phase == Phase::Placing  ? "the robot to be put down"
                                   : m_phase == Phase::Turning  ? "the head to settle"
                                                                : "frames of both cameras"));
    });
    return true;
}

void StartupSession::openWizard()
{
    CalibrationWizard *wizard = m_window->openCalibrationWizard();
    if (!m_plan.radial_spots.empty() || m_plan.pitch_step_deg > 0) {
        QStringList spots;
        for (const hm::Placement &p : m_plan.radial_spots)
            spots << QString::fromStdString(hm::placementArgument(p));
        if (!m_plan.radial_spots.empty())
            wizard->setRadialSpots(spots.join("; "));
        if (m_plan.pitch_step_deg > 0)
            wizard->setPitchStepDeg(m_plan.pitch_step_deg);
    }
}

void StartupSession::enter(Phase phase)
{
    m_phase = phase;
    m_complete[0] = m_complete[1] = 0;
    MainWindow *w = m_window;
    if (phase == Phase::Wizard) {
        openWizard();
        CalibrationWizard *wizard = w->calibrationWizard();
        if (!m_plan.screenshot.isEmpty())
            wizard->resize(m_plan.size);
        connect(wizard, &CalibrationWizard::runFinished, this, [this](bool ok) {
            m_wizard_done = true;
            m_wizard_ok = ok;
        });
        connect(wizard->runner(), &CalibrationRunner::frameCaptured, this,
                [this](hm::CameraId camera, const QImage &) { ++m_wizard_frames[camera == hm::CameraId::Top ? 0 : 1]; });

        if (m_plan.wizard_page != "setup")
            wizard->next(); // starts the capture (or the refit of the set)
        return;
    }
    if (phase == Phase::Placing) {
        m_placed = false;
        w->placeRobot(*m_plan.placement);
    } else if (phase == Phase::Turning) {
        m_settled = false;
        w->robotPanel()->setHeadTarget(*m_plan.head);
    }
}

void StartupSession::poll()
{
    MainWindow *w = m_window;
    switch (m_phase) {
    case Phase::Connecting:
        if (w->client()->isConnected()) {
            const bool can_place = w->client()->hello().capabilities & hm::net::CapPlace;
            if (m_plan.placement && can_place)
                enter(Phase::Placing);
            else if (m_plan.head)
                enter(Phase::Turning);
            else
                enter(Phase::Frames);
        }
        return;
    case Phase::Placing:
        if (m_placed)
            enter(m_plan.head ? Phase::Turning : Phase::Frames);
        return;
    case Phase::Turning:
        if (m_settled)
            enter(Phase::Frames);
        return;
    case Phase::Frames: {
        bool ready = true;
        if (w->imageSet()) {
            ready = w->processor()->isIdle(); // a live stream keeps it busy: there, fresh frames count
            // Each camera the set has a frame of: its frame shown, completely processed.
            for (hm::CameraId c : {hm::CameraId::Top, hm::CameraId::Bottom}) {
                bool has = false;
                for (const hm::FrameInfo &f : w->imageSet()->frames)
                    has = has || f.camera == c;
                const ProcessedFramePtr &r = w->latest(c);
                ready = ready && (!has || (r && r->complete));
            }
        } else {
            ready = ready && m_complete[0] >= kFramesBeforeShot && m_complete[1] >= kFramesBeforeShot;
        }
        if (ready) {
            if (m_plan.calibrate)
                enter(Phase::Wizard);
            else
                finish(true, {});
        }
        return;
    }
    case Phase::Wizard: {
        CalibrationWizard *wizard = w->calibrationWizard();
        const QString &page = m_plan.wizard_page;
        if (page == "setup")
            return finish(true, {});
        if (page == "run" && m_wizard_frames[0] > 0 && m_wizard_frames[1] > 0)
            return finish(true, {});
        if (m_wizard_done) {
            if (!m_wizard_ok)
                return finish(false, "the calibration stopped: " + wizard->lastError());
            if (page == "results" && wizard->currentId() == CalibrationWizard::ResultsPage)
                return finish(true, {});
            if (page == "push" && wizard->currentId() == CalibrationWizard::PushPage)
                return finish(true, {});
            wizard->next();
        }
        return;
    }
    case Phase::Done:
        return;
    }
}

void StartupSession::finish(bool ok, const QString &message)
{
    m_phase = Phase::Done;
    if (ok) {
        QApplication::processEvents();
        QWidget *shown = m_plan.calibrate && m_window->calibrationWizard()
                             ? static_cast<QWidget *>(m_window->calibrationWizard())
                             : m_window;
        ok = shown->grab().save(m_plan.screenshot);
        if (!ok)
            std::fprintf(stderr, "hmanager: could not save %s\n", qPrintable(m_plan.screenshot));
        else
            std::printf("screenshot saved to %s\n", qPrintable(m_plan.screenshot));
    } else {
        std::fprintf(stderr, "hmanager: %s\n", qPrintable(message));
    }
    std::fflush(stdout);
    // Nothing was edited: close without questions.
    QApplication::exit(ok ? 0 : 1);
}

} // namespace hm::widgets
