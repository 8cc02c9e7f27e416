// The workbench window end to end: a freshly started hm-robot-sim streams both cameras into it,
// a saved set opens, clicks and brush strokes edit the colour table with undo restoring it bit for
// bit, closing with unsaved changes asks, the autosave's recovery copy is offered on the next
// start, a recorded set validates, and `hmanager --screenshot` saves the real window.

#include "hm/core/colour_classes.h"
#include "hm/core/imageset.h"
#include "hm/core/lut.h"
#include "hm/core/units.h"
#include "hm/net/robot_client.h"
#include "gui_test_util.h"

#include "hm/widgets/calibration_wizard.h"
#include "hm/widgets/colour_panel.h"
#include "hm/widgets/colour_table_document.h"
#include "hm/widgets/frame_processor.h"
#include "hm/widgets/frame_recorder.h"
#include "hm/widgets/image_view.h"
#include "hm/widgets/main_window.h"
#include "hm/widgets/profiles_document.h"
#include "hm/widgets/robot_panel.h"

#include <QDoubleSpinBox>
#include <QLineEdit>
#include <QSpinBox>
#include <QTableWidget>

#include <QApplication>
#include <QLabel>
#include <QMouseEvent>
#include <QProcess>
#include <QSettings>
#include <QTemporaryDir>
#include <QTest>
#include <QUndoStack>

#include <opencv2/imgproc.hpp>

#include <functional>
#include <memory>

using hm::CameraId;
using hm::widgets::ImageTool;
using hm::widgets::ColourTableDocument;
using hm::widgets::MainWindow;
using hmtest::waitUntil;

namespace {

// A set of two synthetic frames: carpet green with a white line and a yellow post, one per camera.
QString writeSet(const QString &dir)
{
    auto writer = hm::ImageSetWriter::create(dir.toStdString(), "spl2012", "synthetic-1");
    if (!writer)
        qFatal("set: %s", writer.message().c_str());
    for (CameraId c : {CameraId::Top, CameraId::Bottom}) {
        cv::Mat bgr(480, 640, CV_8UC3, cv::Scalar(40, 140, 50));
        cv::rectangle(bgr, {0, 300}, {639, 315}, cv::Scalar(235, 235, 235), cv::FILLED);
        cv::rectangle(bgr, {400, 100}, {420, 280}, cv::Scalar(20, 220, 230), cv::FILLED);
        hm::FrameInfo info;
        info.camera = c;
        info.head = {0.0, c == CameraId::Top ? 0.3 : 0.0};
        info.camera_height_mm = c == CameraId::Top ? 520.0 : 470.0;
        info.purpose = hm::Purpose::Colour;
        info.placement = hm::FramePlacement{{-3000, 0, 0}, hm::PlacementKind::Nominal};
        if (hm::Status s = writer->addFrame(info, bgr); !s)
            qFatal("frame: %s", s.message().c_str());
    }
    auto set = writer->finish();
    if (!set)
        qFatal("manifest: %s", set.message().c_str());
    return dir;
}

QPoint widgetPoint(const hm::widgets::ImageView *view, double u, double v)
{
    return view->imageToWidget(QPointF(u, v)).toPoint();
}

// QTest::mouseMove only moves the cursor in Qt 5; a drag needs move events with the button held.
void drag(QWidget *w, const QPoint &pos)
{
    QMouseEvent e(QEvent::MouseMove, pos, w->mapToGlobal(pos), Qt::NoButton, Qt::LeftButton, Qt::NoModifier);
    QApplication::sendEvent(w, &e);
}

} // namespace

