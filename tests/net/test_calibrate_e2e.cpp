// End to end (issue 6): hm-robot-sim with a random truth and a configuration folder served by the
// test sshd; `hmanager-cli calibrate` over the real robot client; `hmanager-cli push` of the
// result over SSH; the simulator reloads it (its status digest is the pushed file's sha256); the
// fitted values match the hidden truth.
//
// The robot stands on its own penalty mark for the pitch sweep and the offset, where no L corner is
// in reach; for the radial sweeps calibrate puts it down (over the link, the simulator has the
// place capability) twice: 1.5 m in front of the own goal area's left corner, facing it (the spot
// calibrate itself suggests for the other corner; the left one is taken because this truth's
// distractor robot stands in front of the right one), then near the field corner beside the own
// goal, facing it (-2140, 770, 125 deg). One image set holds both sweeps, each frame with the
// placement it was taken from. Nothing of the truth reaches calibrate: the lens is fitted from the
// live radial sweeps, then the extrinsic fit uses it.
//
// Tolerances and why: the simulated robot runs in real time (its servo settles on a clock, its
// encoder noise is drawn per status, its renders fill a cache in the background), so no two runs
// see the same frames. Lens fits from rendered sweeps reach 0.04-0.3 px distortion-field RMS
// (docs/intrinsic.md; the target is 0.3 px, pinned on fixed sets by the core tests); here
// repeated runs with one sweep gave 0.06-0.34 px, so the test allows 0.4 px. With the second sweep
// two runs gave 0.035-0.074 px (a first one, before misplaced landmarks were rejected, 0.32 px on
// the bottom camera: the second spot's sweep sees a T junction cut by the image corner). The pinhole came out 0.2-5 px off the truth here
// over runs (fy the worst: the sweep's vertical extent trades it against the servo's pitch
// error), so the test allows 1 % on fx, fy and 3 px on u0, v0; the reported
// standard errors follow (fy 5 px off at 4.0 px reported; at most 2.1 of them in three runs), and the
// test asks for each within 4 of them. With the lens
// known the core tests reach 1-9 mm placement and 0.05-0.08° offset (docs/extrinsic.md) from a 1°
// sweep; this test sweeps at 2° (half the frames, to stay within its time budget) and takes real
// protocol frames with the simulator's encoder noise, so it allows placement 40 mm, offset pitch
// 0.15° or three of its reported standard errors (at most 0.3°), heading 1° and camera height
// offset 10 mm. With the nominal lens the offset absorbs the
// principal point error (up to 0.8°) and a 0.15° bound would not hold.
#include "net_test_util.h"

#include "hm/core/imageset.h"
#include "hm/core/radial_fit.h"
#include "hm/core/radial_sweep.h"
#include "hm/core/robot_config.h"
#include "hm/core/sim_truth.h"
#include "hm/core/units.h"
#include "hm/net/robot_client.h"

#include <QDir>
#include <QFile>
#include <QJsonArray>
#include <QJsonDocument>
#include <QJsonObject>
#include <QProcess>
#include <QRegularExpression>
#include <QTemporaryDir>

#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>

using namespace hm;

namespace {

QString fixtureDir()
{
    const char *d = std::getenv("HM_TEST_SSHD_DIR");
    return d ? QString::fromLocal8Bit(d) : QString();
}

QByteArray readAll(const QString &path)
{
    QFile f(path);
    return f.open(QIODevice::ReadOnly) ? f.readAll() : QByteArray();
}

struct CliRun {
    int exit_code = -1;
    QByteArray out;
    QByteArray err;
};

CliRun runCli(const QStringList &args, int timeout_ms)
{
    QProcess p;
    p.start(HM_CLI, args);
    CliRun r;
    if (!p.waitForFinished(timeout_ms)) {
        p.kill();
        p.waitForFinished();
        r.err = "timed out after " + QByteArray::number(timeout_ms) + " ms\n";
    } else {
        r.exit_code = p.exitStatus() == QProcess::NormalExit ? p.exitCode() : -1;
    }
    r.out += p.readAllStandardOutput();
    r.err += p.readAllStandardError();
    return r;
}

struct SimProcess {
    QProcess process;
    quint16 port = 0;
    QString out;

    bool start(const QStringList &args)
    {
        hmtest::app();
        process.setProgram(HM_ROBOT_SIM);
        process.setArguments(args);
        process.setProcessChannelMode(QProcess::SeparateChannels);
        process.start();
        if (!process.waitForStarted())
            return false;
        const QRegularExpression re("listening on 127\\.0\\.0\\.1:(\\d+)");
        return hmtest::waitFor([&] {
                   out += QString::fromUtf8(process.readAllStandardOutput());
                   const auto m = re.match(out);
                   if (m.hasMatch())
                       port = quint16(m.captured(1).toUInt());
                   return port != 0 || process.state() == QProcess::NotRunning;
               }) &&
               port != 0;
    }
    ~SimProcess()
    {
        process.kill();
        process.waitForFinished();
    }
};

} // namespace

