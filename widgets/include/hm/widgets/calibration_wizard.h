#pragma once

#include "hm/widgets/calibration_runner.h"

#include "hm/core/field_model.h"
#include "hm/core/robot_config.h"
#include "hm/net/ssh_deploy.h"

#include <QWizard>

#include <atomic>
#include <functional>
#include <memory>
#include <optional>

class QCheckBox;
class QComboBox;
class QDoubleSpinBox;
class QLabel;
class QLineEdit;
class QListWidget;
class QPlainTextEdit;
class QProgressBar;
class QPushButton;
class QSpinBox;
class QTabWidget;
class QTableWidget;

namespace hm::widgets {

class FieldView;

/// The calibration wizard: where the robot stands, the capture over the link (or the frames of
/// saved sets), the fits with the paper's plots, a validation, and the configuration written and
/// pushed to the robot over SSH. It drives the same CalibrationSession as `hmanager-cli
/// calibrate`, so its values are that command's.
class CalibrationWizard : public QWizard
{
    Q_OBJECT
public:
    enum PageId { SetupPage, RunPage, ResultsPage, PushPage };
    /// Questions (put the robot down there; accept an unknown host key?) go through this; tests
    /// answer them.
    using Asker = std::function<bool(const QString &title, const QString &text)>;

    explicit CalibrationWizard(QWidget *parent = nullptr);
    ~CalibrationWizard() override;

    void setAsker(Asker asker) { m_ask = std::move(asker); }
    /// The robot the workbench is connected to (prefills the setup page).
    void setRobot(const QString &host, quint16 port);
    /// Calibrate from saved sets instead of a robot.
    void setSavedSets(const QString &set_dir, const QString &extra_dir = {});
    void setStation(const hm::Placement &placement);
    void setRadialSpots(const QString &text);
    void setPitchStepDeg(double step_deg);
    void setSetDir(const QString &dir);
    void setFieldPreset(const QString &preset);

    CalibrationRunner *runner() const { return m_runner; }
    /// The last run's outcome (null before one finished); its configuration is not yet written.
    const CalibrationOutcomePtr &outcome() const { return m_outcome; }
    QString lastError() const { return m_error; }
    /// Writes the configuration (atomically); the previous file stays intact on failure.
    hm::Status saveConfig(const QString &path);
    /// Evaluates the configuration on a validation set (the paper's Fig. 7 table).
    hm::Status evaluate(const QString &validation_dir);
    /// The SSH target of the push page.
    void setSshTarget(const hm::net::SshTarget &target, const hm::net::RemoteConfigPath &path);
    /// Compares with the configuration on the robot, pushes, rolls back. Each returns when done;
    /// the SSH work runs on a thread of its own meanwhile and the window keeps answering.
    hm::Status pullAndCompare();
    hm::Status push();
    hm::Status rollback();
    QString pushLog() const;

    void reject() override;

signals:
    void runFinished(bool ok);

private:
    QWizardPage *buildSetup();
    QWizardPage *buildRun();
    QWizardPage *buildResults();
    QWizardPage *buildPush();
    void refreshAdvice();
    void refreshMarkers();
    void startRun();
    /// The run page says why the run ended without a result (shown) and keeps error for lastError().
    void failRun(const QString &shown, const QString &error = {});
    void showOutcome();
    hm::Result<std::unique_ptr<hm::net::SshSession>> openSsh();
    template <typename F>
    void runSsh(const QString &what, F &&job);
    void log(const QString &line);
    bool fromSets() const;
    std::optional<hm::Placement> station() const;

    Asker m_ask;
    CalibrationRunner *m_runner = nullptr;
    CalibrationOutcomePtr m_outcome;
    QString m_error;
    std::optional<hm::FieldModel> m_field;
    bool m_run_done = false;

    // Setup.
    QComboBox *m_source = nullptr;
    QLineEdit *m_host = nullptr;
    QSpinBox *m_port = nullptr;
    QLineEdit *m_set_in = nullptr;
    QLineEdit *m_extra_in = nullptr;
    QComboBox *m_field_preset = nullptr;
    FieldView *m_field_view = nullptr;
    QListWidget *m_advice = nullptr;
    QDoubleSpinBox *m_x = nullptr, *m_y = nullptr, *m_heading = nullptr;
    QLineEdit *m_radial = nullptr;
    QDoubleSpinBox *m_step = nullptr;
    QLineEdit *m_existing = nullptr;
    QLineEdit *m_set_out = nullptr;
    // Run.
    QLabel *m_step_label = nullptr;
    QProgressBar *m_progress = nullptr;
    QLabel *m_time_left = nullptr;
    QPlainTextEdit *m_notes = nullptr;
    QLabel *m_live[2] = {nullptr, nullptr};
    QPushButton *m_cancel = nullptr;
    QLabel *m_run_error = nullptr;
    qint64 m_step_started_ms = 0;
    // Results.
    QTabWidget *m_tabs = nullptr;
    QLabel *m_summary = nullptr;
    QTableWidget *m_fig7 = nullptr;
    QLabel *m_fig7_summary = nullptr;
    // Push.
    QLineEdit *m_config_out = nullptr;
    QLineEdit *m_ssh_host = nullptr, *m_ssh_user = nullptr, *m_ssh_key = nullptr, *m_known_hosts = nullptr,
              *m_remote_dir = nullptr;
    QSpinBox *m_ssh_port = nullptr;
    QTableWidget *m_diff = nullptr;
    QPlainTextEdit *m_push_log = nullptr;
    QListWidget *m_backups = nullptr;
    QString m_remote_name = "config.xml";
    hm::net::SshTarget m_ssh_target;      ///< read from the fields before each SSH job
    hm::net::RemoteConfigPath m_ssh_path;
    std::atomic<bool> m_accept_new_key{false};
};

} // namespace hm::widgets
