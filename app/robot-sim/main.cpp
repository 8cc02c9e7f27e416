// hm-robot-sim: the simulated robot. It holds a hidden truth and renders what its cameras see.
// The network side (robot protocol server on 127.0.0.1) is built on hm_net's frame codec.
#include "hm/core/field_model.h"
#include "hm/core/renderer.h"
#include "hm/core/sim_truth.h"
#include "hm/core/units.h"

#include <QCommandLineParser>
#include <QCoreApplication>
#include <QDir>

#include <opencv2/imgcodecs.hpp>

#include <cstdio>

int main(int argc, char *argv[])
{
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
    parser.addOptions({truthOpt, randomOpt, fieldOpt, yawOpt, pitchOpt, snapOpt});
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
    if (!parser.isSet(snapOpt))
        return fail("the robot protocol server is not available yet; use --snapshot DIR");

    const hm::Renderer renderer(*field);
    const hm::HeadAngles head{hm::degToRad(parser.value(yawOpt).toDouble()),
                              hm::degToRad(parser.value(pitchOpt).toDouble())};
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
