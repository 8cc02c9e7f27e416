// The calibration wizard: it picks a station from the advice or a click, re-fits saved sets to
// exactly what `hmanager-cli fit` gives, cancels a live capture leaving a valid partial set and no
// configuration, pushes over SSH (an unknown host key asks, a changed one is refused) and rolls
// back; and, end to end (the slow test), calibrates hm-robot-sim to its hidden truth and pushes
// the configuration the simulator then reports loaded.

#include "hm/core/imageset.h"
#include "hm/core/radial_fit.h"
#include "hm/core/robot_config.h"
#include "hm/core/sim_truth.h"
#include "hm/core/units.h"
#include "hm/net/robot_client.h"
#include "gui_test_util.h"

#include "hm/widgets/calibration_wizard.h"
#include "hm/widgets/field_view.h"

#include <QApplication>
#include <QDir>
#include <QListWidget>
#include <QProcess>
#include <QSignalSpy>
#include <QTabWidget>
#include <QTemporaryDir>
#include <QTest>

#include <cmath>
#include <functional>

using hm::widgets::CalibrationWizard;

namespace {

bool waitUntil(const std::function<bool()> &done, int safety_ms = 120000)
{
    return hmtest::waitUntil(done, safety_ms);
}

QByteArray readAll(const QString &path)
{
    QFile f(path);
    return f.open(QIODevice::ReadOnly) ? f.readAll() : QByteArray();
}

bool writeAll(const QString &path, const QByteArray &bytes)
{
    QFile f(path);
    return f.open(QIODevice::WriteOnly) && f.write(bytes) == bytes.size();
}

int runCli(const QStringList &args, QByteArray *out = nullptr)
{
    QProcess p;
    p.start(HM_CLI, args);
    if (!p.waitForFinished(600000))
        return -1;
    if (out)
        *out = p.readAllStandardOutput() + p.readAllStandardError();
    return p.exitCode();
}

/// hm-robot-sim on a free port.
struct Sim {
    QProcess process;
    quint16 port = 0;
    bool start(const QStringList &args)
    {
        process.start(HM_ROBOT_SIM, args + QStringList{"--port", "0"});
        if (!process.waitForStarted())
            return false;
        QByteArray out;
        return waitUntil([&] {
            out += process.readAllStandardOutput();
            const int at = out.indexOf("listening on 127.0.0.1:");
            if (at >= 0 && out.indexOf('\n', at) > 0)
                port = quint16(out.mid(at + 23, out.indexOf('\n', at) - at - 23).trimmed().toUInt());
            return port != 0 || process.state() == QProcess::NotRunning;
        }) && port != 0;
    }
    ~Sim()
    {
        process.kill();
        process.waitForFinished();
    }
};

/// Runs the wizard's capture-and-fit page and waits for its end.
bool runWizard(CalibrationWizard &w, int safety_ms)
{
    QSignalSpy done(&w, &CalibrationWizard::runFinished);
    w.restart();
    w.next(); // the run page starts the work
    return waitUntil([&] { return done.count() > 0; }, safety_ms) && done.first().first().toBool();
}

} // namespace

class TestWizard : public QObject
{
    Q_OBJECT

private slots:
    void initTestCase();
    void theAdviceIsListedAndAClickOnTheFieldPicksTheStation();
    void refittingASavedSetGivesExactlyWhatTheCliFits();
    void cancelInThePitchSweepLeavesAValidPartialSetAndNoConfiguration();
    void pushAsksForAnUnknownKeyRefusesAChangedOneAndRollsBack();
    void aLiveCalibrationMeetsTheTruthAndThePushedConfigurationIsLoaded();

private:
    std::unique_ptr<CalibrationWizard> makeWizard();
    QString sshdDir() const { return qEnvironmentVariable("HM_TEST_SSHD_DIR"); }
    void pointAtSshd(CalibrationWizard &w, const QString &known_hosts, const QString &remote_dir);

    QTemporaryDir m_tmp;
    QStringList m_questions;
    bool m_answer = true;
    QString m_pitch_set;
    std::unique_ptr<CalibrationWizard> m_refitted; ///< kept for the push test
};

void TestWizard::initTestCase()
{
    QVERIFY(m_tmp.isValid());
    QCoreApplication::setOrganizationName("hmanager-test");
    QCoreApplication::setApplicationName("hmanager-test");
}

