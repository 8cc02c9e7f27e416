// Client and simulated robot talking over loopback: in-process (SimRobot + RobotServer) and
// against the hm-robot-sim executable.
#include "net_test_util.h"

#include "hm/core/field_model.h"
#include "hm/core/head_aiming.h"
#include "hm/core/renderer.h"
#include "hm/core/robot_config.h"
#include "hm/core/units.h"
#include "hm/net/config_watcher.h"
#include "hm/net/robot_client.h"
#include "hm/net/robot_server.h"
#include "hm/net/sim_robot.h"

#include <QCryptographicHash>
#include <QDir>
#include <QFile>
#include <QProcess>
#include <QRegularExpression>
#include <QTcpSocket>
#include <QTemporaryDir>

#include <gtest/gtest.h>
#include <opencv2/core.hpp>

#include <algorithm>
#include <cmath>
#include <cstdlib>

#include <sys/stat.h>

using namespace hm::net;
using hmtest::waitFor;

namespace {

hm::FieldModel field()
{
    setenv("HMANAGER_RESOURCES", HM_SOURCE_DIR "/resources", 0);
    auto f = hm::FieldModel::preset("spl2012");
    EXPECT_TRUE(f.ok());
    return *f;
}

struct Robot {
    explicit Robot(std::uint64_t seed = 3, SimRobot::Options options = {})
        : robot(hm::SimTruth::random(seed, field()), field(), options), server(&robot)
    {
        hmtest::app();
        EXPECT_TRUE(server.listen(QHostAddress::LocalHost, 0)) << server.errorString().toStdString();
    }
    SimRobot robot;
    RobotServer server;
};

QByteArray sha256(const QByteArray &b)
{
    return QCryptographicHash::hash(b, QCryptographicHash::Sha256).toHex();
}

QByteArray configXml(const std::string &robot_id)
{
    hm::RobotConfig c;
    c.robot_id = robot_id;
    return QByteArray::fromStdString(c.toXml());
}

bool writeFile(const QString &path, const QByteArray &bytes)
{
    QFile f(path);
    return f.open(QIODevice::WriteOnly) && f.write(bytes) == bytes.size();
}

} // namespace

TEST(Link, ClientGetsHelloAndImagesOfBothCamerasWithTheirMetadata)
{
    Robot r;
    RobotClient client;
    client.connectToRobot("127.0.0.1", r.server.serverPort());
    RobotLink link(client);
    auto hello = link.waitConnected(60000);
    ASSERT_TRUE(hello.ok()) << hello.message();
    EXPECT_EQ(hello->robot_id.toStdString(), r.robot.truth().robot_id);
    ASSERT_EQ(hello->cameras.size(), 2u);
    EXPECT_TRUE(hello->capabilities & CapStream);

    for (hm::CameraId cam : {hm::CameraId::Top, hm::CameraId::Bottom}) {
        auto image = link.captureImage(cam, ImageFormat::Yuyv, 60000);
        ASSERT_TRUE(image.ok()) << image.message();
        EXPECT_EQ(image->camera, cam);
        EXPECT_EQ(image->width, r.robot.truth().camera(cam).intrinsics.width);
        EXPECT_EQ(image->data.size(), image->width * image->height * 2);
        // Readings carry encoder noise around the servo position; the height follows them.
        const double noise = r.robot.truth().encoder_noise_rad;
        EXPECT_NEAR(image->head.pitch_rad, r.robot.servoReading().pitch_rad, 6 * noise + 1e-12);
        EXPECT_NEAR(image->camera_height_mm,
                    hm::cameraHeightMm(r.robot.truth().nominal_geometry, cam, image->head), 1e-9);
        auto bgr = imageToBgr(*image);
        ASSERT_TRUE(bgr.ok()) << bgr.message();
        EXPECT_EQ(bgr->cols, image->width);
    }
    auto jpeg = link.captureImage(hm::CameraId::Top, ImageFormat::Jpeg, 60000);
    ASSERT_TRUE(jpeg.ok()) << jpeg.message();
    EXPECT_EQ(jpeg->format, ImageFormat::Jpeg);
    EXPECT_TRUE(imageToBgr(*jpeg).ok());
}