class TestWorkbench : public QObject
{
    Q_OBJECT

private slots:
    void initTestCase();
    void cleanupTestCase();
    void init();
    void connectsToTheSimulatedRobotAndShowsBothCameras();
    void recordsASetThatValidates();
    void theLookToolTurnsTheHeadTowardsTheClickedPixel();
    void calibrateOpensTheWizardOnTheConnectedRobotAndItsPlacement();
    void aLostConnectionIsShownAndResumesWithoutLosingEdits();
    void opensASavedSetWithItsFrameList();
    void aClickClassifiesAndUndoRestoresTheTableBitForBit();
    void aBrushStrokeIsOneUndoStep();
    void anEditedProfileChangesTheRecognitionInView();
    void thePixelInspectorGivesColourClassAndGroundPoint();
    void closingWithUnsavedChangesAsks();
    void autosaveWritesARecoveryCopyThatTheNextStartOffers();
    void aTableThatDoesNotLoadShowsAnErrorAndKeepsTheCurrentOne();
    void theScreenshotOptionSavesTheRealWindow();

private:
    std::unique_ptr<MainWindow> makeWindow();
    MainWindow::Asker recordingAsker(QMessageBox::StandardButton answer);

    QTemporaryDir m_tmp;
    QProcess m_sim;
    quint16 m_port = 0;
    QString m_set;
    QStringList m_questions;
};

void TestWorkbench::initTestCase()
{
    QVERIFY(m_tmp.isValid());
    QSettings::setPath(QSettings::NativeFormat, QSettings::UserScope, m_tmp.filePath("settings"));
    QCoreApplication::setOrganizationName("hmanager-test");
    QCoreApplication::setApplicationName("hmanager-test");
    m_sim.setProgram(HM_ROBOT_SIM);
    m_sim.setArguments({"--random-truth", "7", "--port", "0"});
    m_sim.start();
    QVERIFY(m_sim.waitForStarted());
    QByteArray out;
    QVERIFY(waitUntil([&] {
        out += m_sim.readAllStandardOutput();
        const int at = out.indexOf("listening on 127.0.0.1:");
        if (at < 0 || out.indexOf('\n', at) < 0)
            return m_sim.state() == QProcess::NotRunning;
        m_port = quint16(out.mid(at + 23, out.indexOf('\n', at) - at - 23).trimmed().toUInt());
        return true;
    }));
    QVERIFY2(m_port != 0, out.constData());
    m_set = writeSet(m_tmp.filePath("set"));
}

void TestWorkbench::cleanupTestCase()
{
    m_sim.kill();
    m_sim.waitForFinished();
}

void TestWorkbench::init()
{
    m_questions.clear();
}

std::unique_ptr<MainWindow> TestWorkbench::makeWindow()
{
    MainWindow::Options options;
    options.recovery_dir = m_tmp.filePath("recovery");
    auto w = std::make_unique<MainWindow>(options);
    w->setAsker(recordingAsker(QMessageBox::Discard));
    w->resize(1500, 900);
    w->show();
    return w;
}

MainWindow::Asker TestWorkbench::recordingAsker(QMessageBox::StandardButton answer)
{
    return [this, answer](const QString &title, const QString &, QMessageBox::StandardButtons) {
        m_questions << title;
        return answer;
    };
}

void TestWorkbench::connectsToTheSimulatedRobotAndShowsBothCameras()
{
    auto w = makeWindow();
    w->connectToRobot("127.0.0.1", m_port);
    QVERIFY(waitUntil([&] {
        return w->latest(CameraId::Top) && w->latest(CameraId::Bottom) && w->latest(CameraId::Top)->complete &&
               w->latest(CameraId::Bottom)->complete;
    }));
    for (CameraId c : {CameraId::Top, CameraId::Bottom}) {
        const auto &r = w->latest(c);
        QVERIFY(r->frame->meta.camera == c);
        QCOMPARE(r->frame->bgr.cols, 640);
        QVERIFY(!r->frame->yuyv.empty()); // the robot's YUYV, classified as it came
        QVERIFY(!w->view(c)->image().isNull());
    }
    QCOMPARE(w->findChild<QLabel *>("robotId")->text(), QString("sim-7"));
    QVERIFY(w->findChild<QLabel *>("robotState")->text().contains("connected"));
    QCOMPARE(w->robotPanel()->recentRobots().value(0), QString("127.0.0.1:%1").arg(m_port));

    // The head follows the sliders: the frames then carry the new reading.
    w->robotPanel()->setHeadTarget({0.2, 0.1});
    QVERIFY(waitUntil([&] {
        const auto &r = w->latest(CameraId::Top);
        return r && std::abs(r->frame->meta.head.yaw_rad - 0.2) < 0.01 && std::abs(r->frame->meta.head.pitch_rad - 0.1) < 0.01;
    }));
}

