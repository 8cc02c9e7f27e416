#pragma once

#include "hm/widgets/camera_frame.h"

#include "hm/core/nao_head.h"

#include <QObject>
#include <QSize>
#include <QString>

#include <optional>
#include <vector>

namespace hm::widgets {

class MainWindow;

/// What the command line asks the window to do on start: connect to a robot or open a set, put
/// the robot somewhere, turn the head, show overlays, and perhaps save a screenshot and quit.
struct StartupPlan {
    QString robot_host;
    quint16 robot_port = 5710;
    QString set_dir;
    std::optional<hm::Placement> placement;
    std::optional<hm::HeadAngles> head;
    std::optional<Overlays> overlays;
    int frame = -1; ///< index in the set
    QSize size{1500, 860};
    QString screenshot;
    QString layout;
    QString dock;
    /// Open the calibration wizard; with a screenshot, of this page: setup, run, results, push
    /// (run, results and push wait for the wizard's capture and fits).
    bool calibrate = false;
    QString wizard_page = "setup";
    std::vector<hm::Placement> radial_spots; ///< the wizard's radial-sweep spots, when given
    double pitch_step_deg = 0.0;             ///< the wizard's pitch step, when given
    int timeout_ms = 90000;
};

/// Parses the options (texts as given, empty when absent); false with a message on a bad value.
bool parseStartupPlan(const QString &robot, const QString &open, const QString &placement, const QString &head,
                      const QString &overlays, const QString &frame, const QString &size, StartupPlan &plan,
                      QString &error);

/// Carries a plan out. With a screenshot it waits, step by step, for the connection, the
/// placement, the settled head and then fresh, completely processed frames of both cameras (of
/// the frames shown, for a set), saves the window and quits the application: exit code 0, or 1
/// with the reason on stderr when something did not happen within the timeout.
class StartupSession : public QObject
{
    Q_OBJECT
public:
    StartupSession(MainWindow *window, StartupPlan plan, QObject *parent = nullptr);
    /// False when the plan cannot start (a set that does not open).
    bool start();

private:
    enum class Phase { Connecting, Placing, Turning, Frames, Wizard, Done };
    void poll();
    void enter(Phase phase);
    void finish(bool ok, const QString &message);

    MainWindow *m_window;
    StartupPlan m_plan;
    Phase m_phase = Phase::Connecting;
    int m_complete[2] = {0, 0};
    bool m_placed = false;
    bool m_wizard_done = false;
    bool m_wizard_ok = false;
    int m_wizard_frames[2] = {0, 0};
    void openWizard();
    bool m_settled = false;
};

} // namespace hm::widgets