TEST(Link, PlacingTheSimulatedRobotKeepsItsPutDownErrorAndServesOnlyTheNewSpot)
{
    Robot r;
    RobotClient client;
    client.connectToRobot("127.0.0.1", r.server.serverPort());
    RobotLink link(client);
    auto hello = link.waitConnected(60000);
    ASSERT_TRUE(hello.ok()) << hello.message();
    EXPECT_TRUE(hello->capabilities & CapPlace);
    const hm::SimTruth before = r.robot.truth();
    auto old_frame = link.captureImage(hm::CameraId::Top, ImageFormat::Yuyv, 60000);
    ASSERT_TRUE(old_frame.ok()) << old_frame.message();

    const hm::Placement spot{-1340.0, 40.0, hm::degToRad(135.0)};
    ASSERT_TRUE(link.placeRobot(spot, 10000).ok());
    const hm::SimTruth &after = r.robot.truth();
    EXPECT_DOUBLE_EQ(after.nominal_placement.x_mm, spot.x_mm);
    EXPECT_DOUBLE_EQ(after.nominal_placement.heading_rad, spot.heading_rad);
    // The put-down error, in the robot's own frame, is the one it had.
    const auto err = [](const hm::SimTruth &t) {
        return t.nominal_placement.fieldFromRobot().inverse() * t.placement.fieldFromRobot();
    };
    EXPECT_LT((err(after).translation() - err(before).translation()).norm(), 1e-6);
    EXPECT_NEAR(std::atan2(err(after).linear()(1, 0), err(after).linear()(0, 0)),
                std::atan2(err(before).linear()(1, 0), err(before).linear()(0, 0)), 1e-9);
    // The next picture shows the new spot (the old one's renders are never served again).
    auto new_frame = link.captureImage(hm::CameraId::Top, ImageFormat::Yuyv, 60000);
    ASSERT_TRUE(new_frame.ok()) << new_frame.message();
    EXPECT_GT(new_frame->timestamp_s, old_frame->timestamp_s);
    EXPECT_NE(new_frame->data, old_frame->data);
    const hm::Renderer renderer(field());
    const hm::RenderedFrame expected = renderer.render(after, hm::CameraId::Top, r.robot.servoReading(), 1);
    const cv::Mat yuyv(new_frame->height, new_frame->width, CV_8UC2, new_frame->data.data());
    cv::Mat diff;
    cv::absdiff(yuyv, expected.yuyv, diff);
    EXPECT_LT(cv::mean(diff)[0], 6.0) << "the served frame is not a render of the new spot";
}

TEST(Link, HeadMovesLikeAServoAndReportsSettledReadings)
{
    SimRobot::Options options;
    options.max_speed_rad_s = 1.0;
    Robot r(5, options);
    RobotClient client;
    client.connectToRobot("127.0.0.1", r.server.serverPort());
    RobotLink link(client);
    ASSERT_TRUE(link.waitConnected(60000).ok());

    const hm::HeadAngles target{hm::degToRad(20), hm::degToRad(15)};
    int states = 0;
    std::optional<HeadState> seen;
    QObject::connect(&client, &RobotClient::headStateReceived, [&](const HeadState &s) {
        ++states;
        seen = s;
    });
    const std::uint32_t id = client.commandHead(target);
    ASSERT_TRUE(waitFor([&] { return std::abs(r.robot.servoReading().yaw_rad) > 1e-3; }));
    client.requestHeadState();
    ASSERT_TRUE(waitFor([&] { return states > 0; }));
    EXPECT_EQ(seen->command_id, id);
    EXPECT_DOUBLE_EQ(seen->target.pitch_rad, target.pitch_rad);
    // Moving or not, the servo is between start and target, never past it.
    EXPECT_LE(r.robot.servoReading().yaw_rad, target.yaw_rad);
    EXPECT_GE(r.robot.servoReading().yaw_rad, 0.0);

    std::optional<HeadState> settled;
    QObject::connect(&client, &RobotClient::headSettled, [&](const HeadState &s) { settled = s; });
    ASSERT_TRUE(waitFor([&] { return settled.has_value(); }));
    EXPECT_EQ(settled->command_id, id);
    EXPECT_DOUBLE_EQ(r.robot.servoReading().pitch_rad, target.pitch_rad);
    const double noise = r.robot.truth().encoder_noise_rad;
    EXPECT_NEAR(settled->reading.pitch_rad, target.pitch_rad, 6 * noise + 1e-12);
    EXPECT_DOUBLE_EQ(settled->target.yaw_rad, target.yaw_rad);

    // The image at the new position reports it, and differs from what the truth's pitch error
    // makes the true angle.
    auto image = link.captureImage(hm::CameraId::Bottom, ImageFormat::Yuyv, 60000);
    ASSERT_TRUE(image.ok());
    EXPECT_NEAR(image->head.yaw_rad, target.yaw_rad, 6 * noise + 1e-12);
    const double truePitch = r.robot.truth().trueAngles(target).pitch_rad;
    EXPECT_GT(std::abs(truePitch - target.pitch_rad), 1e-6);

    auto moved = link.moveHead({0.0, 0.0}, 60000);
    ASSERT_TRUE(moved.ok()) << moved.message();
    EXPECT_TRUE(moved->settled);
}