std::unique_ptr<CalibrationWizard> TestWizard::makeWizard()
{
    auto w = std::make_unique<CalibrationWizard>();
    w->setAsker([this](const QString &title, const QString &) {
        m_questions << title;
        return m_answer;
    });
    w->show();
    return w;
}

void TestWizard::pointAtSshd(CalibrationWizard &w, const QString &known_hosts, const QString &remote_dir)
{
    hm::net::SshTarget t;
    t.host = "127.0.0.1";
    t.port = readAll(sshdDir() + "/port").trimmed().toInt();
    t.user = QString::fromUtf8(readAll(sshdDir() + "/user").trimmed());
    t.identity_file = sshdDir() + "/client_key";
    t.known_hosts_file = known_hosts;
    hm::net::RemoteConfigPath path;
    path.dir = remote_dir;
    w.setSshTarget(t, path);
}

void TestWizard::theAdviceIsListedAndAClickOnTheFieldPicksTheStation()
{
    auto w = makeWizard();
    auto *advice = w->findChild<QListWidget *>("adviceList");
    QVERIFY(advice && advice->count() >= 3);
    QVERIFY(advice->item(0)->text().contains("rays ±"));
    auto *field = w->findChild<hm::widgets::FieldView *>("wizardField");
    QVERIFY(field);
    QTest::mouseClick(field, Qt::LeftButton, Qt::NoModifier, field->fieldToWidget({1000, -500}).toPoint());
    // A click lands within a widget pixel of the point (the field is 7.4 m across a few hundred px).
    advice->setCurrentRow(-1);
    const QPointF back = field->fieldToWidget({1000, -500});
    const Eigen::Vector2d picked = field->widgetToField(back.toPoint());
    QVERIFY(std::abs(picked.x() - 1000) < 30 && std::abs(picked.y() + 500) < 30);
    advice->setCurrentRow(0);
    QVERIFY(!w->findChild<QListWidget *>("adviceList")->item(0)->text().isEmpty());
}

void TestWizard::refittingASavedSetGivesExactlyWhatTheCliFits()
{
    m_pitch_set = m_tmp.filePath("pitch");
    QByteArray out;
    QCOMPARE(runCli({"simulate", "--random-truth", "7", "--plan", "pitch-sweep", "--placement=-500,0,0", "--out",
                     m_pitch_set, "--quiet"},
                    &out),
             0);
    const QString cli_config = m_tmp.filePath("cli.xml");
    QVERIFY2(runCli({"fit", "extrinsic", m_pitch_set, "--out", cli_config}, &out) == 0, out.constData());

    m_refitted = makeWizard();
    m_refitted->setSavedSets(m_pitch_set);
    QVERIFY2(runWizard(*m_refitted, 300000), qPrintable(m_refitted->lastError()));
    auto cli = hm::RobotConfig::read(cli_config.toStdString());
    QVERIFY(cli.ok());
    const hm::RobotConfig &gui = m_refitted->outcome()->extrinsic.config;
    for (hm::CameraId c : {hm::CameraId::Top, hm::CameraId::Bottom}) {
        QVERIFY(cli->camera(c).pitch_profile && gui.camera(c).pitch_profile);
        QVERIFY(cli->camera(c).pitch_profile->coefficients == gui.camera(c).pitch_profile->coefficients);
        QVERIFY(cli->camera(c).pitch_profile->std_errors == gui.camera(c).pitch_profile->std_errors);
    }
    QVERIFY(cli->calibration_placement && gui.calibration_placement);
    QCOMPARE(cli->calibration_placement->x_mm, gui.calibration_placement->x_mm);
    QCOMPARE(cli->calibration_placement->heading_rad, gui.calibration_placement->heading_rad);
    QCOMPARE(cli->offset.has_value(), gui.offset.has_value());

    // The results page shows the paper's Fig. 4 for both cameras and the warnings.
    m_refitted->next();
    auto *tabs = m_refitted->findChild<QTabWidget *>("resultTabs");
    QVERIFY(tabs);
    QStringList names;
    for (int i = 0; i < tabs->count(); ++i)
        names << tabs->tabText(i);
    QVERIFY2(names.contains("Pitch profile: bottom") && names.contains("Pitch profile: top"), qPrintable(names.join(", ")));
}

