#pragma once

#include "hm/widgets/camera_frame.h"
#include "hm/widgets/colour_tools.h"

#include "hm/core/field_model.h"
#include "hm/core/imageset.h"
#include "hm/core/robot_config.h"

#include <QMainWindow>
#include <QMessageBox>

#include <array>
#include <functional>
#include <memory>
#include <optional>

class QActionGroup;
class QComboBox;
class QLabel;
class QTableWidget;
class QTimer;
class QUndoGroup;

namespace hm::net {
class RobotClient;
struct Image;
} // namespace hm::net

namespace hm::widgets {

class CalibrationWizard;
class ColourPanel;
class ColourTableDocument;
class FrameProcessor;
class FrameRecorder;
class ImageView;
class LutSliceView;
class ProfileEditor;
class ProfilesDocument;
class RobotPanel;

struct MainWindowOptions {
    /// Where the autosave keeps recovery copies; empty: the user's application data folder.
    QString recovery_dir;
    int autosave_interval_ms = 60000;
};

/// The workbench window: a robot over the robot protocol (or a saved image set), both cameras
/// with their overlays, the head, the colour table and landmark profile editors, recording.
class MainWindow : public QMainWindow
{
    Q_OBJECT
public:
    using Options = MainWindowOptions;
    /// Questions the window asks (save before closing? restore a recovery copy?). The default
    /// shows a message box; tests answer through their own.
    using Asker = std::function<QMessageBox::StandardButton(const QString &title, const QString &text,
                                                            QMessageBox::StandardButtons buttons)>;

    explicit MainWindow(MainWindowOptions options = MainWindowOptions(), QWidget *parent = nullptr);
    ~MainWindow() override;

    void setAsker(Asker asker) { m_ask = std::move(asker); }

    // Opening things. Errors are shown in the window and returned.
    void connectToRobot(const QString &host, quint16 port);
    void disconnectFromRobot();
    hm::Status openImageSet(const QString &dir);
    hm::Status openColourTable(const QString &path);
    void newColourTable();
    hm::Status saveColourTable(const QString &path);
    hm::Status mergeColourTable(const QString &path, bool other_wins);
    hm::Status openProfiles(const QString &path);
    hm::Status saveProfiles(const QString &path);
    hm::Status openConfig(const QString &path);
    hm::Status setFieldPreset(const QString &preset);

    // The view.
    void setOverlays(const Overlays &overlays);
    Overlays overlays() const { return m_overlays; }
    enum class Layout { SideBySide, TopLarge, BottomLarge };
    void setCameraLayout(Layout layout);
    void showSetFrame(int index);
    /// Raises a dock by name: "robot", "frames", "colour", "table", "profiles", "inspector".
    void raiseDock(const QString &name);

    // The robot.
    void setPlacement(const hm::Placement &placement);
    void placeRobot(const hm::Placement &placement);
    void commandHead(const hm::HeadAngles &target);
    /// Turns the head so that a pixel of a camera comes to the image centre (the Look tool).
    void lookAt(hm::CameraId camera, const QPointF &pixel);

    /// Opens the calibration wizard on the robot connected (or the set open), at the placement
    /// the robot panel gives.
    CalibrationWizard *openCalibrationWizard();
    /// The wizard opened last (null before the first).
    CalibrationWizard *calibrationWizard() const { return m_wizard; }

    // Recording.
    hm::Status startRecording(const QString &dir, hm::Purpose purpose, bool overwrite = false);
    hm::Result<int> stopRecording();

    // Autosave and recovery.
    /// Writes recovery copies of the modified documents now; the number written.
    int autosaveNow();
    /// Offers the recovery copies a previous run left (it crashed); true when restored.
    bool offerRecovery();
    QString recoveryDir() const { return m_recovery_dir; }

    // For the tools and tests.
    /// What a left press / drag / release on a camera image does with the current tool.
    void toolPress(hm::CameraId camera, const QPointF &pixel);
    void toolDrag(hm::CameraId camera, const QPointF &pixel);
    void toolRelease(hm::CameraId camera, const QPointF &pixel);
    /// Seeds field and line from the frames in view (asynchronous; the table changes when done).
    void autoSeed();