TEST(Link, HeadCommandOutsideTheJointRangeIsRefusedWithAReason)
{
    Robot r;
    RobotClient client;
    client.connectToRobot("127.0.0.1", r.server.serverPort());
    RobotLink link(client);
    ASSERT_TRUE(link.waitConnected(60000).ok());
    auto refused = link.moveHead({0.0, hm::degToRad(60)}, 60000);
    ASSERT_FALSE(refused.ok());
    EXPECT_NE(refused.message().find("outside the reachable range"), std::string::npos) << refused.message();
    EXPECT_TRUE(client.isConnected());
}

// Ids are non-zero (0 is HeadState's "none yet"): a command with id 0 was carried out and answered.
TEST(Link, AHeadCommandWithIdZeroIsRefused)
{
    Robot r;
    QTcpSocket raw;
    raw.connectToHost("127.0.0.1", r.server.serverPort());
    ASSERT_TRUE(waitFor([&] { return raw.state() == QAbstractSocket::ConnectedState; }));
    const hm::HeadAngles before = r.robot.headState().target;
    raw.write(encodeMessageBytes(HeadCommand{0, {before.yaw_rad + 0.3, 0.1}, 0.0}));
    FrameDecoder decoder;
    std::optional<ErrorMessage> error;
    ASSERT_TRUE(waitFor([&] {
        decoder.feed(raw.readAll());
        while (auto frame = decoder.next())
            if (auto m = decodeMessage(*frame); m.ok())
                if (auto *e = std::get_if<ErrorMessage>(&*m))
                    error = *e;
        return error.has_value();
    }, 20000));
    EXPECT_EQ(error->code, ErrorMessage::BadRequest);
    EXPECT_NE(error->message.toStdString().find("command_id 0 is reserved"), std::string::npos);
    EXPECT_EQ(r.robot.headState().target.yaw_rad, before.yaw_rad) << "the head was commanded";
}

TEST(Link, StreamDeliversFramesOfTheRequestedCameraUntilStopped)
{
    Robot r;
    RobotClient client;
    int top = 0, bottom = 0;
    std::uint32_t lastSequence = 0;
    bool increasing = true;
    QObject::connect(&client, &RobotClient::imageReceived, [&](const Image &im) {
        if (im.camera == hm::CameraId::Top) {
            EXPECT_EQ(im.request_id, 0u);
            ++top;
            increasing = increasing && im.sequence > lastSequence;
            lastSequence = im.sequence;
        } else {
            ++bottom;
        }
    });
    client.startStream(hm::CameraId::Top, 30.0); // asked before connecting: kept and sent
    client.connectToRobot("127.0.0.1", r.server.serverPort());
    ASSERT_TRUE(waitFor([&] { return top >= 12; }));
    EXPECT_EQ(bottom, 0); // not asked for
    EXPECT_TRUE(increasing);
    client.stopStream(hm::CameraId::Top);
    // After the stop is through (a request behind it is answered), nothing more arrives.
    RobotLink link(client);
    ASSERT_TRUE(link.readHeadState(60000).ok());
    const int afterStop = top;
    ASSERT_TRUE(link.captureImage(hm::CameraId::Bottom, ImageFormat::Yuyv, 60000).ok());
    ASSERT_TRUE(link.readHeadState(60000).ok());
    EXPECT_LE(top, afterStop + 1); // at most one frame that was already on its way
}