void TestWorkbench::recordsASetThatValidates()
{
    auto w = makeWindow();
    w->setPlacement({-3000, 0, 0});
    w->connectToRobot("127.0.0.1", m_port);
    QVERIFY(waitUntil([&] { return w->client()->isConnected() && w->latest(CameraId::Bottom); }));
    const QString dir = m_tmp.filePath("recorded");
    QVERIFY(w->startRecording(dir, hm::Purpose::Colour).ok());
    int written = 0;
    connect(w->recorder(), &hm::widgets::FrameRecorder::frameWritten, this, [&](int n) { written = n; });
    QVERIFY(waitUntil([&] { return written >= 6; }));
    auto n = w->stopRecording();
    QVERIFY2(n.ok(), n.ok() ? "" : n.message().c_str());
    QVERIFY(*n >= 6);

    auto set = hm::ImageSet::read(dir.toStdString());
    QVERIFY2(set.ok(), set.ok() ? "" : set.message().c_str());
    QCOMPARE(QString::fromStdString(set->robot_id), QString("sim-7"));
    const hm::ImageSetSummary summary = hm::summarize(*set);
    QVERIFY(summary.problems.empty());
    QVERIFY(summary.per_camera_purpose.count("top") && summary.per_camera_purpose.count("bottom"));
    for (const hm::FrameInfo &f : set->frames) {
        QVERIFY(f.purpose == hm::Purpose::Colour);
        QVERIFY(f.format == hm::ImageFormat::Yuyv);
        QVERIFY(f.camera_height_mm > 400 && f.camera_height_mm < 600);
        QVERIFY(f.timestamp_s > 0);
        QVERIFY(f.placement && f.placement->placement.x_mm == -3000);
    }
    // What `hmanager-cli info` says of it: valid.
    QProcess info;
    info.start(HM_CLI, {"info", dir});
    QVERIFY(info.waitForFinished(60000));
    QCOMPARE(info.exitCode(), 0);
    QVERIFY(info.readAllStandardOutput().contains("valid: every frame loads"));
}

void TestWorkbench::theLookToolTurnsTheHeadTowardsTheClickedPixel()
{
    auto w = makeWindow();
    w->connectToRobot("127.0.0.1", m_port);
    // On connecting, the sliders take the head's reading; then they command it.
    QVERIFY(waitUntil([&] { return w->latest(CameraId::Top) && w->client()->lastHeadState(); }));
    QTest::qWait(100);
    w->robotPanel()->setHeadTarget({0.0, 0.2});
    QVERIFY(waitUntil([&] {
        const auto &r = w->latest(CameraId::Top);
        return r && std::abs(r->frame->meta.head.pitch_rad - 0.2) < 0.01 && std::abs(r->frame->meta.head.yaw_rad) < 0.01;
    }));
    w->colourPanel()->setTool(ImageTool::Look);
    auto *view = w->view(CameraId::Top);
    // A pixel a quarter of the width left of the centre and 60 rows above it: the head turns left
    // (positive yaw) by about atan(160 / fx) and up (negative pitch).
    QTest::mouseClick(view, Qt::LeftButton, Qt::NoModifier, widgetPoint(view, 159.5, 179.5));
    const hm::HeadAngles t = w->robotPanel()->headTarget();
    const double fx = hm::naoV6NominalIntrinsics().fx;
    QVERIFY2(std::abs(t.yaw_rad - std::atan(160.0 / fx)) < 0.03, qPrintable(QString::number(t.yaw_rad)));
    QVERIFY2(t.pitch_rad < 0.2 - 0.05 && t.pitch_rad > 0.2 - 0.15, qPrintable(QString::number(t.pitch_rad)));
    QVERIFY(waitUntil([&] {
        const auto &r = w->latest(CameraId::Top);
        return r && std::abs(r->frame->meta.head.yaw_rad - t.yaw_rad) < 0.01;
    }));
}

