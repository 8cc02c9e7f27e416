// hmanager: the calibration workbench GUI.
#include "hm/core/allocator.h"
#include "hm/core/units.h"
#include "hm/net/robot_client.h"
#include "hm/widgets/frame_processor.h"
#include "hm/widgets/main_window.h"
#include "hm/widgets/startup.h"

#include <QApplication>
#include <QCommandLineParser>

#include <cstdio>

int main(int argc, char *argv[])
{
    hm::keepFreedMemoryForReuse();
    QApplication app(argc, argv);
    QApplication::setOrganizationName("hmanager");
    QApplication::setApplicationName("hmanager");
    QApplication::setApplicationVersion(HM_VERSION);

    QCommandLineParser parser;
    parser.setApplicationDescription("hmanager: camera calibration workbench for Nao robots.");
    parser.addHelpOption();
    parser.addVersionOption();
    const QCommandLineOption robot("robot", "Connect to the robot (or hm-robot-sim) at HOST[:PORT] (port 5710).",
                                   "HOST[:PORT]");
    const QCommandLineOption open("open", "Open a saved image set instead of a robot.", "SET");
    const QCommandLineOption lut("lut", "Open a colour table (.hmlut).", "TABLE");
    const QCommandLineOption profiles("profiles", "Open landmark profiles (XML).", "PROFILES");
    const QCommandLineOption config("config", "Open a robot configuration: pixels become ground points through it.",
                                    "CONFIG");
    const QCommandLineOption field("field", "Field preset of a live robot (spl2012, spl2020).", "PRESET");
    const QCommandLineOption placement("placement",
                                       "Where the robot stands: X_MM,Y_MM,HEADING_DEG (a simulated robot is put there).",
                                       "X,Y,HEADING");
    const QCommandLineOption head("head", "Turn the head to YAW_DEG,PITCH_DEG.", "YAW,PITCH");
    const QCommandLineOption overlays("overlays",
                                      "Overlays to show: a comma list of segmentation, blobs, landmarks, lines, field "
                                      "(or none).",
                                      "LIST");
    const QCommandLineOption layout("layout", "Camera layout: side, top or bottom.", "LAYOUT");
    const QCommandLineOption dock("dock", "Raise a panel: robot, frames, colour, table, profiles, inspector.", "NAME");
    const QCommandLineOption frame("frame", "Show frame N (from 1) of the opened set.", "N");
    const QCommandLineOption shot("screenshot",
                                  "Wait for the first frames of both cameras (with --open: the frames shown), save "
                                  "a screenshot of the window to FILE and quit.",
                                  "FILE");
    const QCommandLineOption size("size", "Window size for the screenshot, WIDTHxHEIGHT.", "WxH", "1500x860");
    const QCommandLineOption calibrate("calibrate", "Open the calibration wizard on the robot (or the set).");
    const QCommandLineOption wizardPage("wizard-page",
                                        "With --calibrate --screenshot: the wizard's page to save (setup, run, "
                                        "results, push); run, results and push wait for its capture and fits.",
                                        "PAGE", "setup");
    const QCommandLineOption radial("radial-placement",
                                    "With --calibrate: a radial-sweep spot X_MM,Y_MM,HEADING_DEG (repeat it).",
                                    "X,Y,HEADING");
    const QCommandLineOption step("pitch-step", "With --calibrate: the pitch sweep's step in degrees.", "DEG");
    parser.addOptions({robot, open, lut, profiles, config, field, placement, head, overlays, layout, dock, frame, shot,
                       size, calibrate, wizardPage, radial, step});
    parser.process(app);

    hm::widgets::StartupPlan plan;
    QString error;
    if (!hm::widgets::parseStartupPlan(parser.value(robot), parser.value(open), parser.value(placement),
                                          parser.value(head), parser.value(overlays), parser.value(frame),
                                          parser.value(size), plan, error)) {
        std::fprintf(stderr, "hmanager: %s\n", qPrintable(error));
        return 2;
    }
    plan.screenshot = parser.value(shot);
    plan.calibrate = parser.isSet(calibrate);
    plan.wizard_page = parser.value(wizardPage);
    if (!QStringList{"setup", "run", "results", "push"}.contains(plan.wizard_page)) {
        std::fprintf(stderr, "hmanager: --wizard-page %s is not one of setup, run, results, push\n",
                     qPrintable(plan.wizard_page));
        return 2;
    }
    for (const QString &text : parser.values(radial)) {
        const QStringList v = text.split(',');
        bool ok[3] = {false, false, false};
        if (v.size() == 3) {
            const double x = v[0].toDouble(&ok[0]), y = v[1].toDouble(&ok[1]), h = v[2].toDouble(&ok[2]);
            if (ok[0] && ok[1] && ok[2]) {
                plan.radial_spots.push_back({x, y, hm::degToRad(h)});
                continue;
            }
        }
        std::fprintf(stderr, "hmanager: --radial-placement %s: expected X_MM,Y_MM,HEADING_DEG\n", qPrintable(text));
        return 2;
    }
    if (parser.isSet(step)) {
        bool ok = false;
        plan.pitch_step_deg = parser.value(step).toDouble(&ok);
        if (!ok || plan.pitch_step_deg < 0.25 || plan.pitch_step_deg > 5) {
            std::fprintf(stderr, "hmanager: --pitch-step needs 0.25..5 degrees\n");
            return 2;
        }
    }
    plan.layout = parser.value(layout);
    plan.dock = parser.value(dock);

    hm::widgets::MainWindow window;
    if (plan.screenshot.isEmpty())
        window.offerRecovery();
    auto openOrFail = [&](const QCommandLineOption &o, const std::function<hm::Status(const QString &)> &f) {
        if (!parser.isSet(o))
            return true;
        hm::Status s = f(parser.value(o));
        if (!s)
            std::fprintf(stderr, "hmanager: %s\n", qPrintable(window.lastError()));
        return s.ok();
    };
    if (parser.isSet(field) && !window.setFieldPreset(parser.value(field)))
        return 2;
    if (!openOrFail(lut, [&](const QString &p) { return window.openColourTable(p); }) ||
        !openOrFail(profiles, [&](const QString &p) { return window.openProfiles(p); }) ||
        !openOrFail(config, [&](const QString &p) { return window.openConfig(p); }))
        return plan.screenshot.isEmpty() ? (window.show(), app.exec()) : 1;
    window.show();
    hm::widgets::StartupSession session(&window, plan);
    if (!session.start())
        return 1;
    return app.exec();
}