TEST(Link, StreamWhileTheHeadMovesSendsEachRenderOnceWithItsOwnReadings)
{
    SimRobot::Options options;
    options.max_speed_rad_s = 0.3; // a 0.5 rad move takes well over a second
    Robot r(4, options);
    RobotClient client;
    std::vector<Image> frames;
    bool settled = false;
    QObject::connect(&client, &RobotClient::imageReceived, [&](const Image &im) {
        if (!settled)
            frames.push_back(im);
    });
    QObject::connect(&client, &RobotClient::headSettled, [&](const HeadState &) { settled = true; });
    client.connectToRobot("127.0.0.1", r.server.serverPort());
    RobotLink link(client);
    ASSERT_TRUE(link.waitConnected(60000).ok());
    client.startStream(hm::CameraId::Top, 30.0);
    ASSERT_TRUE(waitFor([&] { return !frames.empty(); }));
    const hm::HeadAngles target{0.0, 0.5};
    frames.clear();
    client.commandHead(target);
    ASSERT_TRUE(waitFor([&] { return settled; }));
    client.stopStream(hm::CameraId::Top);
    ASSERT_GE(frames.size(), 3u) << "a stream keeps delivering while the head moves";
    const double noise = r.robot.truth().encoder_noise_rad;
    for (std::size_t i = 1; i < frames.size(); ++i) {
        // Each frame is a render of its own moment: capture times only grow, never repeat.
        EXPECT_GT(frames[i].timestamp_s, frames[i - 1].timestamp_s) << "frame " << i;
        EXPECT_LE(frames[i].head.pitch_rad, target.pitch_rad + 6 * noise) << "frame " << i;
    }
    // The readings travel with the pictures: they follow the head along its way.
    EXPECT_GT(frames.back().head.pitch_rad, frames.front().head.pitch_rad + 0.1);
}

TEST(Link, GarbageFromOneClientClosesOnlyThatConnection)
{
    Robot r;
    QString closedReason;
    QObject::connect(&r.server, &RobotServer::connectionClosed,
                     [&](const QString &, const QString &reason) { closedReason = reason; });
    RobotClient good;
    good.connectToRobot("127.0.0.1", r.server.serverPort());
    RobotLink link(good);
    ASSERT_TRUE(link.waitConnected(60000).ok());

    for (const QByteArray &attack :
         {QByteArray("GET / HTTP/1.1\r\n\r\n"),
          QByteArray("HMRP\x01\x00\x02\x00\xff\xff\xff\xff\x00\x00\x00\x00", 16),
          encodeMessageBytes(ImageRequest{1, hm::CameraId::Top, ImageFormat::Yuyv}).replace(17, 1, "\x09")}) {
        closedReason.clear();
        QTcpSocket bad;
        bad.connectToHost("127.0.0.1", r.server.serverPort());
        ASSERT_TRUE(waitFor([&] { return bad.state() == QAbstractSocket::ConnectedState; }));
        bad.write(attack);
        ASSERT_TRUE(waitFor([&] { return !closedReason.isEmpty(); }));
        EXPECT_TRUE(waitFor([&] { return bad.state() == QAbstractSocket::UnconnectedState; }));
    }
    EXPECT_TRUE(good.isConnected());
    EXPECT_TRUE(link.captureImage(hm::CameraId::Top, ImageFormat::Yuyv, 60000).ok());
}

