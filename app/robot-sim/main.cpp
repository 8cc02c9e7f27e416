// hm-robot-sim: the simulated robot. It holds a hidden truth and renders what its cameras see.
// It serves them over the robot protocol (docs/protocol.md, hm_net's RobotServer) or, with
// --snapshot, writes one picture of each camera and exits.
#include "hm/core/allocator.h"
#include "hm/core/field_model.h"
#include "hm/core/renderer.h"
#include "hm/core/sim_truth.h"
#include "hm/core/units.h"
#include "hm/net/config_watcher.h"
#include "hm/net/robot_server.h"
#include "hm/net/sim_robot.h"

#include <QCommandLineParser>
#include <QCoreApplication>
#include <QDir>
#include <QFileInfo>
#include <QHostAddress>

#include <opencv2/imgcodecs.hpp>

#include <cstdio>
#include <memory>

namespace {

struct ServeOptions {
    QString bind;
    QString port;
    QString config_dir;
    QString config_name;
    QString variants;
    QString seed;
};

int serve(const ServeOptions &o, const hm::SimTruth &truth, const hm::FieldModel &field,
          const hm::HeadAngles &head)
{
    auto fail = [](const QString &why) {
        std::fprintf(stderr, "hm-robot-sim: %s\n", qPrintable(why));
        return 1;
    };
    bool ok = false;
    const uint port = o.port.toUInt(&ok);
    if (!ok || port > 65535)
        return fail("--port " + o.port + " is not a port number (0..65535)");
    const QHostAddress address(o.bind);
    if (address.isNull())
        return fail("--bind " + o.bind + " is not an IP address");
    hm::net::SimRobot::Options options;
    options.noise_variants = o.variants.toInt(&ok);
    if (!ok || options.noise_variants < 0 || options.noise_variants > 64)
        return fail("--noise-variants " + o.variants + " is not in 0..64");
    options.seed = o.seed.toULongLong(&ok);
    if (!ok)
        return fail("--seed " + o.seed + " is not a number");
    options.initial_head = head;

    hm::net::SimRobot robot(truth, field, options);
    std::unique_ptr<hm::net::ConfigWatcher> config;
    if (!o.config_dir.isEmpty()) {
        if (!QFileInfo(o.config_dir).isDir())
            return fail("--config-dir " + o.config_dir + " is not a folder");
        config = std::make_unique<hm::net::ConfigWatcher>(o.config_dir, o.config_name);
        auto report = [](const hm::net::ConfigStatus &s) {
            if (!s.error.isEmpty())
                std::fprintf(stderr, "hm-robot-sim: configuration: %s\n", qPrintable(s.error));
            if (s.loaded)
                std::printf("configuration %u loaded: sha256 %s\n", s.generation, qPrintable(s.digest));
            std::fflush(stdout);
        };
        QObject::connect(config.get(), &hm::net::ConfigWatcher::statusChanged, report);
        report(config->status());
    }
    hm::net::RobotServer server(&robot, config.get());
    if (!server.listen(address, quint16(port)))
        return fail(QStringLiteral("cannot listen on %1:%2: %3").arg(o.bind).arg(port).arg(server.errorString()));
    std::printf("listening on %s:%u\n", qPrintable(server.serverAddress().toString()), server.serverPort());
    std::fflush(stdout);
    return QCoreApplication::exec();
}

} // namespace