void TestWorkbench::calibrateOpensTheWizardOnTheConnectedRobotAndItsPlacement()
{
    auto w = makeWindow();
    w->setPlacement({-1200, 0, hm::degToRad(90)});
    w->connectToRobot("127.0.0.1", m_port);
    QVERIFY(waitUntil([&] { return w->client()->isConnected(); }));
    hm::widgets::CalibrationWizard *wizard = w->openCalibrationWizard();
    QVERIFY(wizard && wizard->isVisible());
    QCOMPARE(wizard->findChild<QLineEdit *>("wizardHost")->text(), QString("127.0.0.1"));
    QCOMPARE(wizard->findChild<QSpinBox *>("wizardPort")->value(), int(m_port));
    QCOMPARE(wizard->findChild<QDoubleSpinBox *>("stationX")->value(), -1200.0);
    QCOMPARE(wizard->findChild<QDoubleSpinBox *>("stationHeading")->value(), 90.0);
    QCOMPARE(w->openCalibrationWizard(), wizard); // one wizard at a time
    wizard->reject();
}

void TestWorkbench::aLostConnectionIsShownAndResumesWithoutLosingEdits()
{
    // A robot of this test's own, so that it can be stopped and started again on the same port.
    QProcess robot;
    robot.start(HM_ROBOT_SIM, {"--random-truth", "3", "--port", "0"});
    QVERIFY(robot.waitForStarted());
    QByteArray out;
    quint16 port = 0;
    QVERIFY(waitUntil([&] {
        out += robot.readAllStandardOutput();
        const int at = out.indexOf("listening on 127.0.0.1:");
        if (at >= 0 && out.indexOf('\n', at) > 0)
            port = quint16(out.mid(at + 23, out.indexOf('\n', at) - at - 23).trimmed().toUInt());
        return port != 0;
    }));
    auto w = makeWindow();
    w->connectToRobot("127.0.0.1", port);
    QVERIFY(waitUntil([&] { return w->latest(CameraId::Top) && w->latest(CameraId::Bottom) && w->client()->isConnected(); }));
    w->colourPanel()->setTool(ImageTool::Classify);
    w->toolPress(CameraId::Top, {320, 400});
    const hm::ColourLut edited = w->colourTable()->lut();

    robot.kill();
    robot.waitForFinished();
    QVERIFY(waitUntil([&] { return !w->client()->isConnected(); }));
    QVERIFY(waitUntil([&] { return w->findChild<QLabel *>("robotState")->text().contains("reconnecting"); }));

    QProcess again;
    again.start(HM_ROBOT_SIM, {"--random-truth", "3", "--port", QString::number(port)});
    QVERIFY(again.waitForStarted());
    const std::uint32_t seen = w->latest(CameraId::Bottom)->frame->meta.sequence;
    const double before = w->latest(CameraId::Bottom)->frame->meta.timestamp_s;
    QVERIFY(waitUntil([&] { return w->client()->isConnected(); }));
    // The streams come back by themselves, and the edit is still there.
    QVERIFY(waitUntil([&] {
        const auto &r = w->latest(CameraId::Bottom);
        return r && r->frame->meta.timestamp_s > before && r->frame->meta.sequence != seen;
    }));
    QVERIFY(w->colourTable()->lut() == edited);
    QVERIFY(w->colourTable()->isModified());
    again.kill();
    again.waitForFinished();
}