// 16 idle sockets (or 16 sending a byte a second) held every slot for good: idle and slow
// connections are closed, and an idle one gives its slot to a newcomer.
TEST(Link, IdleAndSlowClientsAreClosedAndCannotHoldTheSlots)
{
    Robot r;
    r.server.setTimeouts(300, 300);
    QStringList reasons;
    QObject::connect(&r.server, &RobotServer::connectionClosed,
                     [&](const QString &, const QString &reason) { reasons << reason; });
    auto closedWith = [&](const QString &what) {
        return std::any_of(reasons.begin(), reasons.end(), [&](const QString &s) { return s.contains(what); });
    };

    QTcpSocket idle;
    idle.connectToHost("127.0.0.1", r.server.serverPort());
    EXPECT_TRUE(waitFor([&] { return closedWith("idle for more than 300 ms"); }, 10000));
    EXPECT_TRUE(waitFor([&] { return idle.state() == QAbstractSocket::UnconnectedState; }, 10000));

    QTcpSocket slow;
    slow.connectToHost("127.0.0.1", r.server.serverPort());
    ASSERT_TRUE(waitFor([&] { return slow.state() == QAbstractSocket::ConnectedState; }));
    slow.write(encodeMessageBytes(HeadStateRequest{}).left(5)); // and the rest never
    EXPECT_TRUE(waitFor([&] { return closedWith("slow client: a message half-sent"); }, 10000));

    // Every slot held by a silent socket: a well-behaved client still gets in.
    r.server.setTimeouts(60000, 300);
    std::vector<std::unique_ptr<QTcpSocket>> squatters;
    for (int i = 0; i < RobotServer::kMaxConnections; ++i) {
        squatters.push_back(std::make_unique<QTcpSocket>());
        squatters.back()->connectToHost("127.0.0.1", r.server.serverPort());
    }
    ASSERT_TRUE(waitFor([&] { return r.server.connectionCount() == RobotServer::kMaxConnections; }));
    waitFor([] { return false; }, 500); // the squatters are idle past the slow-client timeout
    RobotClient good;
    good.connectToRobot("127.0.0.1", r.server.serverPort());
    RobotLink link(good);
    ASSERT_TRUE(link.waitConnected(20000).ok());
    EXPECT_TRUE(link.captureImage(hm::CameraId::Top, ImageFormat::Yuyv, 60000).ok());
    EXPECT_TRUE(closedWith("idle, its slot given to a new connection"));
}

// A client asking for images without reading them grew the server by 600 KB a request: beyond
// the queue's bound requests are answered Busy, and a peer reading nothing at all is dropped.
TEST(Link, AClientThatDoesNotReadItsRepliesIsAnsweredBusy)
{
    Robot r;
    QTcpSocket greedy;
    greedy.setReadBufferSize(1); // Qt then leaves the replies in the kernel: nothing is read
    greedy.connectToHost("127.0.0.1", r.server.serverPort());
    ASSERT_TRUE(waitFor([&] { return greedy.state() == QAbstractSocket::ConnectedState; }));
    constexpr int kRequests = 200;
    for (int i = 1; i <= kRequests; ++i)
        greedy.write(encodeMessageBytes(ImageRequest{std::uint32_t(i), hm::CameraId::Top, ImageFormat::Yuyv}));
    waitFor([] { return false; }, 3000); // the server answers what it can

    greedy.setReadBufferSize(0);
    FrameDecoder decoder;
    int images = 0, busy = 0;
    ASSERT_TRUE(waitFor([&] {
        decoder.feed(greedy.readAll());
        while (auto frame = decoder.next()) {
            auto m = decodeMessage(*frame);
            if (!m.ok())
                continue;
            if (std::holds_alternative<Image>(*m))
                ++images;
            else if (auto *e = std::get_if<ErrorMessage>(&*m); e && e->code == ErrorMessage::Busy)
                ++busy;
        }
        return images + busy >= kRequests;
    }, 60000)) << images << " images, " << busy << " busy";
    EXPECT_GT(images, 0);
    EXPECT_GT(busy, 0);
    EXPECT_LT(images, kRequests / 2) << "the replies queued were not bounded";
}