TEST(CalibrateEndToEnd, CalibratesPushesAndTheSimulatorReloadsAConfigMatchingTheTruth)
{
    const QString sshd = fixtureDir();
    if (sshd.isEmpty())
        GTEST_SKIP() << "HM_TEST_SSHD_DIR not set: run through ctest (fixture sshd)";
    ASSERT_TRUE(QFile::exists(sshd + "/port")) << "the sshd fixture did not start";
    QTemporaryDir work;
    ASSERT_TRUE(work.isValid());
    // The robot's configuration folder is a folder the test sshd serves.
    const QString robot_dir = sshd + "/robot/calibrate-e2e";
    QDir(robot_dir).removeRecursively();
    ASSERT_TRUE(QDir().mkpath(robot_dir));

    SimProcess sim;
    const QString truth_file = work.filePath("truth.xml");
    ASSERT_TRUE(sim.start({"--random-truth", "7", "--port", "0", "--config-dir", robot_dir,
                           "--write-truth", truth_file}))
        << sim.out.toStdString() << sim.process.readAllStandardError().toStdString();
    auto truth = readTruth(truth_file.toStdString());
    ASSERT_TRUE(truth.ok()) << truth.message();
    const SimTruth &t = *truth;

    // 1. calibrate over the robot protocol.
    const QString config_file = work.filePath("config.xml");
    const QString set_dir = work.filePath("set");
    const CliRun cal = runCli({"calibrate", "--robot", QStringLiteral("127.0.0.1:%1").arg(sim.port),
                            "--placement", "own-penalty-mark", "--radial-placement=-1340,40,135",
                            "--radial-placement=-2140,770,125",
                            "--out", config_file, "--save-set", set_dir, "--pitch-step", "2",
                            "--json", "--quiet"},
                           900000);
    ASSERT_EQ(cal.exit_code, 0) << cal.err.toStdString() << cal.out.toStdString();
    const QJsonObject r = QJsonDocument::fromJson(cal.out).object();
    ASSERT_FALSE(r.isEmpty()) << cal.out.toStdString();
    EXPECT_EQ(r["image_set"].toString(), set_dir);
    EXPECT_TRUE(QFile::exists(set_dir + "/manifest.xml"));
    const QJsonObject frames = r["frames"].toObject();
    EXPECT_GT(frames["pitch_sweep"].toInt(), 40);
    EXPECT_GE(frames["offset"].toInt(), 16); // 8 settled readings per camera at least
    EXPECT_GT(frames["radial_sweep"].toInt(), 600); // two sweeps, about 360 frames each
    EXPECT_EQ(r["intrinsic"].toObject()["status"].toString(), "fitted") << cal.out.toStdString();
    const QJsonArray radial_placements = r["radial_placements"].toArray();
    ASSERT_EQ(radial_placements.size(), 2) << cal.out.toStdString();
    EXPECT_EQ(radial_placements[0].toObject()["heading_deg"].toDouble(), 135.0);
    EXPECT_EQ(radial_placements[1].toObject()["x_mm"].toDouble(), -2140.0);
    // The set holds both sweeps, each frame with the placement it was taken from.
    auto saved = ImageSet::read(set_dir.toStdString());
    ASSERT_TRUE(saved.ok()) << saved.message();
    for (CameraId c : {CameraId::Top, CameraId::Bottom}) {
        auto spots = radialSweeps(*saved, c);
        ASSERT_TRUE(spots.ok()) << spots.message();
        ASSERT_EQ(spots->size(), 2u) << toString(c);
        EXPECT_EQ((*spots)[1].placement.x_mm, -2140.0);
    }
    EXPECT_TRUE(r.contains("closed_loop")) << "the closed loop did not centre the mark";

    // 2. The fitted values against the hidden truth.
    auto fitted = RobotConfig::read(config_file.toStdString());
    ASSERT_TRUE(fitted.ok()) << fitted.message();
    ASSERT_TRUE(fitted->offset.has_value());
    for (CameraId c : {CameraId::Top, CameraId::Bottom}) {
        const auto &lens = fitted->camera(c).lens;
        ASSERT_TRUE(lens.has_value()) << toString(c) << " camera: no lens in the config";
        const FieldError e = distortionFieldError(CameraModel(lens->intrinsics, lens->distortion),
                                                  t.camera(c).model());
        EXPECT_LT(e.rms_px, 0.4) << toString(c) << " camera distortion field, max " << e.max_px;
        const Intrinsics &in = lens->intrinsics, &tr = t.camera(c).intrinsics;
        EXPECT_LT(std::abs(in.fx - tr.fx), 0.01 * tr.fx) << toString(c);
        EXPECT_LT(std::abs(in.fy - tr.fy), 0.01 * tr.fy) << toString(c);
        EXPECT_LT(std::abs(in.u0 - tr.u0), 3.0) << toString(c);
        EXPECT_LT(std::abs(in.v0 - tr.v0), 3.0) << toString(c);
        const auto &sd = lens->intrinsics_std;
        const double off[4] = {in.fx - tr.fx, in.fy - tr.fy, in.u0 - tr.u0, in.v0 - tr.v0};
        for (int k = 0; k < 4; ++k)
            EXPECT_LT(std::abs(off[k]), 4.0 * sd[std::size_t(k)])
                << toString(c) << " camera, " << (k == 0 ? "fx" : k == 1 ? "fy" : k == 2 ? "u0" : "v0")
                << ": the reported standard error is not honest";
        std::printf("[ measured ] %s lens: distortion field %.3f px RMS, fx %+.2f +- %.2f, fy %+.2f +- %.2f, "
                    "u0 %+.2f +- %.2f, v0 %+.2f +- %.2f px off the truth\n",
                    toString(c).c_str(), e.rms_px, in.fx - tr.fx, sd[0], in.fy - tr.fy, sd[1], in.u0 - tr.u0, sd[2],
                    in.v0 - tr.v0, sd[3]);
    }
    // Over repeated runs this shortened session (2-degree pitch step) put the offset 0.07-0.23 deg
    // off through its fitted lenses, at reported standard errors of 0.15-0.18 deg.
    // The offset must be within three of its reported standard errors (which hold the lenses'
    // part), and within 0.3 deg whatever they say.
    const double offset_err_deg = radToDeg(fitted->offset->pitch_rad - t.offsetPitchRad());
    const double offset_std_deg = radToDeg(fitted->offset->pitch_std_rad);
    EXPECT_GT(offset_std_deg, 0.0);
    EXPECT_LT(std::abs(offset_err_deg), std::min(0.3, std::max(0.15, 3.0 * offset_std_deg)))
        << "offset pitch " << radToDeg(fitted->offset->pitch_rad) << " +- " << offset_std_deg
        << " deg, truth " << radToDeg(t.offsetPitchRad());
    const QJsonObject pl = r["placement"].toObject();
    const double placement_err_mm = std::hypot(pl["x_mm"].toDouble() - t.placement.x_mm,
                                               pl["y_mm"].toDouble() - t.placement.y_mm);
    EXPECT_LT(placement_err_mm, 40.0);
    // The heading absorbs the servo's yaw error and the cameras' mount yaw (as in test_extrinsic).
    const double mount_yaw = 0.5 * (t.top.mount.yaw_rad + t.bottom.mount.yaw_rad);
    const double heading_err_deg = radToDeg(std::remainder(
        degToRad(pl["heading_deg"].toDouble()) - (t.placement.heading_rad + t.yaw_error_rad + mount_yaw),
        2 * kPi));
    EXPECT_LT(std::abs(heading_err_deg), 1.0);
    const double height_err_mm =
        r["height_offset_mm"].toDouble() - (t.neck_height_mm - t.nominal_geometry.neck_height_mm);
    EXPECT_LT(std::abs(height_err_mm), 10.0);
    std::printf("[ measured ] placement %.1f mm, heading %.2f deg, offset pitch %.3f deg (+- %.3f), height "
                "offset %.1f mm off the truth; %d + %d frames\n",
                placement_err_mm, heading_err_deg, offset_err_deg, offset_std_deg, height_err_mm,
                frames["pitch_sweep"].toInt(), frames["offset"].toInt());

    // 3. push over SSH into the simulator's configuration folder.
    const QString ssh_port = QString::fromLatin1(readAll(sshd + "/port").trimmed());
    const QString user = QString::fromUtf8(readAll(sshd + "/user").trimmed());
    const CliRun push = runCli({"push", config_file, "--robot", "127.0.0.1", "--ssh-port", ssh_port,
                             "--user", user, "--identity", sshd + "/client_key", "--known-hosts",
                             sshd + "/known_hosts", "--remote-dir", robot_dir, "--json"},
                            60000);
    ASSERT_EQ(push.exit_code, 0) << push.err.toStdString() << push.out.toStdString();
    const QString digest = QString::fromStdString(sha256Hex(readAll(config_file).toStdString()));
    EXPECT_EQ(QJsonDocument::fromJson(push.out).object()["sha256"].toString(), digest);

    // 4. The simulator reloaded exactly that file: ask it over the protocol.
    net::RobotClient client;
    client.connectToRobot("127.0.0.1", sim.port);
    net::RobotLink link(client);
    ASSERT_TRUE(link.waitConnected(10000).ok());
    std::optional<net::ConfigStatus> status;
    ASSERT_TRUE(hmtest::waitFor(
        [&] {
            auto s = link.readConfigStatus(2000);
            if (s)
                status = *s;
            return status && status->loaded && status->digest == digest;
        },
        20000))
        << "the simulator reports " << (status ? status->digest.toStdString() + " " +
                                                     status->error.toStdString()
                                               : std::string("no status"))
        << ", pushed " << digest.toStdString();
    EXPECT_TRUE(status->error.isEmpty()) << status->error.toStdString();
    EXPECT_EQ(status->robot_id.toStdString(), t.robot_id);
}

