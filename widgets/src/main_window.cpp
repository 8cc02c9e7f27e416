#include "hm/widgets/main_window.h"

#include "hm/widgets/calibration_wizard.h"
#include "hm/widgets/colour_panel.h"
#include "hm/widgets/colour_table_document.h"
#include "hm/widgets/frame_processor.h"
#include "hm/widgets/frame_recorder.h"
#include "hm/widgets/image_view.h"
#include "hm/widgets/lut_slice_view.h"
#include "hm/widgets/profile_editor.h"
#include "hm/widgets/profiles_document.h"
#include "hm/widgets/robot_panel.h"

#include "hm/core/head_aiming.h"
#include "hm/core/lut_seed.h"
#include "hm/core/units.h"
#include "hm/net/robot_client.h"

#include <QAction>
#include <QApplication>
#include <QCloseEvent>
#include <QComboBox>
#include <QDateTime>
#include <QDir>
#include <QDockWidget>
#include <QFileDialog>
#include <QFileInfo>
#include <QHeaderView>
#include <QLabel>
#include <QMenuBar>
#include <QPointer>
#include <QScrollArea>
#include <QSettings>
#include <QSplitter>
#include <QStandardPaths>
#include <QStatusBar>
#include <QTableWidget>
#include <QThread>
#include <QTimer>
#include <QToolBar>
#include <QUndoGroup>
#include <QUndoStack>
#include <QVBoxLayout>

#include <cmath>