int main(int argc, char *argv[])
{
    hm::keepFreedMemoryForReuse();
    QCoreApplication app(argc, argv);
    QCoreApplication::setApplicationName("hm-robot-sim");
    QCoreApplication::setApplicationVersion(HM_VERSION);
    QCommandLineParser parser;
    parser.setApplicationDescription("Simulated Nao robot rendering its cameras from a hidden truth.");
    parser.addHelpOption();
    parser.addVersionOption();
    const QCommandLineOption truthOpt("truth", "Truth file (docs/simulation.md).", "FILE");
    const QCommandLineOption randomOpt("random-truth", "Draw a random truth from SEED.", "SEED");
    const QCommandLineOption fieldOpt("field", "Field preset for --random-truth.", "PRESET", "spl2012");
    const QCommandLineOption yawOpt("yaw", "Head yaw sensor reading, degrees.", "DEG", "0");
    const QCommandLineOption pitchOpt("pitch", "Head pitch sensor reading, degrees.", "DEG", "10");
    const QCommandLineOption snapOpt("snapshot", "Render both cameras into DIR (top.png, bottom.png, "
                                                 "labels) and exit.", "DIR");
    const QCommandLineOption bindOpt("bind", "Address to listen on (a robot on the network: 0.0.0.0).",
                                     "ADDRESS", "127.0.0.1");
    const QCommandLineOption portOpt("port", "TCP port; 0 picks a free one. The chosen address is "
                                             "printed as 'listening on ADDRESS:PORT'.", "PORT", "5710");
    const QCommandLineOption configOpt("config-dir", "Load the robot configuration from DIR and "
                                                     "reload it when it changes.", "DIR");
    const QCommandLineOption configNameOpt("config-name", "File name of the configuration in "
                                                          "--config-dir.", "NAME", "config.xml");
    const QCommandLineOption variantsOpt("noise-variants", "Renders of a still head served in turn "
                                                           "(0: render every frame).", "N", "8");
    const QCommandLineOption seedOpt("seed", "Seed of sensor and encoder noise.", "N", "1");
    const QCommandLineOption writeTruthOpt("write-truth", "Write the robot's hidden truth to FILE "
                                                          "(for tests that compare a calibration "
                                                          "with it) before serving.", "FILE");
    parser.addOptions({truthOpt, randomOpt, fieldOpt, yawOpt, pitchOpt, snapOpt, bindOpt, portOpt,
                       configOpt, configNameOpt, variantsOpt, seedOpt, writeTruthOpt});
    parser.process(app);

    auto fail = [](const std::string &why) {
        std::fprintf(stderr, "hm-robot-sim: %s\n", why.c_str());
        return 1;
    };
    hm::SimTruth truth;
    if (parser.isSet(truthOpt) == parser.isSet(randomOpt))
        return fail("give exactly one of --truth FILE and --random-truth SEED");
    if (parser.isSet(truthOpt)) {
        auto t = hm::readTruth(parser.value(truthOpt).toStdString());
        if (!t)
            return fail(t.message());
        truth = *t;
    } else {
        auto f = hm::FieldModel::preset(parser.value(fieldOpt).toStdString());
        if (!f)
            return fail(f.message());
        truth = hm::SimTruth::random(parser.value(randomOpt).toULongLong(), *f);
    }
    auto field = hm::FieldModel::preset(truth.field_preset);
    if (!field)
        return fail(field.message());
    if (parser.isSet(writeTruthOpt)) {
        const hm::Status written = hm::writeTruth(parser.value(writeTruthOpt).toStdString(), truth);
        if (!written)
            return fail(written.message());
    }
    const hm::HeadAngles head{hm::degToRad(parser.value(yawOpt).toDouble()),
                              hm::degToRad(parser.value(pitchOpt).toDouble())};
    if (!parser.isSet(snapOpt))
        return serve({parser.value(bindOpt), parser.value(portOpt), parser.value(configOpt),
                      parser.value(configNameOpt), parser.value(variantsOpt), parser.value(seedOpt)},
                     truth, *field, head);

    const hm::Renderer renderer(*field);
    const QString dir = parser.value(snapOpt);
    if (!QDir().mkpath(dir))
        return fail("cannot create " + dir.toStdString());
    hm::RenderOptions options;
    options.labels = true;
    for (hm::CameraId cam : {hm::CameraId::Top, hm::CameraId::Bottom}) {
        const hm::RenderedFrame f = renderer.render(truth, cam, head, 1, options);
        const std::string base = (dir + "/").toStdString() + hm::toString(cam);
        if (!cv::imwrite(base + ".png", f.bgr) || !cv::imwrite(base + "-labels.png", f.labels * 40))
            return fail("cannot write " + base + ".png");
        std::printf("%s.png\n", base.c_str());
    }
    return 0;
}