void TestWorkbench::opensASavedSetWithItsFrameList()
{
    auto w = makeWindow();
    QVERIFY(w->openImageSet(m_set).ok());
    QVERIFY(waitUntil([&] {
        return w->latest(CameraId::Top) && w->latest(CameraId::Bottom) && w->latest(CameraId::Top)->complete;
    }));
    auto *list = w->findChild<QTableWidget *>("frameList");
    QVERIFY(list);
    QCOMPARE(list->rowCount(), 2);
    QCOMPARE(list->item(0, 1)->text(), QString("top"));
    QCOMPARE(list->item(0, 2)->text(), QString("colour"));
    QVERIFY(list->item(0, 5)->text().contains("-3000"));
    QCOMPARE(w->latest(CameraId::Top)->frame->meta.set_index, 0);
    QCOMPARE(w->latest(CameraId::Bottom)->frame->meta.set_index, 1);
}

void TestWorkbench::aClickClassifiesAndUndoRestoresTheTableBitForBit()
{
    auto w = makeWindow();
    QVERIFY(w->openImageSet(m_set).ok());
    QVERIFY(waitUntil([&] { return w->latest(CameraId::Top) && w->latest(CameraId::Top)->complete; }));
    const hm::ColourLut before = w->colourTable()->lut();
    const hm::ClassId goal = *before.classes().find("goal");
    w->colourPanel()->setCurrentClass(goal);
    w->colourPanel()->setTool(ImageTool::Classify);
    auto *view = w->view(CameraId::Top);
    QTest::mouseClick(view, Qt::LeftButton, Qt::NoModifier, widgetPoint(view, 410, 200));
    const hm::Yuv post = hm::yuvFromBgr(20, 220, 230);
    QCOMPARE(w->colourTable()->lut().classify(post), goal);
    QVERIFY(w->colourTable()->isModified());
    QCOMPARE(w->colourTable()->undoStack()->count(), 1);

    // The segmentation preview follows the click: the post's pixels come back classified as goal.
    QVERIFY(waitUntil([&] {
        const auto &r = w->latest(CameraId::Top);
        return r && !r->classes.empty() && r->classes.at<std::uint8_t>(200, 410) == goal;
    }));

    w->colourTable()->undoStack()->undo();
    QVERIFY(w->colourTable()->lut() == before);
    QVERIFY(!w->colourTable()->isModified());
    w->colourTable()->undoStack()->redo();
    QCOMPARE(w->colourTable()->lut().classify(post), goal);
}

void TestWorkbench::aBrushStrokeIsOneUndoStep()
{
    auto w = makeWindow();
    QVERIFY(w->openImageSet(m_set).ok());
    QVERIFY(waitUntil([&] { return w->latest(CameraId::Bottom) && w->latest(CameraId::Bottom)->complete; }));
    const hm::ColourLut before = w->colourTable()->lut();
    const hm::ClassId line = *before.classes().find("line");
    w->colourPanel()->setCurrentClass(line);
    w->colourPanel()->setTool(ImageTool::Brush);
    auto *view = w->view(CameraId::Bottom);
    QTest::mousePress(view, Qt::LeftButton, Qt::NoModifier, widgetPoint(view, 50, 307));
    for (int u = 60; u <= 400; u += 20)
        drag(view, widgetPoint(view, u, 307));
    QTest::mouseRelease(view, Qt::LeftButton, Qt::NoModifier, widgetPoint(view, 400, 307));
    QCOMPARE(w->colourTable()->undoStack()->count(), 1);
    QCOMPARE(w->colourTable()->lut().classify(hm::yuvFromBgr(235, 235, 235)), line);
    w->colourTable()->undoStack()->undo();
    QVERIFY(w->colourTable()->lut() == before);
}