    ColourTableDocument *colourTable() const { return m_table.get(); }
    ProfilesDocument *profilesDocument() const { return m_profiles.get(); }
    ImageView *view(hm::CameraId camera) const;
    ColourPanel *colourPanel() const { return m_colour_panel; }
    RobotPanel *robotPanel() const { return m_robot_panel; }
    hm::net::RobotClient *client() const { return m_client; }
    FrameProcessor *processor() const { return m_processor; }
    FrameRecorder *recorder() const { return m_recorder; }
    const ProcessedFramePtr &latest(hm::CameraId camera) const { return m_latest[index(camera)]; }
    const std::shared_ptr<const hm::ImageSet> &imageSet() const { return m_set; }
    /// The last error shown in the window (empty when none).
    QString lastError() const { return m_last_error; }
    /// The pixel inspector's text for the last hovered pixel.
    QString inspectorText() const;
    void inspectPixel(hm::CameraId camera, const QPointF &pixel);

signals:
    /// A processed frame was put in a view.
    void frameShown(hm::CameraId camera, bool complete);
    void errorShown(const QString &message);

protected:
    void closeEvent(QCloseEvent *event) override;
    bool eventFilter(QObject *watched, QEvent *event) override;

private:
    static int index(hm::CameraId camera) { return camera == hm::CameraId::Top ? 0 : 1; }
    void buildViews();
    void buildDocks();
    void buildMenus();
    void showError(const QString &message);
    void clearError();
    void updateTitle();
    void setTableDocument(std::unique_ptr<ColourTableDocument> doc);
    void setProfilesDocument(std::unique_ptr<ProfilesDocument> doc);
    void tableEdited();
    void profilesEdited();
    void onImage(const hm::net::Image &image);
    void onProcessed(const ProcessedFramePtr &result);
    void fillFrameList();
    bool maybeSave();
    void writeSettings() const;
    void readSettings();
    void clearRecovery();
    /// Whether a document may be replaced: unmodified, or the user says to discard its changes.
    bool mayDiscard(const QString &title, bool modified, const QString &name);
    QString askOpenPath(const QString &title, const QString &filter, bool folder = false);
    QString askSavePath(const QString &title, const QString &filter, const QString &suggested);
    void startRecordingInteractive();

    Options m_options;
    Asker m_ask;
    hm::net::RobotClient *m_client = nullptr;
    FrameProcessor *m_processor = nullptr;
    FrameRecorder *m_recorder = nullptr;
    std::unique_ptr<ColourTableDocument> m_table;
    std::unique_ptr<ProfilesDocument> m_profiles;
    std::uint64_t m_lut_generation = 0;
    std::shared_ptr<const hm::RobotConfig> m_config;
    QString m_config_path;
    std::shared_ptr<const hm::FieldModel> m_field;
    std::shared_ptr<const hm::ImageSet> m_set;
    int m_set_frame = -1;
    std::array<ProcessedFramePtr, 2> m_latest;
    Overlays m_overlays;
    QString m_last_error;
    QString m_inspector_text;
    QString m_recovery_dir;
    QTimer *m_autosave = nullptr;
    bool m_sync_head = false;
    bool m_stroke_active = false;
    hm::CameraId m_stroke_camera = hm::CameraId::Top;
    std::optional<QPointF> m_last_stroke_px;

    CalibrationWizard *m_wizard = nullptr;
    ImageView *m_views[2] = {nullptr, nullptr};
    RobotPanel *m_robot_panel = nullptr;
    ColourPanel *m_colour_panel = nullptr;
    LutSliceView *m_slice = nullptr;
    ProfileEditor *m_profile_editor = nullptr;
    QTableWidget *m_frame_list = nullptr;
    QLabel *m_inspector = nullptr;
    QLabel *m_error_banner = nullptr;
    QLabel *m_status_link = nullptr;
    QLabel *m_status_record = nullptr;
    QComboBox *m_purpose = nullptr;
    QUndoGroup *m_undo_group = nullptr;
    QAction *m_record_action = nullptr;
    QAction *m_overlay_actions[5] = {};
    std::map<QString, QDockWidget *> m_docks;
};

} // namespace hm::widgets