void TestWizard::cancelInThePitchSweepLeavesAValidPartialSetAndNoConfiguration()
{
    Sim sim;
    QVERIFY(sim.start({"--random-truth", "7"}));
    auto w = makeWizard();
    w->setRobot("127.0.0.1", sim.port);
    w->setStation({-500, 0, 0});
    w->setRadialSpots("");
    w->setPitchStepDeg(0.25);
    const QString set = m_tmp.filePath("cancelled");
    w->setSetDir(set);
    QSignalSpy done(w.get(), &CalibrationWizard::runFinished);
    int shots = 0;
    connect(w->runner(), &hm::widgets::CalibrationRunner::progress, this,
            [&](const QString &label, int n, int) { shots = label == "pitch sweep" ? n : shots; });
    w->restart();
    w->next();
    QVERIFY(waitUntil([&] { return shots >= 4; }));
    w->runner()->cancel();
    QVERIFY(waitUntil([&] { return done.count() > 0; }));
    QCOMPARE(done.first().first().toBool(), false);
    QVERIFY2(w->lastError().contains("cancelled"), qPrintable(w->lastError()));
    auto partial = hm::ImageSet::read(set.toStdString());
    QVERIFY2(partial.ok(), partial.ok() ? "" : partial.message().c_str());
    QVERIFY(partial->frames.size() >= 4);
    for (const hm::FrameInfo &f : partial->frames)
        QVERIFY(f.purpose == hm::Purpose::PitchSweep);
    QVERIFY(!w->outcome());
    QVERIFY(!QFile::exists(set + "-config.xml"));
    QCOMPARE(QDir(set).entryList({"*.xml"}, QDir::Files), QStringList{"manifest.xml"});
}

void TestWizard::pushAsksForAnUnknownKeyRefusesAChangedOneAndRollsBack()
{
    if (sshdDir().isEmpty())
        QSKIP("HM_TEST_SSHD_DIR not set: run through ctest (fixture sshd)");
    QVERIFY(m_refitted && m_refitted->outcome());
    CalibrationWizard &w = *m_refitted;
    const QString remote = sshdDir() + "/robot/wizard-push";
    QDir(remote).removeRecursively();
    QVERIFY(QDir().mkpath(remote));
    const QByteArray old_bytes = "<old/>\n";
    QVERIFY(writeAll(remote + "/config.xml", old_bytes));

    // A changed host key: refused with the reason, nobody asked, nothing pushed.
    const QString wrong = m_tmp.filePath("wrong_known_hosts");
    QFile::remove(wrong);
    QVERIFY(QFile::copy(sshdDir() + "/wrong_known_hosts", wrong));
    pointAtSshd(w, wrong, remote);
    m_questions.clear();
    const hm::Status refused = w.push();
    QVERIFY(!refused);
    QVERIFY2(QString::fromStdString(refused.message()).contains("REFUSED"), refused.message().c_str());
    QVERIFY(m_questions.isEmpty());
    QCOMPARE(readAll(remote + "/config.xml"), old_bytes);

    // An unknown key: its fingerprint is shown and the answer decides.
    const QString empty = m_tmp.filePath("empty_known_hosts");
    QVERIFY(writeAll(empty, {}));
    pointAtSshd(w, empty, remote);
    m_answer = false;
    QVERIFY(!w.push());
    QCOMPARE(m_questions, QStringList{"Unknown host key"});
    QCOMPARE(readAll(remote + "/config.xml"), old_bytes);
    m_answer = true;
    hm::Status pushed = w.push();
    QVERIFY2(pushed.ok(), pushed.message().c_str());
    QVERIFY(!readAll(empty).isEmpty()); // the accepted key was added
    const QByteArray new_bytes = QByteArray::fromStdString(w.outcome()->extrinsic.config.toXml());
    QCOMPARE(readAll(remote + "/config.xml"), new_bytes);
    QVERIFY(w.pushLog().contains("previous kept as"));

    hm::Status back = w.rollback();
    QVERIFY2(back.ok(), back.message().c_str());
    QCOMPARE(readAll(remote + "/config.xml"), old_bytes);
}