void TestWorkbench::anEditedProfileChangesTheRecognitionInView()
{
    auto w = makeWindow();
    w->setOverlays({true, false, true, false, false});
    QVERIFY(w->openImageSet(m_set).ok());
    QVERIFY(waitUntil([&] { return w->latest(CameraId::Top) && w->latest(CameraId::Top)->complete; }));
    w->colourPanel()->setCurrentClass(*w->colourTable()->lut().classes().find("goal"));
    w->colourPanel()->setTool(ImageTool::Classify);
    w->toolPress(CameraId::Top, {410, 200});
    // The post, now of the goal class, is a goal-post candidate in the top camera's frame.
    auto postCandidate = [&]() -> const hm::LandmarkCandidate * {
        const auto &r = w->latest(CameraId::Top);
        if (!r || !r->complete || !r->landmarks || r->lut_generation == 0)
            return nullptr;
        for (const hm::LandmarkCandidate &c : r->landmarks->candidates)
            if (c.profile == "goal-post" && c.min_u <= 410 && c.max_u >= 410)
                return &c;
        return nullptr;
    };
    QVERIFY(waitUntil([&] { return postCandidate() != nullptr; }));
    QVERIFY(!postCandidate()->value("area_px") || *postCandidate()->value("area_px") < 1e6);
    for (const hm::LandmarkCheck &f : postCandidate()->failed)
        QVERIFY(f.quantity != "area_px");

    // A goal post now needs a million pixels: the same post is rejected, and says by which limit.
    std::vector<hm::LandmarkProfile> edited = w->profilesDocument()->profiles().profiles();
    bool found = false;
    for (hm::LandmarkProfile &p : edited)
        if (p.name == "goal-post")
            for (hm::LandmarkLimit &l : p.limits)
                if (l.quantity == "area_px") {
                    l.min = 1e6;
                    found = true;
                }
    QVERIFY(found);
    QVERIFY(w->profilesDocument()->applyEdit("area_px min 1e6", edited).ok());
    QVERIFY(waitUntil([&] {
        const hm::LandmarkCandidate *c = postCandidate();
        if (!c || c->accepted)
            return false;
        for (const hm::LandmarkCheck &f : c->failed)
            if (f.quantity == "area_px")
                return true;
        return false;
    }));
    // Undo takes the edit back, and with it the rejection.
    w->profilesDocument()->undoStack()->undo();
    QVERIFY(waitUntil([&] {
        const hm::LandmarkCandidate *c = postCandidate();
        if (!c)
            return false;
        for (const hm::LandmarkCheck &f : c->failed)
            if (f.quantity == "area_px")
                return false;
        return true;
    }));
}

void TestWorkbench::thePixelInspectorGivesColourClassAndGroundPoint()
{
    auto w = makeWindow();
    QVERIFY(w->openImageSet(m_set).ok());
    QVERIFY(waitUntil([&] { return w->latest(CameraId::Top) && w->latest(CameraId::Top)->complete; }));
    w->inspectPixel(CameraId::Top, {320, 400});
    const QString text = w->inspectorText();
    const hm::Yuv carpet = hm::yuvFromBgr(40, 140, 50);
    QVERIFY2(text.contains(QString("Y %1  U %2  V %3").arg(carpet.y).arg(carpet.u).arg(carpet.v)), qPrintable(text));
    QVERIFY(text.contains("class: unknown"));
    QVERIFY2(text.contains("ground:") && text.contains(" m at bearing"), qPrintable(text));
    w->inspectPixel(CameraId::Top, {320, 5}); // the top row of a camera looking 17 degrees down is above the horizon
    QVERIFY2(w->inspectorText().contains("above the horizon"), qPrintable(w->inspectorText()));
}