// --extra-sweep: after the offset calibrate puts the robot down at a second station (over the
// link) and sweeps there into a second image set beside the first, DIR-extra-sweep; the fit takes
// both, each with its own placement. Here the second station stands 0.35 m behind the own
// penalty area's line (-2750, 0, 0 deg), the lines at the bottom camera's feet the offset is read
// against. No L corner is in reach of the penalty mark, so the lens is the nominal one and only
// the sweep's mechanics and placements are asked for: the second station's placement within 40
// mm of where the simulator put the robot down (its put-down error carried along), every frame of
// the second set a pitch-sweep frame from it, none in the first.
TEST(CalibrateEndToEnd, AnExtraSweepGoesIntoASecondSetAndIntoTheFit)
{
    QTemporaryDir work;
    ASSERT_TRUE(work.isValid());
    SimProcess sim;
    const QString truth_file = work.filePath("truth.xml");
    ASSERT_TRUE(sim.start({"--random-truth", "7", "--port", "0", "--write-truth", truth_file}))
        << sim.out.toStdString() << sim.process.readAllStandardError().toStdString();
    auto truth = readTruth(truth_file.toStdString());
    ASSERT_TRUE(truth.ok()) << truth.message();
    const Placement second{-2750.0, 0.0, 0.0};
    const Placement second_true = truth->putDownAt(second).placement;

    const QString set_dir = work.filePath("set");
    const CliRun cal = runCli({"calibrate", "--robot", QStringLiteral("127.0.0.1:%1").arg(sim.port),
                               "--placement", "own-penalty-mark", "--extra-sweep=-2750,0,0",
                               "--out", work.filePath("config.xml"), "--save-set", set_dir,
                               "--pitch-step", "2", "--json", "--quiet"},
                              900000);
    ASSERT_EQ(cal.exit_code, 0) << cal.err.toStdString() << cal.out.toStdString();
    const QJsonObject r = QJsonDocument::fromJson(cal.out).object();
    ASSERT_TRUE(r.contains("extra_sweep")) << cal.out.toStdString();
    const QJsonObject e = r["extra_sweep"].toObject();
    EXPECT_EQ(e["image_set"].toString(), set_dir + "-extra-sweep");
    EXPECT_GT(e["frames"].toInt(), 40);
    EXPECT_EQ(e["placement"].toObject()["x_mm"].toDouble(), -2750.0);
    const QJsonObject fitted = e["fitted_placement"].toObject();
    ASSERT_FALSE(fitted.isEmpty()) << cal.out.toStdString();
    EXPECT_LT(std::hypot(fitted["x_mm"].toDouble() - second_true.x_mm, fitted["y_mm"].toDouble() - second_true.y_mm),
              40.0)
        << "second station fitted at " << fitted["x_mm"].toDouble() << ", " << fitted["y_mm"].toDouble()
        << ", the robot stood at " << second_true.x_mm << ", " << second_true.y_mm;
    // The first station's placement is the penalty mark's still.
    const QJsonObject pl = r["placement"].toObject();
    EXPECT_LT(std::hypot(pl["x_mm"].toDouble() - truth->placement.x_mm, pl["y_mm"].toDouble() - truth->placement.y_mm),
              40.0);

    auto extra_set = ImageSet::read((set_dir + "-extra-sweep").toStdString());
    ASSERT_TRUE(extra_set.ok()) << extra_set.message();
    EXPECT_EQ(int(extra_set->frames.size()), e["frames"].toInt());
    for (const FrameInfo &f : extra_set->frames) {
        EXPECT_EQ(f.purpose, Purpose::PitchSweep);
        ASSERT_TRUE(f.placement.has_value());
        EXPECT_EQ(f.placement->placement.x_mm, -2750.0);
    }
    auto first_set = ImageSet::read(set_dir.toStdString());
    ASSERT_TRUE(first_set.ok()) << first_set.message();
    for (const FrameInfo &f : first_set->frames)
        if (f.purpose == Purpose::PitchSweep) {
            ASSERT_TRUE(f.placement.has_value());
            EXPECT_EQ(f.placement->placement.x_mm, truth->nominal_placement.x_mm);
        }
}