TEST(Link, ClientReconnectsAndReplaysWhatWasPending)
{
    auto r = std::make_unique<Robot>(3);
    const quint16 port = r->server.serverPort();
    RobotClient client;
    client.setBackoff({20, 200, 2.0});
    int connects = 0, disconnects = 0, streamed = 0;
    QObject::connect(&client, &RobotClient::connected, [&] { ++connects; });
    QObject::connect(&client, &RobotClient::disconnected, [&] { ++disconnects; });
    client.connectToRobot("127.0.0.1", port);
    ASSERT_TRUE(waitFor([&] { return connects == 1; }));
    client.startStream(hm::CameraId::Bottom, 20.0);
    QObject::connect(&client, &RobotClient::imageReceived, [&](const Image &im) {
        if (im.request_id == 0)
            ++streamed;
    });
    ASSERT_TRUE(waitFor([&] { return streamed > 0; }));

    r.reset(); // the robot goes away
    ASSERT_TRUE(waitFor([&] { return disconnects >= 1; }));
    EXPECT_NE(client.state(), RobotClient::State::Connected);
    // Asked while the robot is away: must be answered once it is back.
    std::optional<Image> answered;
    const std::uint32_t id = client.requestImage(hm::CameraId::Top);
    QObject::connect(&client, &RobotClient::imageReceived, [&](const Image &im) {
        if (im.request_id == id)
            answered = im;
    });
    hm::SimTruth truth = hm::SimTruth::random(3, field());
    SimRobot robot(truth, field(), {});
    RobotServer server(&robot);
    // The port may take a moment to be free again; the client keeps retrying meanwhile.
    ASSERT_TRUE(waitFor([&] { return server.listen(QHostAddress::LocalHost, port); }));
    ASSERT_TRUE(waitFor([&] { return answered.has_value(); }));
    EXPECT_EQ(connects, 2);
    const int before = streamed;
    ASSERT_TRUE(waitFor([&] { return streamed > before; })); // the stream resumed by itself
    EXPECT_TRUE(client.isStreaming(hm::CameraId::Bottom));
}

TEST(Link, ConfigWatcherReportsTheDigestAndReloadsOnReplace)
{
    hmtest::app();
    QTemporaryDir dir;
    ASSERT_TRUE(dir.isValid());
    ConfigWatcher watcher(dir.path(), "config.xml");
    watcher.setPollIntervalMs(50);
    EXPECT_FALSE(watcher.status().loaded);
    EXPECT_FALSE(watcher.status().error.isEmpty());

    const QByteArray first = configXml("nao-a");
    ASSERT_TRUE(writeFile(dir.filePath("config.xml"), first));
    ASSERT_TRUE(waitFor([&] { return watcher.status().loaded; }));
    EXPECT_EQ(watcher.status().digest.toLatin1(), sha256(first));
    EXPECT_EQ(watcher.status().robot_id, QStringLiteral("nao-a"));
    const auto generation = watcher.status().generation;

    // A push replaces the file by rename; the watcher must see the new bytes.
    const QByteArray second = configXml("nao-b");
    ASSERT_TRUE(writeFile(dir.filePath(".tmp"), second));
    ASSERT_EQ(std::rename(qPrintable(dir.filePath(".tmp")), qPrintable(dir.filePath("config.xml"))), 0);
    ASSERT_TRUE(waitFor([&] { return watcher.status().digest.toLatin1() == sha256(second); }));
    EXPECT_EQ(watcher.status().generation, generation + 1);

    // Broken bytes: the previous configuration stays in use, the error says why.
    ASSERT_TRUE(writeFile(dir.filePath("config.xml"), "not xml at all"));
    ASSERT_TRUE(waitFor([&] { return !watcher.status().error.isEmpty(); }));
    EXPECT_EQ(watcher.status().digest.toLatin1(), sha256(second));
    EXPECT_TRUE(watcher.status().loaded);
}