void TestWorkbench::closingWithUnsavedChangesAsks()
{
    auto w = makeWindow();
    QVERIFY(w->openImageSet(m_set).ok());
    QVERIFY(waitUntil([&] { return w->latest(CameraId::Top) && w->latest(CameraId::Top)->complete; }));
    QVERIFY(w->close()); // nothing edited: no question
    QVERIFY(m_questions.isEmpty());

    w = makeWindow();
    QVERIFY(w->openImageSet(m_set).ok());
    QVERIFY(waitUntil([&] { return w->latest(CameraId::Top) && w->latest(CameraId::Top)->complete; }));
    w->toolPress(CameraId::Top, {410, 200});
    QVERIFY(w->colourTable()->isModified());
    w->setAsker(recordingAsker(QMessageBox::Cancel));
    QVERIFY(!w->close()); // cancelled: the window and the edit stay
    QCOMPARE(m_questions.size(), 1);
    QVERIFY(w->isVisible());
    QVERIFY(w->colourTable()->isModified());
    w->setAsker(recordingAsker(QMessageBox::Discard));
    QVERIFY(w->close());
    QCOMPARE(m_questions.size(), 2);
}

void TestWorkbench::autosaveWritesARecoveryCopyThatTheNextStartOffers()
{
    hm::ColourLut edited = hm::ColourLut::create(*hm::ColourClasses::standard()).value();
    {
        auto w = makeWindow();
        QVERIFY(w->openImageSet(m_set).ok());
        QVERIFY(waitUntil([&] { return w->latest(CameraId::Top) && w->latest(CameraId::Top)->complete; }));
        w->toolPress(CameraId::Top, {410, 200});
        edited = w->colourTable()->lut();
        QCOMPARE(w->autosaveNow(), 1);
        QVERIFY(QFile::exists(w->recoveryDir() + "/colour-table.hmlut"));
        // A crash: the window goes without closing, the recovery copy stays.
        w->setAttribute(Qt::WA_DeleteOnClose, false);
    }
    auto w = makeWindow();
    w->setAsker(recordingAsker(QMessageBox::Yes));
    QVERIFY(w->offerRecovery());
    QCOMPARE(m_questions, QStringList{"Restore unsaved work"});
    QVERIFY(w->colourTable()->lut() == edited);
    QVERIFY(w->colourTable()->isModified()); // still to be saved
    QVERIFY(w->close());                      // Discard: a clean close removes the recovery copy
    auto again = makeWindow();
    QVERIFY(!again->offerRecovery());
}

void TestWorkbench::aTableThatDoesNotLoadShowsAnErrorAndKeepsTheCurrentOne()
{
    auto w = makeWindow();
    const QString bad = m_tmp.filePath("broken.hmlut");
    QFile f(bad);
    QVERIFY(f.open(QIODevice::WriteOnly));
    f.write("HMLUT but not really");
    f.close();
    ColourTableDocument *before = w->colourTable();
    QVERIFY(!w->openColourTable(bad).ok());
    QCOMPARE(w->colourTable(), before);
    QVERIFY(w->lastError().contains("broken.hmlut"));
    QVERIFY(w->findChild<QLabel *>("errorBanner")->isVisible());
}

void TestWorkbench::theScreenshotOptionSavesTheRealWindow()
{
    for (const QStringList &source : {QStringList{"--open", m_set}, QStringList{"--robot", QString("127.0.0.1:%1").arg(m_port)}}) {
        const QString png = m_tmp.filePath("shot.png");
        QFile::remove(png);
        QProcess gui;
        gui.start(HM_GUI, source + QStringList{"--screenshot", png, "--overlays", "segmentation,lines", "--size", "1200x800"});
        QVERIFY(gui.waitForFinished(120000));
        QVERIFY2(gui.exitCode() == 0, gui.readAllStandardError().constData());
        QImage shot(png);
        QVERIFY(!shot.isNull());
        QVERIFY(shot.width() >= 1200);
    }
}

QTEST_MAIN(TestWorkbench)
#include "test_workbench.moc"