namespace hm::widgets {

namespace {

QString qs(const std::string &s)
{
    return QString::fromStdString(s);
}

QString cameraName(hm::CameraId camera)
{
    return camera == hm::CameraId::Top ? QObject::tr("top") : QObject::tr("bottom");
}

constexpr const char *kRecoveryTable = "colour-table.hmlut";
constexpr const char *kRecoveryProfiles = "landmark-profiles.xml";
constexpr const char *kRecoveryIndex = "recovery.ini";
// The Look tool aims at the clicked pixel's ray this far out: far enough that the camera's
// offset from the neck hardly changes where it points.
constexpr double kLookDistanceMm = 3000.0;

} // namespace

MainWindow::MainWindow(Options options, QWidget *parent)
    : QMainWindow(parent), m_options(std::move(options)), m_client(new hm::net::RobotClient(this)),
      m_processor(new FrameProcessor(this)), m_recorder(new FrameRecorder(this))
{
    m_recovery_dir = m_options.recovery_dir.isEmpty()
                         ? QStandardPaths::writableLocation(QStandardPaths::AppDataLocation) + "/recovery"
                         : m_options.recovery_dir;
    m_ask = [this](const QString &title, const QString &text, QMessageBox::StandardButtons buttons) {
        return QMessageBox::question(this, title, text, buttons);
    };
    m_undo_group = new QUndoGroup(this);
    m_overlays.segmentation = true;

    buildViews();
    buildDocks();
    buildMenus();

    connect(m_client, &hm::net::RobotClient::imageReceived, this, &MainWindow::onImage);
    connect(m_client, &hm::net::RobotClient::connected, this, [this](const hm::net::Hello &hello) {
        clearError();
        m_set.reset();
        m_frame_list->setRowCount(0);
        for (hm::CameraId c : {hm::CameraId::Top, hm::CameraId::Bottom})
            m_client->startStream(c, m_robot_panel->streamRateHz());
        if (hello.capabilities & hm::net::CapConfigStatus)
            m_client->requestConfigStatus();
        m_sync_head = true; // the sliders take the head's reading once
        m_client->requestHeadState();
        m_status_link->setText(tr("%1 connected").arg(hello.robot_id));
        updateTitle();
    });
    connect(m_client, &hm::net::RobotClient::disconnected, this, [this](const QString &reason) {
        m_status_link->setText(tr("connection lost: %1 — reconnecting").arg(reason));
    });
    connect(m_client, &hm::net::RobotClient::robotError, this, [this](const hm::net::ErrorMessage &e) {
        // What a robot cannot do at all (no configuration module, say) is a fact, not an error.
        if (e.code == hm::net::ErrorMessage::Unsupported)
            statusBar()->showMessage(tr("The robot says: %1").arg(e.message), 8000);
        else
            showError(tr("The robot refused a request: %1").arg(e.message));
    });
    connect(m_client, &hm::net::RobotClient::headStateReceived, this, [this](const hm::net::HeadState &s) {
        if (!m_sync_head)
            return;
        m_sync_head = false;
        m_robot_panel->setHeadTarget(s.reading);
    });
    connect(m_client, &hm::net::RobotClient::robotPlaced, this, [this](const hm::net::PlaceRobot &) {
        statusBar()->showMessage(tr("The robot stands at its new placement"), 5000);
    });
    connect(m_processor, &FrameProcessor::processed, this, &MainWindow::onProcessed);
    connect(m_recorder, &FrameRecorder::frameWritten, this, [this](int count) {
        m_status_record->setText(tr("● recording: %1 frames").arg(count));
    });
    connect(m_recorder, &FrameRecorder::failed, this, [this](const QString &why) {
        showError(tr("Recording stopped: %1").arg(why));
    });

    (void)setFieldPreset("spl2012");
    newColourTable();
    if (auto profiles = hm::LandmarkProfiles::standard())
        setProfilesDocument(std::make_unique<ProfilesDocument>(std::move(*profiles)));
    else
        showError(tr("The standard landmark profiles did not load: %1").arg(qs(profiles.message())));
    setOverlays(m_overlays);

    m_autosave = new QTimer(this);
    m_autosave->setInterval(m_options.autosave_interval_ms);
    connect(m_autosave, &QTimer::timeout, this, [this] { autosaveNow(); });
    m_autosave->start();

    resize(1600, 950);
    readSettings();
    updateTitle();
}

MainWindow::~MainWindow()
{
    if (m_recorder->isRecording())
        (void)m_recorder->stop();
    // The documents go after the window's members: what they signal on the way out reaches no one.
    if (m_table)
        m_table->disconnect(this);
    if (m_profiles)
        m_profiles->disconnect(this);
    m_undo_group->setActiveStack(nullptr);
    m_slice->setDocument(nullptr);
    m_profile_editor->setDocument(nullptr);
}

ImageView *MainWindow::view(hm::CameraId camera) const
{
    return m_views[index(camera)];
}

// ---- building the window ----------------------------------------------------------------------

void MainWindow::buildViews()
{
    auto *central = new QWidget;
    auto *layout = new QVBoxLayout(central);
    layout->setContentsMargins(0, 0, 0, 0);
    layout->setSpacing(0);
    m_error_banner = new QLabel;
    m_error_banner->setObjectName("errorBanner");
    m_error_banner->setWordWrap(true);
    m_error_banner->setStyleSheet("QLabel { background: #b00020; color: white; padding: 6px; }");
    m_error_banner->setToolTip(tr("Click to dismiss"));
    m_error_banner->hide();
    m_error_banner->installEventFilter(this);
    layout->addWidget(m_error_banner);

    auto *split = new QSplitter(Qt::Horizontal);
    split->setObjectName("cameraSplitter");
    for (hm::CameraId c : {hm::CameraId::Top, hm::CameraId::Bottom}) {
        auto *v = new ImageView(c == hm::CameraId::Top ? tr("Top camera") : tr("Bottom camera"));
        v->setObjectName(c == hm::CameraId::Top ? "topView" : "bottomView");
        m_views[index(c)] = v;
        split->addWidget(v);
        connect(v, &ImageView::pixelHovered, this, [this, c](double u, double px_v) { inspectPixel(c, {u, px_v}); });
        connect(v, &ImageView::leftPressed, this, [this, c](QPointF px, Qt::KeyboardModifiers) { toolPress(c, px); });
        connect(v, &ImageView::leftDragged, this, [this, c](QPointF px) { toolDrag(c, px); });
        connect(v, &ImageView::leftReleased, this, [this, c](QPointF px) { toolRelease(c, px); });
        connect(v, &ImageView::headNudged, this, [this](double dyaw, double dpitch) {
            hm::HeadAngles t = m_robot_panel->headTarget();
            t.yaw_rad += dyaw;
            t.pitch_rad += dpitch;
            m_robot_panel->setHeadTarget(t);
        });
    }
    layout->addWidget(split, 1);
    setCentralWidget(central);

    m_status_link = new QLabel(tr("not connected"));
    m_status_record = new QLabel;
    statusBar()->addWidget(m_status_link, 1);
    statusBar()->addPermanentWidget(m_status_record);
}

void MainWindow::buildDocks()
{
    auto addDock = [this](const QString &name, const QString &title, QWidget *w, Qt::DockWidgetArea area) {
        auto *dock = new QDockWidget(title, this);
        dock->setObjectName(name + "Dock");
        // Panels scroll rather than dictate the window's height (a laptop's screen holds it).
        auto *scroll = new QScrollArea;
        scroll->setWidget(w);
        scroll->setWidgetResizable(true);
        scroll->setFrameShape(QFrame::NoFrame);
        dock->setWidget(scroll);
        addDockWidget(area, dock);
        m_docks[name] = dock;
        return dock;
    };

    m_robot_panel = new RobotPanel(m_client);
    addDock("robot", tr("Robot"), m_robot_panel, Qt::LeftDockWidgetArea);
    connect(m_robot_panel, &RobotPanel::connectRequested, this, &MainWindow::connectToRobot);
    connect(m_robot_panel, &RobotPanel::disconnectRequested, this, &MainWindow::disconnectFromRobot);
    connect(m_robot_panel, &RobotPanel::headTargetChanged, this, &MainWindow::commandHead);
    connect(m_robot_panel, &RobotPanel::placeRequested, this, &MainWindow::placeRobot);
    connect(m_robot_panel, &RobotPanel::placementChanged, this,
            [this](std::optional<hm::Placement> p) { m_processor->setLivePlacement(p); });
    connect(m_robot_panel, &RobotPanel::fieldPresetChanged, this, [this](const QString &preset) {
        hm::Status s = setFieldPreset(preset);
        (void)s;
    });
    connect(m_robot_panel, &RobotPanel::streamRateChanged, this, [this](double hz) {
        for (hm::CameraId c : {hm::CameraId::Top, hm::CameraId::Bottom})
            if (m_client->isStreaming(c))
                m_client->startStream(c, hz);
    });

    m_frame_list = new QTableWidget;
    m_frame_list->setObjectName("frameList");
    m_frame_list->setColumnCount(7);
    m_frame_list->setHorizontalHeaderLabels(
        {tr("#"), tr("Camera"), tr("Purpose"), tr("Yaw °"), tr("Pitch °"), tr("Placement"), tr("File")});
    m_frame_list->setSelectionBehavior(QAbstractItemView::SelectRows);
    m_frame_list->setSelectionMode(QAbstractItemView::SingleSelection);
    m_frame_list->setEditTriggers(QAbstractItemView::NoEditTriggers);
    m_frame_list->verticalHeader()->hide();
    m_frame_list->horizontalHeader()->setStretchLastSection(true);
    connect(m_frame_list, &QTableWidget::currentCellChanged, this, [this](int row, int, int, int) {
        if (row >= 0 && m_set)
            showSetFrame(row);
    });
    addDock("frames", tr("Image set"), m_frame_list, Qt::LeftDockWidgetArea);
    tabifyDockWidget(m_docks["robot"], m_docks["frames"]);
    m_docks["robot"]->raise();

    m_colour_panel = new ColourPanel;
    addDock("colour", tr("Colour"), m_colour_panel, Qt::RightDockWidgetArea);
    connect(m_colour_panel, &ColourPanel::toolChanged, this, [this](ImageTool tool) {
        const bool brush = tool == ImageTool::Brush || tool == ImageTool::Erase;
        for (ImageView *v : m_views)
            v->setBrushRadius(brush ? m_colour_panel->brushRadiusPx() : 0.0);
    });
    connect(m_colour_panel, &ColourPanel::brushRadiusChanged, this, [this](double r) {
        const bool brush = m_colour_panel->tool() == ImageTool::Brush || m_colour_panel->tool() == ImageTool::Erase;
        for (ImageView *v : m_views)
            v->setBrushRadius(brush ? r : 0.0);
    });
    connect(m_colour_panel, &ColourPanel::seedRequested, this, &MainWindow::autoSeed);
    connect(m_colour_panel, &ColourPanel::clearClassRequested, this, [this](hm::ClassId id) {
        m_table->push(std::make_unique<hm::ClearClassCommand>(m_table->commandTarget(), id));
    });

    m_slice = new LutSliceView;
    addDock("table", tr("Colour table"), m_slice, Qt::RightDockWidgetArea);
    connect(m_colour_panel, &ColourPanel::currentClassChanged, m_slice, &LutSliceView::setCurrentClass);
    // The slice's legend picks the class too: both always paint the same one.
    connect(m_slice, &LutSliceView::currentClassChanged, m_colour_panel, &ColourPanel::setCurrentClass);

    m_profile_editor = new ProfileEditor;
    addDock("profiles", tr("Landmark profiles"), m_profile_editor, Qt::RightDockWidgetArea);
    tabifyDockWidget(m_docks["table"], m_docks["profiles"]);
    m_docks["table"]->raise();

    m_inspector = new QLabel(tr("Move the mouse over a camera image"));
    m_inspector->setObjectName("pixelInspector");
    m_inspector->setWordWrap(true);
    m_inspector->setTextInteractionFlags(Qt::TextSelectableByMouse);
    m_inspector->setMargin(6);
    m_inspector->setAlignment(Qt::AlignTop | Qt::AlignLeft);
    addDock("inspector", tr("Pixel inspector"), m_inspector, Qt::LeftDockWidgetArea);
}

void MainWindow::buildMenus()
{
    QMenu *file = menuBar()->addMenu(tr("&File"));
    QAction *connectAction = file->addAction(tr("&Connect to robot…"), this, [this] {
        raiseDock("robot");
        m_robot_panel->setFocus();
    });
    connectAction->setShortcut(QKeySequence(tr("Ctrl+K")));
    file->addAction(tr("&Open image set…"), this, [this] {
        const QString dir = askOpenPath(tr("Open an image set"), {}, true);
        if (!dir.isEmpty())
            (void)openImageSet(dir);
    })->setShortcut(QKeySequence::Open);
    file->addSeparator();
    file->addAction(tr("&New colour table"), this, [this] {
        if (!mayDiscard(tr("New colour table"), m_table->isModified(), m_table->displayName()))
            return;
        newColourTable();
    })->setShortcut(QKeySequence::New);
    file->addAction(tr("Open colour &table…"), this, [this] {
        const QString path = askOpenPath(tr("Open a colour table"), tr("Colour tables (*.hmlut)"));
        if (!path.isEmpty())
            (void)openColourTable(path);
    })->setShortcut(QKeySequence(tr("Ctrl+Shift+O")));
    file->addAction(tr("&Save colour table"), this, [this] { (void)saveColourTable(m_table->filePath()); })
        ->setShortcut(QKeySequence::Save);
    file->addAction(tr("Save colour table &as…"), this, [this] { (void)saveColourTable({}); })
        ->setShortcut(QKeySequence(tr("Ctrl+Shift+S")));
    file->addAction(tr("&Merge colour table…"), this, [this] {
        const QString path = askOpenPath(tr("Merge a colour table into this one"), tr("Colour tables (*.hmlut)"));
        if (path.isEmpty())
            return;
        const auto answer = m_ask(tr("Merge colour table"),
                                  tr("Should the other table's classes win where both tables assign a cell?\n"
                                     "Yes: the other table wins. No: it only fills cells this table leaves unknown."),
                                  QMessageBox::Yes | QMessageBox::No | QMessageBox::Cancel);
        if (answer != QMessageBox::Cancel)
            (void)mergeColourTable(path, answer == QMessageBox::Yes);
    });
    file->addSeparator();
    file->addAction(tr("Open landmark &profiles…"), this, [this] {
        const QString path = askOpenPath(tr("Open landmark profiles"), tr("Landmark profiles (*.xml)"));
        if (!path.isEmpty())
            (void)openProfiles(path);
    });
    file->addAction(tr("Save landmark profiles"), this, [this] { (void)saveProfiles(m_profiles->filePath()); })
        ->setShortcut(QKeySequence(tr("Ctrl+Alt+S")));
    file->addAction(tr("Save landmark profiles as…"), this, [this] { (void)saveProfiles({}); });
    file->addSeparator();
    file->addAction(tr("Open &configuration…"), this, [this] {
        const QString path = askOpenPath(tr("Open a robot configuration"), tr("Configurations (*.xml)"));
        if (!path.isEmpty())
            (void)openConfig(path);
    });
    file->addSeparator();
    file->addAction(tr("&Quit"), this, &QWidget::close)->setShortcut(QKeySequence::Quit);

    QMenu *edit = menuBar()->addMenu(tr("&Edit"));
    QAction *undo = m_undo_group->createUndoAction(this, tr("&Undo"));
    undo->setShortcut(QKeySequence::Undo);
    QAction *redo = m_undo_group->createRedoAction(this, tr("&Redo"));
    redo->setShortcuts({QKeySequence(tr("Ctrl+Shift+Z")), QKeySequence(tr("Ctrl+Y"))});
    edit->addAction(undo);
    edit->addAction(redo);

    QMenu *viewMenu = menuBar()->addMenu(tr("&View"));
    const struct {
        const char *text;
        const char *key;
        bool Overlays::*flag;
    } overlayEntries[] = {
        {"&Segmentation", "Ctrl+1", &Overlays::segmentation},
        {"&Blobs", "Ctrl+2", &Overlays::blobs},
        {"&Landmarks (with the reasons for rejected candidates)", "Ctrl+3", &Overlays::landmarks},
        {"Detected field lines and &corners", "Ctrl+4", &Overlays::lines},
        {"&Field model through the configuration", "Ctrl+5", &Overlays::field_model},
    };
    auto *overlayBar = addToolBar(tr("Overlays"));
    overlayBar->setObjectName("overlayToolBar");
    int i = 0;
    for (const auto &e : overlayEntries) {
        QAction *a = viewMenu->addAction(tr(e.text));
        a->setCheckable(true);
        a->setShortcut(QKeySequence(tr(e.key)));
        const auto flag = e.flag;
        connect(a, &QAction::toggled, this, [this, flag](bool on) {
            Overlays o = m_overlays;
            o.*flag = on;
            setOverlays(o);
        });
        m_overlay_actions[i++] = a;
        overlayBar->addAction(a);
    }
    // Short names on the tool bar.
    const char *shortNames[] = {"Segmentation", "Blobs", "Landmarks", "Lines", "Field model"};
    for (int k = 0; k < 5; ++k)
        m_overlay_actions[k]->setIconText(tr(shortNames[k]));
    viewMenu->addSeparator();
    viewMenu->addAction(tr("Cameras side by side"), this, [this] { setCameraLayout(Layout::SideBySide); })
        ->setShortcut(QKeySequence(tr("F2")));
    viewMenu->addAction(tr("Top camera large"), this, [this] { setCameraLayout(Layout::TopLarge); })
        ->setShortcut(QKeySequence(tr("F3")));
    viewMenu->addAction(tr("Bottom camera large"), this, [this] { setCameraLayout(Layout::BottomLarge); })
        ->setShortcut(QKeySequence(tr("F4")));
    viewMenu->addSeparator();
    viewMenu->addAction(tr("Zoom &in"), this, [this] { for (ImageView *v : m_views) v->zoomIn(); })
        ->setShortcut(QKeySequence::ZoomIn);
    viewMenu->addAction(tr("Zoom &out"), this, [this] { for (ImageView *v : m_views) v->zoomOut(); })
        ->setShortcut(QKeySequence::ZoomOut);
    viewMenu->addAction(tr("&Fit to window"), this, [this] { for (ImageView *v : m_views) v->fitToWindow(); })
        ->setShortcut(QKeySequence(tr("Ctrl+0")));
    viewMenu->addSeparator();
    QMenu *panels = viewMenu->addMenu(tr("&Panels"));
    for (const auto &[name, dock] : m_docks)
        panels->addAction(dock->toggleViewAction());

    QMenu *robot = menuBar()->addMenu(tr("&Robot"));
    robot->addAction(tr("&Disconnect"), this, &MainWindow::disconnectFromRobot);
    robot->addAction(tr("&Put the simulated robot at the placement"), this, [this] {
        if (auto p = m_robot_panel->placement())
            placeRobot(*p);
        else
            showError(tr("Enter where the robot should stand in the Robot panel first"));
    });
    robot->addAction(tr("&Calibrate…"), this, [this] { openCalibrationWizard(); })
        ->setShortcut(QKeySequence(tr("Ctrl+Shift+C")));
    robot->addSeparator();
    auto *recordBar = addToolBar(tr("Recording"));
    recordBar->setObjectName("recordToolBar");
    m_purpose = new QComboBox;
    m_purpose->setObjectName("recordPurpose");
    m_purpose->setToolTip(tr("What the recorded frames are for (written into the manifest)"));
    for (hm::Purpose p : {hm::Purpose::Free, hm::Purpose::Colour, hm::Purpose::PitchSweep, hm::Purpose::Offset,
                          hm::Purpose::RadialSweep, hm::Purpose::Validation})
        m_purpose->addItem(qs(hm::toString(p)), int(p));
    connect(m_purpose, QOverload<int>::of(&QComboBox::currentIndexChanged), this, [this](int) {
        m_recorder->setPurpose(hm::Purpose(m_purpose->currentData().toInt()));
    });
    m_record_action = robot->addAction(tr("&Record into an image set…"));
    m_record_action->setCheckable(true);
    m_record_action->setShortcut(QKeySequence(tr("Ctrl+R")));
    connect(m_record_action, &QAction::triggered, this, [this](bool on) {
        if (on) {
            startRecordingInteractive();
        } else {
            auto n = stopRecording();
            if (n)
                statusBar()->showMessage(tr("Saved %1 frames in %2").arg(*n).arg(m_recorder->directory()), 8000);
        }
    });
    recordBar->addWidget(new QLabel(tr(" Purpose ")));
    recordBar->addWidget(m_purpose);
    recordBar->addAction(m_record_action);

    QMenu *help = menuBar()->addMenu(tr("&Help"));
    help->addAction(tr("&About hmanager"), this, [this] {
        QMessageBox::about(this, tr("About hmanager"),
                           tr("hmanager %1: the camera calibration workbench for Nao robots.\n"
                              "The user guide is docs/guide.md in the source tree.")
                               .arg(QApplication::applicationVersion()));
    });
}

// ---- documents ----------------------------------------------------------------------------------

void MainWindow::setTableDocument(std::unique_ptr<ColourTableDocument> doc)
{
    if (m_table)
        m_undo_group->removeStack(m_table->undoStack());
    m_slice->setDocument(nullptr);
    m_table = std::move(doc);
    m_undo_group->addStack(m_table->undoStack());
    m_undo_group->setActiveStack(m_table->undoStack());
    connect(m_table.get(), &ColourTableDocument::tableChanged, this, &MainWindow::tableEdited);
    connect(m_table.get(), &ColourTableDocument::modifiedChanged, this, &MainWindow::updateTitle);
    connect(m_table.get(), &ColourTableDocument::filePathChanged, this, &MainWindow::updateTitle);
    m_colour_panel->setClasses(m_table->lut().classes());
    m_slice->setDocument(m_table.get());
    m_slice->setCurrentClass(m_colour_panel->currentClass());
    tableEdited();
    updateTitle();
}

void MainWindow::setProfilesDocument(std::unique_ptr<ProfilesDocument> doc)
{
    if (m_profiles)
        m_undo_group->removeStack(m_profiles->undoStack());
    m_profile_editor->setDocument(nullptr);
    m_profiles = std::move(doc);
    m_undo_group->addStack(m_profiles->undoStack());
    connect(m_profiles.get(), &ProfilesDocument::profilesChanged, this, &MainWindow::profilesEdited);
    connect(m_profiles.get(), &ProfilesDocument::modifiedChanged, this, &MainWindow::updateTitle);
    connect(m_profiles.get(), &ProfilesDocument::filePathChanged, this, &MainWindow::updateTitle);
    m_profile_editor->setDocument(m_profiles.get());
    profilesEdited();
    updateTitle();
}

void MainWindow::tableEdited()
{
    m_undo_group->setActiveStack(m_table->undoStack());
    m_processor->setLut(std::make_shared<const hm::ColourLut>(m_table->lut()), ++m_lut_generation);
    m_colour_panel->setCellCounts(m_table->lut().cellsPerClass());
}

void MainWindow::profilesEdited()
{
    if (m_profiles->undoStack()->count() > 0)
        m_undo_group->setActiveStack(m_profiles->undoStack());
    m_processor->setProfiles(std::make_shared<const hm::LandmarkProfiles>(m_profiles->profiles()));
}

void MainWindow::newColourTable()
{
    auto classes = hm::ColourClasses::standard();
    if (!classes) {
        showError(tr("The colour classes did not load: %1").arg(qs(classes.message())));
        return;
    }
    auto lut = hm::ColourLut::create(*classes);
    if (!lut) {
        showError(qs(lut.message()));
        return;
    }
    setTableDocument(std::make_unique<ColourTableDocument>(std::move(*lut)));
}

hm::Status MainWindow::openColourTable(const QString &path)
{
    if (m_table && !mayDiscard(tr("Open colour table"), m_table->isModified(), m_table->displayName()))
        return hm::makeError("cancelled");
    auto doc = ColourTableDocument::open(path);
    if (!doc) {
        showError(tr("The colour table did not open: %1").arg(qs(doc.message())));
        return doc.error();
    }
    setTableDocument(std::move(*doc));
    clearError();
    return hm::Status::success();
}

hm::Status MainWindow::saveColourTable(const QString &path)
{
    const QString target =
        path.isEmpty() ? askSavePath(tr("Save the colour table"), tr("Colour tables (*.hmlut)"), "colour-table.hmlut") : path;
    if (target.isEmpty())
        return hm::makeError("cancelled");
    hm::Status s = m_table->save(target);
    if (!s) {
        showError(tr("The colour table was not saved (the file on disk is unchanged): %1").arg(qs(s.message())));
        return s;
    }
    statusBar()->showMessage(tr("Saved the colour table to %1").arg(target), 5000);
    autosaveNow();
    return s;
}

hm::Status MainWindow::mergeColourTable(const QString &path, bool other_wins)
{
    auto other = hm::ColourLut::load(path.toStdString());
    if (!other) {
        showError(tr("The table to merge did not open: %1").arg(qs(other.message())));
        return other.error();
    }
    auto cmd = hm::MergeTablesCommand::create(m_table->commandTarget(), *other,
                                              other_wins ? hm::MergePolicy::OtherWins : hm::MergePolicy::FillUnknown);
    if (!cmd) {
        showError(tr("The tables cannot be merged: %1").arg(qs(cmd.message())));
        return cmd.error();
    }
    m_table->push(std::move(*cmd));
    return hm::Status::success();
}

hm::Status MainWindow::openProfiles(const QString &path)
{
    if (m_profiles && !mayDiscard(tr("Open landmark profiles"), m_profiles->isModified(), m_profiles->displayName()))
        return hm::makeError("cancelled");
    auto doc = ProfilesDocument::open(path);
    if (!doc) {
        showError(tr("The landmark profiles did not open: %1").arg(qs(doc.message())));
        return doc.error();
    }
    setProfilesDocument(std::move(*doc));
    clearError();
    return hm::Status::success();
}

hm::Status MainWindow::saveProfiles(const QString &path)
{
    const QString target = path.isEmpty() ? askSavePath(tr("Save the landmark profiles"), tr("Landmark profiles (*.xml)"),
                                                        "landmark-profiles.xml")
                                          : path;
    if (target.isEmpty())
        return hm::makeError("cancelled");
    hm::Status s = m_profiles->save(target);
    if (!s) {
        showError(tr("The landmark profiles were not saved (the file on disk is unchanged): %1").arg(qs(s.message())));
        return s;
    }
    statusBar()->showMessage(tr("Saved the landmark profiles to %1").arg(target), 5000);
    autosaveNow();
    return s;
}

hm::Status MainWindow::openConfig(const QString &path)
{
    auto config = hm::RobotConfig::read(path.toStdString());
    if (!config) {
        showError(tr("The configuration did not open: %1").arg(qs(config.message())));
        return config.error();
    }
    m_config = std::make_shared<const hm::RobotConfig>(std::move(*config));
    m_config_path = path;
    m_processor->setConfig(m_config);
    if (m_config->calibration_placement && !m_robot_panel->placement())
        m_robot_panel->setPlacement(*m_config->calibration_placement);
    statusBar()->showMessage(tr("Pixels become ground points through %1").arg(QFileInfo(path).fileName()), 5000);
    updateTitle();
    return hm::Status::success();
}

hm::Status MainWindow::setFieldPreset(const QString &preset)
{
    auto field = hm::FieldModel::preset(preset.toStdString());
    if (!field) {
        showError(tr("The field %1 did not load: %2").arg(preset, qs(field.message())));
        return field.error();
    }
    m_field = std::make_shared<const hm::FieldModel>(std::move(*field));
    m_processor->setField(m_field);
    if (m_robot_panel->fieldPreset() != preset)
        m_robot_panel->setFieldPreset(preset);
    return hm::Status::success();
}

// ---- robot and image set ------------------------------------------------------------------------

void MainWindow::connectToRobot(const QString &host, quint16 port)
{
    m_set.reset();
    m_set_frame = -1;
    m_frame_list->setRowCount(0);
    m_processor->clear();
    m_robot_panel->setAddress(host, port);
    m_robot_panel->rememberRobot(host, port);
    m_client->connectToRobot(host, port);
    raiseDock("robot");
    updateTitle();
}

void MainWindow::disconnectFromRobot()
{
    m_client->disconnectFromRobot();
    m_status_link->setText(tr("not connected"));
}

void MainWindow::onImage(const hm::net::Image &image)
{
    RawFrame raw;
    raw.meta.camera = image.camera;
    raw.meta.head = image.head;
    raw.meta.camera_height_mm = image.camera_height_mm;
    raw.meta.timestamp_s = image.timestamp_s;
    raw.meta.sequence = image.sequence;
    if (auto p = m_robot_panel->placement())
        raw.meta.placement = hm::FramePlacement{*p, hm::PlacementKind::Nominal};
    raw.kind = image.format == hm::net::ImageFormat::Jpeg ? RawFrame::Kind::Jpeg : RawFrame::Kind::Yuyv;
    raw.width = image.width;
    raw.height = image.height;
    raw.bytes = image.data;
    if (m_recorder->isRecording())
        m_recorder->record(raw);
    m_processor->submit(std::move(raw));
}

hm::Status MainWindow::openImageSet(const QString &dir)
{
    auto set = hm::ImageSet::read(dir.toStdString());
    if (!set) {
        showError(tr("The image set did not open: %1").arg(qs(set.message())));
        return set.error();
    }
    if (set->frames.empty()) {
        showError(tr("The image set %1 holds no frame").arg(dir));
        return hm::makeError("empty set");
    }
    if (m_client->state() != hm::net::RobotClient::State::Disconnected)
        m_client->disconnectFromRobot();
    m_processor->clear();
    m_latest = {};
    for (ImageView *v : m_views)
        v->setResult(nullptr);
    m_set = std::make_shared<const hm::ImageSet>(std::move(*set));
    if (!m_set->field_preset.empty())
        (void)setFieldPreset(qs(m_set->field_preset));
    fillFrameList();
    raiseDock("frames");
    clearError();
    // The first frame of each camera, so both views show something.
    for (hm::CameraId c : {hm::CameraId::Bottom, hm::CameraId::Top})
        for (std::size_t i = 0; i < m_set->frames.size(); ++i)
            if (m_set->frames[i].camera == c) {
                m_frame_list->setCurrentCell(int(i), 0);
                break;
            }
    updateTitle();
    return hm::Status::success();
}

void MainWindow::fillFrameList()
{
    m_frame_list->setRowCount(int(m_set->frames.size()));
    for (int row = 0; row < int(m_set->frames.size()); ++row) {
        const hm::FrameInfo &f = m_set->frames[std::size_t(row)];
        QString placement = tr("—");
        if (f.placement)
            placement = tr("%1 (%2, %3, %4°)")
                            .arg(f.placement->kind == hm::PlacementKind::Measured ? tr("measured") : tr("nominal"))
                            .arg(f.placement->placement.x_mm, 0, 'f', 0)
                            .arg(f.placement->placement.y_mm, 0, 'f', 0)
                            .arg(hm::radToDeg(f.placement->placement.heading_rad), 0, 'f', 0);
        const QStringList cells = {QString::number(row + 1),
                                   cameraName(f.camera),
                                   qs(hm::toString(f.purpose)),
                                   QString::number(hm::radToDeg(f.head.yaw_rad), 'f', 1),
                                   QString::number(hm::radToDeg(f.head.pitch_rad), 'f', 1),
                                   placement,
                                   qs(f.file)};
        for (int col = 0; col < cells.size(); ++col)
            m_frame_list->setItem(row, col, new QTableWidgetItem(cells[col]));
    }
    m_frame_list->resizeColumnsToContents();
}

void MainWindow::showSetFrame(int i)
{
    if (!m_set || i < 0 || i >= int(m_set->frames.size()))
        return;
    m_set_frame = i;
    const hm::FrameInfo &f = m_set->frames[std::size_t(i)];
    RawFrame raw;
    raw.kind = RawFrame::Kind::SetFile;
    raw.set = m_set;
    raw.info = f;
    raw.meta.camera = f.camera;
    raw.meta.head = f.head;
    raw.meta.camera_height_mm = f.camera_height_mm;
    raw.meta.timestamp_s = f.timestamp_s;
    raw.meta.placement = f.placement;
    raw.meta.purpose = f.purpose;
    raw.meta.set_index = i;
    m_processor->submit(std::move(raw));
    if (m_frame_list->currentRow() != i)
        m_frame_list->setCurrentCell(i, 0);
}

void MainWindow::setPlacement(const hm::Placement &placement)
{
    m_robot_panel->setPlacement(placement);
}

void MainWindow::placeRobot(const hm::Placement &placement)
{
    m_robot_panel->setPlacement(placement);
    if (!m_client->isConnected()) {
        showError(tr("Not connected to a robot: the placement is noted for the overlay and recording"));
        return;
    }
    if (!(m_client->hello().capabilities & hm::net::CapPlace)) {
        showError(tr("%1 is a real robot: put it down there by hand").arg(m_client->hello().robot_id));
        return;
    }
    m_client->placeRobot(placement);
}

void MainWindow::commandHead(const hm::HeadAngles &target)
{
    m_sync_head = false; // a target of the user's own wins over the reading at connection
    if (m_client->isConnected())
        m_client->commandHead(target);
}

void MainWindow::lookAt(hm::CameraId camera, const QPointF &pixel)
{
    const ProcessedFramePtr &r = m_latest[index(camera)];
    if (!m_client->isConnected()) {
        showError(tr("The Look tool turns a robot's head: connect to a robot first"));
        return;
    }
    if (!r || !r->frame || r->frame->bgr.empty())
        return;
    const FrameMeta &meta = r->frame->meta;
    const hm::CameraView v = frameView(m_config.get(), meta, r->frame->bgr.cols, r->frame->bgr.rows);
    const auto ray = v.rayInRobot({pixel.x(), pixel.y()});
    if (!ray) {
        showError(tr("That pixel lies outside the lens's valid region"));
        return;
    }
    const Eigen::Vector3d target = v.robotFromCamera().translation() + kLookDistanceMm * *ray;
    const hm::Intrinsics &in = v.model().intrinsics();
    auto aim = hm::aimCamera(hm::HeadGeometry::naoNominal(), v.model(), camera, target, {in.u0, in.v0}, meta.head);
    if (!aim) {
        showError(tr("The head cannot look there: %1").arg(qs(aim.message())));
        return;
    }
    m_robot_panel->setHeadTarget(*aim);
}

// ---- processing results ------------------------------------------------------------------------

void MainWindow::onProcessed(const ProcessedFramePtr &result)
{
    if (!result->frame)
        return;
    const FrameMeta &meta = result->frame->meta;
    // A frame of a set no longer open, or a live frame after a set was opened: not shown.
    if ((meta.set_index >= 0) != bool(m_set))
        return;
    const int i = index(meta.camera);
    ProcessedFramePtr shown = result;
    const ProcessedFramePtr &before = m_latest[i];
    const bool same_frame = before && before->frame && before->frame->meta.set_index == meta.set_index;
    if (!result->complete && before && (meta.set_index < 0 || same_frame)) {
        // The segmentation of a new frame (or a new table) comes first; until its analysis
        // follows, the last analysis stays drawn rather than the overlays flickering off.
        auto merged = std::make_shared<ProcessedFrame>(*result);
        merged->blobs = before->blobs;
        merged->landmarks = before->landmarks;
        merged->line_points = before->line_points;
        merged->junctions = before->junctions;
        merged->field = before->field;
        shown = merged;
    }
    m_latest[i] = shown;
    m_views[i]->setResult(shown);
    if (result->complete && result->landmarks) {
        // The editor counts the candidates of the camera the user looks at (the focused or
        // hovered view), else the top camera's.
        const bool focused = m_views[i]->hasFocus() || m_views[i]->underMouse();
        const bool other_focused = m_views[1 - i]->hasFocus() || m_views[1 - i]->underMouse();
        if (focused || (!other_focused && meta.camera == hm::CameraId::Top) || m_set)
            m_profile_editor->showLandmarks(*result->landmarks);
    }
    emit frameShown(meta.camera, result->complete);
}

// ---- tools --------------------------------------------------------------------------------------

void MainWindow::toolPress(hm::CameraId camera, const QPointF &pixel)
{
    const ProcessedFramePtr &r = m_latest[index(camera)];
    if (!r || !r->frame || r->frame->bgr.empty())
        return;
    const CameraFrame &f = *r->frame;
    const hm::ClassId cls = m_colour_panel->currentClass();
    const QString className = qs(m_table->lut().classes().at(cls).name);
    switch (m_colour_panel->tool()) {
    case ImageTool::Look:
        lookAt(camera, pixel);
        return;
    case ImageTool::Classify: {
        const auto c = colourAt(f, pixel);
        if (!c)
            return;
        m_table->push(std::make_unique<hm::AssignColoursCommand>(m_table->commandTarget(), std::vector<hm::Yuv>{*c}, cls,
                                                                 m_colour_panel->radiusLevels(), m_colour_panel->policy(),
                                                                 m_colour_panel->light()));
        return;
    }
    case ImageTool::Fill: {
        auto colours = regionColours(f, pixel, m_colour_panel->fillTolerance());
        if (colours.empty())
            return;
        m_table->push(std::make_unique<hm::AssignColoursCommand>(m_table->commandTarget(), std::move(colours), cls,
                                                                 m_colour_panel->radiusLevels(), m_colour_panel->policy(),
                                                                 m_colour_panel->light()));
        return;
    }
    case ImageTool::Brush:
    case ImageTool::Erase:
        m_stroke_active = true;
        m_stroke_camera = camera;
        m_last_stroke_px.reset();
        m_table->beginStroke(m_colour_panel->tool() == ImageTool::Brush ? tr("brush %1").arg(className) : tr("erase"));
        toolDrag(camera, pixel);
        return;
    }
}

void MainWindow::toolDrag(hm::CameraId camera, const QPointF &pixel)
{
    if (!m_stroke_active || camera != m_stroke_camera)
        return;
    const ProcessedFramePtr &r = m_latest[index(camera)];
    if (!r || !r->frame)
        return;
    const double radius = m_colour_panel->brushRadiusPx();
    // Dabs along the way from the last position, half a radius apart, so a fast stroke has no gaps.
    std::vector<QPointF> dabs;
    if (m_last_stroke_px) {
        const QPointF d = pixel - *m_last_stroke_px;
        const double len = std::hypot(d.x(), d.y());
        const int n = std::max(1, int(std::ceil(len / std::max(1.0, radius / 2))));
        for (int k = 1; k <= n; ++k)
            dabs.push_back(*m_last_stroke_px + d * (double(k) / n));
    } else {
        dabs.push_back(pixel);
    }
    m_last_stroke_px = pixel;
    std::vector<hm::Yuv> colours;
    for (const QPointF &p : dabs)
        for (const hm::Yuv &c : brushColours(*r->frame, p, radius))
            colours.push_back(c);
    if (colours.empty())
        return;
    if (m_colour_panel->tool() == ImageTool::Brush)
        m_table->push(std::make_unique<hm::AssignColoursCommand>(m_table->commandTarget(), std::move(colours),
                                                                 m_colour_panel->currentClass(),
                                                                 m_colour_panel->radiusLevels(), m_colour_panel->policy(),
                                                                 m_colour_panel->light()));
    else
        m_table->push(std::make_unique<hm::EraseColoursCommand>(m_table->commandTarget(), std::move(colours),
                                                                m_colour_panel->radiusLevels()));
}

void MainWindow::toolRelease(hm::CameraId camera, const QPointF &pixel)
{
    if (!m_stroke_active)
        return;
    toolDrag(camera, pixel);
    m_stroke_active = false;
    m_table->endStroke();
}

void MainWindow::autoSeed()
{
    std::vector<hm::SeedFrame> frames;
    for (const ProcessedFramePtr &r : m_latest)
        if (r && r->frame && !r->frame->bgr.empty())
            frames.push_back({r->frame->yuyv.empty() ? r->frame->bgr : r->frame->yuyv,
                              frameView(m_config.get(), r->frame->meta, r->frame->bgr.cols, r->frame->bgr.rows)});
    if (frames.empty()) {
        showError(tr("Auto-seed needs a frame in view: connect to a robot or open an image set"));
        return;
    }
    statusBar()->showMessage(tr("Seeding field and line from %1 frames…").arg(frames.size()));
    auto classes = m_table->lut().classes();
    hm::SeedOptions options;
    options.bits = m_table->lut().bits();
    auto outcome = std::make_shared<std::optional<hm::Result<hm::ColourLut>>>();
    QPointer<ColourTableDocument> doc = m_table.get();
    QThread *worker = QThread::create([frames, classes, options, outcome] {
        *outcome = hm::seedLut(classes, frames, options);
    });
    connect(worker, &QThread::finished, this, [this, worker, outcome, doc] {
        worker->deleteLater();
        if (!doc || doc != m_table.get())
            return; // another table was opened meanwhile
        const hm::Result<hm::ColourLut> &seeded = **outcome;
        if (!seeded) {
            showError(tr("Auto-seed found no field in the frames: %1").arg(qs(seeded.message())));
            return;
        }
        auto cmd = hm::MergeTablesCommand::create(m_table->commandTarget(), *seeded, hm::MergePolicy::OtherWins);
        if (!cmd) {
            showError(qs(cmd.message()));
            return;
        }
        m_table->push(std::move(*cmd));
        statusBar()->showMessage(tr("Seeded field and line; undo takes it back"), 5000);
    });
    worker->start();
}

CalibrationWizard *MainWindow::openCalibrationWizard()
{
    // One wizard at a time; it keeps its own connection to the robot while it captures.
    if (!m_wizard) {
        m_wizard = new CalibrationWizard(this);
        m_wizard->setAttribute(Qt::WA_DeleteOnClose, false);
        // While the wizard captures, the window's own streams pause: the robot's cameras serve
        // the sweep (the wizard shows its frames), and a simulator renders for one client.
        connect(m_wizard, &QWizard::currentIdChanged, this, [this](int id) {
            if (id == CalibrationWizard::RunPage && m_client->isConnected())
                for (hm::CameraId c : {hm::CameraId::Top, hm::CameraId::Bottom})
                    m_client->stopStream(c);
        });
        connect(m_wizard, &CalibrationWizard::runFinished, this, [this](bool) {
            if (m_client->state() != hm::net::RobotClient::State::Disconnected)
                for (hm::CameraId c : {hm::CameraId::Top, hm::CameraId::Bottom})
                    m_client->startStream(c, m_robot_panel->streamRateHz());
        });
    }
    if (m_set)
        m_wizard->setSavedSets(qs(m_set->dir));
    else if (m_client->state() != hm::net::RobotClient::State::Disconnected)
        m_wizard->setRobot(m_client->host(), m_client->port());
    m_wizard->setFieldPreset(m_robot_panel->fieldPreset());
    if (auto p = m_robot_panel->placement())
        m_wizard->setStation(*p);
    m_wizard->show();
    m_wizard->raise();
    return m_wizard;
}

// ---- the inspector ------------------------------------------------------------------------------

QString MainWindow::inspectorText() const
{
    return m_inspector_text;
}

void MainWindow::inspectPixel(hm::CameraId camera, const QPointF &pixel)
{
    const ProcessedFramePtr &r = m_latest[index(camera)];
    if (!r || !r->frame || r->frame->bgr.empty())
        return;
    const CameraFrame &f = *r->frame;
    const auto c = colourAt(f, pixel);
    if (!c)
        return;
    const hm::ClassId cls = m_table->lut().classify(*c);
    QString text = tr("%1 camera, pixel (%2, %3)\nY %4  U %5  V %6\nclass: %7")
                       .arg(cameraName(camera))
                       .arg(pixel.x(), 0, 'f', 1)
                       .arg(pixel.y(), 0, 'f', 1)
                       .arg(c->y)
                       .arg(c->u)
                       .arg(c->v)
                       .arg(qs(m_table->lut().classes().at(cls).name));
    const hm::CameraView v = frameView(m_config.get(), f.meta, f.bgr.cols, f.bgr.rows);
    const hm::GroundPoint g = v.pixelToGround({pixel.x(), pixel.y()});
    const QString through = m_config ? tr("through %1").arg(QFileInfo(m_config_path).fileName())
                                     : tr("nominal: no configuration open");
    if (g.onGround())
        text += tr("\nground: %1 m at bearing %2° (%3)")
                    .arg(g.distance_mm / 1000.0, 0, 'f', 3)
                    .arg(hm::radToDeg(g.bearing_rad), 0, 'f', 1)
                    .arg(through);
    else
        text += g.kind == hm::GroundPoint::Kind::AboveHorizon ? tr("\nground: above the horizon")
                                                              : tr("\nground: outside the lens's valid region");
    m_inspector_text = text;
    m_inspector->setText(text);
    statusBar()->showMessage(QString(text).replace('\n', "   "));
    m_slice->showColour(*c);
}

// ---- recording ----------------------------------------------------------------------------------

void MainWindow::startRecordingInteractive()
{
    const QString dir = askOpenPath(tr("Record into a new or empty folder"), {}, true);
    if (dir.isEmpty()) {
        m_record_action->setChecked(false);
        return;
    }
    if (!startRecording(dir, hm::Purpose(m_purpose->currentData().toInt())))
        m_record_action->setChecked(false);
}

hm::Status MainWindow::startRecording(const QString &dir, hm::Purpose purpose, bool overwrite)
{
    if (!m_client->isConnected()) {
        showError(tr("Recording takes frames from a robot: connect to one first"));
        return hm::makeError("not connected");
    }
    m_purpose->setCurrentIndex(m_purpose->findData(int(purpose)));
    hm::Status s = m_recorder->start(dir, m_robot_panel->fieldPreset(), m_client->hello().robot_id, purpose, overwrite);
    if (!s) {
        showError(tr("Recording did not start: %1").arg(qs(s.message())));
        return s;
    }
    m_record_action->setChecked(true);
    m_status_record->setText(tr("● recording into %1").arg(dir));
    return s;
}

hm::Result<int> MainWindow::stopRecording()
{
    if (!m_recorder->isRecording())
        return hm::makeError("not recording");
    auto n = m_recorder->stop();
    m_record_action->setChecked(false);
    m_status_record->clear();
    if (!n)
        showError(tr("The recording was not saved completely: %1").arg(qs(n.message())));
    return n;
}

// ---- errors, title, settings --------------------------------------------------------------------

void MainWindow::showError(const QString &message)
{
    m_last_error = message;
    m_error_banner->setText(message + tr("   (click to dismiss)"));
    m_error_banner->show();
    emit errorShown(message);
}

bool MainWindow::eventFilter(QObject *watched, QEvent *event)
{
    if (watched == m_error_banner && event->type() == QEvent::MouseButtonPress)
        clearError();
    return QMainWindow::eventFilter(watched, event);
}

void MainWindow::clearError()
{
    m_error_banner->hide();
}

void MainWindow::raiseDock(const QString &name)
{
    auto it = m_docks.find(name);
    if (it == m_docks.end())
        return;
    it->second->show();
    it->second->raise();
}

void MainWindow::setOverlays(const Overlays &overlays)
{
    m_overlays = overlays;
    const bool flags[] = {overlays.segmentation, overlays.blobs, overlays.landmarks, overlays.lines, overlays.field_model};
    for (int i = 0; i < 5; ++i) {
        if (!m_overlay_actions[i])
            continue;
        m_overlay_actions[i]->blockSignals(true);
        m_overlay_actions[i]->setChecked(flags[i]);
        m_overlay_actions[i]->blockSignals(false);
    }
    for (ImageView *v : m_views)
        v->setOverlays(overlays);
    m_processor->setOverlays(overlays);
}

void MainWindow::setCameraLayout(Layout layout)
{
    m_views[0]->setVisible(layout != Layout::BottomLarge);
    m_views[1]->setVisible(layout != Layout::TopLarge);
}

void MainWindow::updateTitle()
{
    QString source = tr("no robot");
    if (m_set)
        source = tr("image set %1").arg(QDir(qs(m_set->dir)).dirName());
    else if (m_client->state() != hm::net::RobotClient::State::Disconnected)
        source = tr("%1 at %2:%3")
                     .arg(m_client->hello().robot_id.isEmpty() ? tr("robot") : m_client->hello().robot_id,
                          m_client->host())
                     .arg(m_client->port());
    QString docs;
    if (m_table)
        docs = m_table->displayName();
    if (m_profiles)
        docs += ", " + (m_profiles->filePath().isEmpty() ? tr("standard profiles") : m_profiles->displayName());
    setWindowTitle(tr("hmanager — %1 — %2[*]").arg(source, docs));
    setWindowModified((m_table && m_table->isModified()) || (m_profiles && m_profiles->isModified()));
}

void MainWindow::writeSettings() const
{
    QSettings settings;
    settings.setValue("window/geometry", saveGeometry());
    settings.setValue("window/state", saveState());
}

void MainWindow::readSettings()
{
    QSettings settings;
    restoreGeometry(settings.value("window/geometry").toByteArray());
    restoreState(settings.value("window/state").toByteArray());
}

bool MainWindow::mayDiscard(const QString &title, bool modified, const QString &name)
{
    return !modified || m_ask(title, tr("Discard the unsaved changes to %1?").arg(name),
                              QMessageBox::Discard | QMessageBox::Cancel) == QMessageBox::Discard;
}

QString MainWindow::askOpenPath(const QString &title, const QString &filter, bool folder)
{
    return folder ? QFileDialog::getExistingDirectory(this, title) : QFileDialog::getOpenFileName(this, title, {}, filter);
}

QString MainWindow::askSavePath(const QString &title, const QString &filter, const QString &suggested)
{
    return QFileDialog::getSaveFileName(this, title, suggested, filter);
}

// ---- closing, autosave, recovery ----------------------------------------------------------------

bool MainWindow::maybeSave()
{
    if (m_table && m_table->isModified()) {
        const auto answer = m_ask(tr("Unsaved colour table"),
                                  tr("The colour table %1 has changes that are not saved. Save them?")
                                      .arg(m_table->displayName()),
                                  QMessageBox::Save | QMessageBox::Discard | QMessageBox::Cancel);
        if (answer == QMessageBox::Cancel)
            return false;
        if (answer == QMessageBox::Save && !saveColourTable(m_table->filePath()))
            return false;
    }
    if (m_profiles && m_profiles->isModified()) {
        const auto answer = m_ask(tr("Unsaved landmark profiles"),
                                  tr("The landmark profiles %1 have changes that are not saved. Save them?")
                                      .arg(m_profiles->displayName()),
                                  QMessageBox::Save | QMessageBox::Discard | QMessageBox::Cancel);
        if (answer == QMessageBox::Cancel)
            return false;
        if (answer == QMessageBox::Save && !saveProfiles(m_profiles->filePath()))
            return false;
    }
    return true;
}

void MainWindow::closeEvent(QCloseEvent *event)
{
    if (!maybeSave()) {
        event->ignore();
        return;
    }
    if (m_recorder->isRecording())
        (void)stopRecording();
    writeSettings();
    clearRecovery();
    event->accept();
}

int MainWindow::autosaveNow()
{
    QDir().mkpath(m_recovery_dir);
    QSettings index(m_recovery_dir + "/" + kRecoveryIndex, QSettings::IniFormat);
    int written = 0;
    auto keep = [&](bool modified, const QString &file, const QString &key, const QString &original,
                    const std::function<hm::Status(const QString &)> &save) {
        const QString path = m_recovery_dir + "/" + file;
        if (!modified) {
            QFile::remove(path);
            index.remove(key);
            return;
        }
        hm::Status s = save(path);
        if (!s) {
            showError(tr("The autosave could not write %1: %2").arg(path, qs(s.message())));
            return;
        }
        index.setValue(key + "/original", original);
        index.setValue(key + "/saved", QDateTime::currentDateTimeUtc().toString(Qt::ISODate));
        ++written;
    };
    if (m_table)
        keep(m_table->isModified(), kRecoveryTable, "table", m_table->filePath(),
             [this](const QString &p) { return m_table->saveCopy(p); });
    if (m_profiles)
        keep(m_profiles->isModified(), kRecoveryProfiles, "profiles", m_profiles->filePath(),
             [this](const QString &p) { return m_profiles->saveCopy(p); });
    index.sync();
    return written;
}

void MainWindow::clearRecovery()
{
    QFile::remove(m_recovery_dir + "/" + kRecoveryTable);
    QFile::remove(m_recovery_dir + "/" + kRecoveryProfiles);
    QFile::remove(m_recovery_dir + "/" + kRecoveryIndex);
}

bool MainWindow::offerRecovery()
{
    QSettings index(m_recovery_dir + "/" + kRecoveryIndex, QSettings::IniFormat);
    const bool table = QFile::exists(m_recovery_dir + "/" + kRecoveryTable) && index.contains("table/saved");
    const bool profiles = QFile::exists(m_recovery_dir + "/" + kRecoveryProfiles) && index.contains("profiles/saved");
    if (!table && !profiles)
        return false;
    QStringList what;
    if (table)
        what << tr("the colour table %1 (autosaved %2)")
                    .arg(index.value("table/original").toString().isEmpty() ? tr("untitled")
                                                                            : index.value("table/original").toString(),
                         index.value("table/saved").toString());
    if (profiles)
        what << tr("the landmark profiles %1 (autosaved %2)")
                    .arg(index.value("profiles/original").toString().isEmpty()
                             ? tr("standard")
                             : index.value("profiles/original").toString(),
                         index.value("profiles/saved").toString());
    const auto answer = m_ask(tr("Restore unsaved work"),
                              tr("hmanager did not close normally last time. Restore the unsaved edits of %1?")
                                  .arg(what.join(tr(" and "))),
                              QMessageBox::Yes | QMessageBox::No);
    if (answer != QMessageBox::Yes) {
        clearRecovery();
        return false;
    }
    if (table) {
        auto doc = ColourTableDocument::open(m_recovery_dir + "/" + kRecoveryTable);
        if (doc) {
            auto restored = std::make_unique<ColourTableDocument>((*doc)->lut(), index.value("table/original").toString());
            restored->markRecovered();
            setTableDocument(std::move(restored));
        } else {
            showError(tr("The recovery copy of the colour table did not open: %1").arg(qs(doc.message())));
        }
    }
    if (profiles) {
        auto doc = ProfilesDocument::open(m_recovery_dir + "/" + kRecoveryProfiles);
        if (doc) {
            auto restored =
                std::make_unique<ProfilesDocument>((*doc)->profiles(), index.value("profiles/original").toString());
            restored->undoStack()->resetClean();
            setProfilesDocument(std::move(restored));
        } else {
            showError(tr("The recovery copy of the landmark profiles did not open: %1").arg(qs(doc.message())));
        }
    }
    updateTitle();
    return true;
}

} // namespace hm::widgets