// A FIFO named config.xml blocked the simulator's event loop for good: only regular files are
// read, opened without blocking.
TEST(Link, ConfigWatcherRefusesAFifoWithoutBlocking)
{
    hmtest::app();
    QTemporaryDir dir;
    ASSERT_TRUE(dir.isValid());
    ASSERT_EQ(::mkfifo(qPrintable(dir.filePath("config.xml")), 0600), 0);
    ConfigWatcher watcher(dir.path(), "config.xml"); // reads at once: must return
    EXPECT_FALSE(watcher.status().loaded);
    EXPECT_TRUE(watcher.status().error.contains("is not a regular file"))
        << watcher.status().error.toStdString();
}

// --- against the executable --------------------------------------------------------------------

namespace {

struct SimProcess {
    QProcess process;
    quint16 port = 0;
    QString out;

    bool start(const QStringList &extra)
    {
        hmtest::app();
        process.setProgram(HM_ROBOT_SIM);
        process.setArguments(QStringList{"--random-truth", "11", "--port", "0"} + extra);
        process.setProcessChannelMode(QProcess::SeparateChannels);
        process.start();
        if (!process.waitForStarted())
            return false;
        const QRegularExpression re("listening on 127\\.0\\.0\\.1:(\\d+)");
        return waitFor([&] {
            out += QString::fromUtf8(process.readAllStandardOutput());
            const auto m = re.match(out);
            if (m.hasMatch())
                port = quint16(m.captured(1).toUInt());
            return port != 0 || process.state() == QProcess::NotRunning;
        }) && port != 0;
    }
    ~SimProcess()
    {
        process.kill();
        process.waitForFinished();
    }
};

} // namespace

TEST(SimProcess, ServesImagesHeadAndConfigStatusAndSurvivesGarbage)
{
    QTemporaryDir dir;
    const QByteArray config = configXml("nao-11");
    ASSERT_TRUE(writeFile(dir.filePath("config.xml"), config));
    SimProcess sim;
    ASSERT_TRUE(sim.start({"--config-dir", dir.path()})) << sim.out.toStdString();

    RobotClient client;
    client.connectToRobot("127.0.0.1", sim.port);
    RobotLink link(client);
    ASSERT_TRUE(link.waitConnected(60000).ok());
    auto status = link.readConfigStatus(60000);
    ASSERT_TRUE(status.ok()) << status.message();
    EXPECT_EQ(status->digest.toLatin1(), sha256(config));

    QTcpSocket bad;
    bad.connectToHost("127.0.0.1", sim.port);
    ASSERT_TRUE(waitFor([&] { return bad.state() == QAbstractSocket::ConnectedState; }));
    bad.write(QByteArray(64, '\xff'));
    ASSERT_TRUE(waitFor([&] { return bad.state() == QAbstractSocket::UnconnectedState; }));
    EXPECT_EQ(sim.process.state(), QProcess::Running);

    auto image = link.captureImage(hm::CameraId::Bottom, ImageFormat::Yuyv, 60000);
    ASSERT_TRUE(image.ok()) << image.message();
    auto head = link.moveHead({0.1, 0.2}, 60000);
    ASSERT_TRUE(head.ok()) << head.message();

    // A new configuration is noticed and reported to the connected client.
    const QByteArray newer = configXml("nao-11b");
    ASSERT_TRUE(writeFile(dir.filePath("config.xml"), newer));
    auto reloaded = link.waitForConfig([&](const ConfigStatus &s) { return s.digest.toLatin1() == sha256(newer); }, 60000);
    ASSERT_TRUE(reloaded.ok()) << reloaded.message();
    EXPECT_EQ(sim.process.state(), QProcess::Running);
    const QString err = QString::fromUtf8(sim.process.readAllStandardError());
    EXPECT_NE(err.indexOf("closing connection"), -1) << err.toStdString();
}

TEST(SimProcess, BadOptionsFailWithAReason)
{
    hmtest::app();
    QProcess p;
    p.start(HM_ROBOT_SIM, {"--random-truth", "1", "--bind", "not-an-address"});
    ASSERT_TRUE(p.waitForFinished());
    EXPECT_EQ(p.exitCode(), 1);
    EXPECT_NE(QString::fromUtf8(p.readAllStandardError()).indexOf("--bind"), -1);
}