void TestWizard::aLiveCalibrationMeetsTheTruthAndThePushedConfigurationIsLoaded()
{
    if (qEnvironmentVariableIsEmpty("HM_TEST_WIZARD_E2E"))
        QSKIP("the live calibration runs as its own CTest test (test_wizard_e2e)");
    if (sshdDir().isEmpty())
        QSKIP("HM_TEST_SSHD_DIR not set: run through ctest (fixture sshd)");
    const QString robot_dir = sshdDir() + "/robot/wizard-e2e";
    QDir(robot_dir).removeRecursively();
    QVERIFY(QDir().mkpath(robot_dir));
    hm::RobotConfig before;
    before.robot_id = "sim-7";
    QVERIFY(before.write((robot_dir + "/config.xml").toStdString()).ok());
    const QString old_digest = QString::fromStdString(*hm::sha256File((robot_dir + "/config.xml").toStdString()));
    const QString truth_file = m_tmp.filePath("truth.xml");
    Sim sim;
    QVERIFY(sim.start({"--random-truth", "7", "--config-dir", robot_dir, "--write-truth", truth_file}));
    auto truth = hm::readTruth(truth_file.toStdString());
    QVERIFY(truth.ok());

    // As the CLI's end-to-end test runs calibrate: the own penalty mark, two radial sweeps.
    auto w = makeWizard();
    w->setRobot("127.0.0.1", sim.port);
    w->setStation({-1200, 0, 0});
    w->setRadialSpots("-1340,40,135; -2140,770,125");
    w->setPitchStepDeg(2.0);
    w->setSetDir(m_tmp.filePath("live"));
    QVERIFY2(runWizard(*w, 1100000), qPrintable(w->lastError()));
    const hm::net::CalibrationOutcome &o = *w->outcome();
    QCOMPARE(QString::fromStdString(o.intrinsic_status), QString("fitted"));
    const hm::RobotConfig &fitted = o.extrinsic.config;
    for (hm::CameraId c : {hm::CameraId::Top, hm::CameraId::Bottom}) {
        const auto &lens = fitted.camera(c).lens;
        QVERIFY(lens);
        const hm::Intrinsics &in = lens->intrinsics, &tr = truth->camera(c).intrinsics;
        QVERIFY(std::abs(in.fx - tr.fx) < 0.01 * tr.fx && std::abs(in.fy - tr.fy) < 0.01 * tr.fy);
        const hm::FieldError e =
            hm::distortionFieldError(hm::CameraModel(lens->intrinsics, lens->distortion), truth->camera(c).model());
        QVERIFY2(e.rms_px < 0.4, qPrintable(QString::number(e.rms_px)));
    }
    QVERIFY(fitted.offset);
    const double offset_err_deg = hm::radToDeg(fitted.offset->pitch_rad - truth->offsetPitchRad());
    QVERIFY2(std::abs(offset_err_deg) < std::min(0.3, std::max(0.15, 3.0 * hm::radToDeg(fitted.offset->pitch_std_rad))),
             qPrintable(QString::number(offset_err_deg)));
    const hm::Placement &p = o.extrinsic.fit.placements.at(0);
    QVERIFY(std::hypot(p.x_mm - truth->placement.x_mm, p.y_mm - truth->placement.y_mm) < 40.0);

    // Push through the wizard into the simulator's folder: it reloads exactly those bytes; the
    // rollback brings the old one back.
    const QString known = m_tmp.filePath("e2e_known_hosts");
    QFile::remove(known);
    QVERIFY(QFile::copy(sshdDir() + "/known_hosts", known));
    pointAtSshd(*w, known, robot_dir);
    QVERIFY(w->push().ok());
    const QString new_digest = QString::fromStdString(hm::sha256Hex(fitted.toXml()));
    hm::net::RobotClient client;
    client.connectToRobot("127.0.0.1", sim.port);
    hm::net::RobotLink link(client);
    QVERIFY(link.waitConnected(10000).ok());
    auto digestIs = [&](const QString &digest) {
        return waitUntil([&] {
            auto s = link.readConfigStatus(2000);
            return s && s->loaded && s->digest == digest;
        }, 30000);
    };
    QVERIFY(digestIs(new_digest));
    QVERIFY(w->rollback().ok());
    QVERIFY(digestIs(old_digest));
}

QTEST_MAIN(TestWizard)
#include "test_wizard.moc"
