// hmanager-cli calibrate --robot HOST[:PORT] --placement NAME|X,Y,HEADING --out CONFIG.xml
// [--json] [--save-set DIR] [--field PRESET] [--config EXISTING.xml] [--pitch-step DEG]
// [--radial-placement NAME|X,Y,HEADING]... [--extra-sweep NAME|X,Y,HEADING]
//
// The extrinsic adjust against a live robot, headless: the pitch sweep with the head driven over
// the robot protocol, the top/bottom offset by closed-loop centring of a field mark (core's
// centreAndMeasureOffset through LinkCameraHead), the radial sweep of an L corner when one is in
// reach (or from each --radial-placement in turn, where the robot is put down for it: a simulator
// over the link, a real robot by hand while calibrate waits at the terminal; each placement is one
// sweep, and two from two spots fit the lens better than one); with --extra-sweep a second pitch
// sweep from another station, for the offset where the first station's bottom camera sees no
// line (advise proposes one; its frames go to a second image set, DIR-extra-sweep, fitted with
// the first). The workflow is hm::net::CalibrationSession's (the wizard drives the same); this
// command parses the options, waits at the terminal where a person moves the robot, and prints.
#include "cli_common.h"
#include "extrinsic_json.h"

#include "hm/core/capture_plan.h"
#include "hm/core/extrinsic_calibration.h"
#include "hm/core/extrinsic_fit.h"
#include "hm/core/imageset.h"
#include "hm/core/pitch_profile.h"
#include "hm/core/radial_sweep.h"
#include "hm/core/sweep_advice.h"
#include "hm/core/units.h"
#include "hm/net/calibration_session.h"
#include "hm/net/robot_client.h"

#include <QJsonArray>
#include <QTemporaryDir>

#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <iostream>
#include <optional>

namespace hmcli {

namespace {

const QString kCmd = QStringLiteral("calibrate");
constexpr quint16 kDefaultRobotPort = 5710; // hm-robot-sim's default
constexpr int kConnectTimeoutMs = 15000;

bool parseRobot(const QString &text, QString &host, quint16 &port, QString &error)
{
    const int colon = text.lastIndexOf(':');
    host = colon < 0 ? text : text.left(colon);
    port = kDefaultRobotPort;
    if (colon >= 0) {
        bool ok = false;
        const uint p = text.mid(colon + 1).toUInt(&ok);
        if (!ok || p == 0 || p > 65535) {
            error = "--robot " + text + ": the port must be 1..65535";
            return false;
        }
        port = quint16(p);
    }
    if (host.isEmpty()) {
        error = "--robot " + text + ": no host";
        return false;
    }
    return true;
}

bool samePlace(const hm::Placement &a, const hm::Placement &b)
{
    return a.x_mm == b.x_mm && a.y_mm == b.y_mm && a.heading_rad == b.heading_rad;
}

} // namespace

int runCalibrate(const QStringList &args)
{
    QCommandLineParser parser;
    const QCommandLineOption robotOpt("robot", "Robot to calibrate (robot protocol; default port "
                                               "5710, hm-robot-sim's).", "HOST[:PORT]");
    const QCommandLineOption placementOpt(
        "placement", "Where the robot was put down: a mark of the field file (e.g. own-penalty-mark, "
                     "facing the opponent goal) or X,Y,HEADING in mm, mm, degrees.", "NAME|X,Y,HEADING");
    const QCommandLineOption outOpt("out", "Configuration to write.", "CONFIG.xml");
    const QCommandLineOption saveOpt("save-set", "Save the frames used as an image set in DIR "
                                                 "(default: a new temporary folder, kept).", "DIR");
    const QCommandLineOption overwriteOpt("overwrite", "Replace an image set already in --save-set.");
    const QCommandLineOption fieldOpt("field", "Field preset the robot stands on.", "PRESET", "spl2012");
    const QCommandLineOption configOpt("config", "The robot's current configuration: its lens "
                                                 "calibrations are used and its other parts kept.",
                                       "EXISTING.xml");
    const QCommandLineOption stepOpt("pitch-step", "Pitch step of the sweep in degrees (0.25..5). "
                                                   "Coarser is faster, with fewer profile points.",
                                     "DEG", "0.5");
    const QCommandLineOption radialOpt(
        "radial-placement", "Where to put the robot down for a radial sweep (as --placement), instead "
                            "of sweeping from --placement: a simulator is moved over the link; for "
                            "a real robot calibrate waits at the terminal until it stands there. "
                            "Repeat it for a sweep from each spot (two spots fit the lens better "
                            "than one).", "NAME|X,Y,HEADING");
    const QCommandLineOption extraOpt(
        "extra-sweep", "A second pitch-sweep station (as --placement), swept after the offset: for "
                       "the offset when the first station's bottom camera sees no line where the "
                       "top camera centres the mark (hmanager-cli advise proposes one). Its frames "
                       "go to a second image set beside the first (DIR-extra-sweep), fitted with it.",
        "NAME|X,Y,HEADING");
    const QCommandLineOption jsonOpt("json", "Print the result as one JSON object.");
    const QCommandLineOption quietOpt("quiet", "No progress output.");
    parser.addOptions({robotOpt, placementOpt, outOpt, saveOpt, overwriteOpt, fieldOpt, configOpt,
                       stepOpt, radialOpt, extraOpt, jsonOpt, quietOpt});
    int exit = kOk;
    if (!parseCommand(parser, args, kCmd,
                      "Calibrate a live robot: pitch sweep, top/bottom offset by closed-loop "
                      "centring and radial sweep over the robot link, then the fits.", exit))
        return exit;
    if (!parser.positionalArguments().isEmpty())
        return usage(kCmd, "unexpected argument '" + parser.positionalArguments().first() + "'");
    for (const QCommandLineOption *required : {&robotOpt, &placementOpt, &outOpt})
        if (!parser.isSet(*required))
            return usage(kCmd, "--" + required->names().first() + " is required");
    QString host, error;
    quint16 port = 0;
    if (!parseRobot(parser.value(robotOpt), host, port, error))
        return usage(kCmd, error);
    bool ok = false;
    const double step_deg = parser.value(stepOpt).toDouble(&ok);
    if (!ok || step_deg < 0.25 || step_deg > 5.0)
        return usage(kCmd, "--pitch-step needs 0.25..5 degrees, got '" + parser.value(stepOpt) + "'");
    auto field = hm::FieldModel::preset(str(parser.value(fieldOpt)));
    if (!field)
        return usage(kCmd, qstr(field.message()));
    const auto nominal = parsePlacement(parser.value(placementOpt), *field, "--placement", error);
    if (!nominal)
        return usage(kCmd, error);
    std::optional<hm::Placement> extra;
    if (parser.isSet(extraOpt)) {
        extra = parsePlacement(parser.value(extraOpt), *field, "--extra-sweep", error);
        if (!extra)
            return usage(kCmd, error);
        if (samePlace(*extra, *nominal))
            return usage(kCmd, "--extra-sweep is --placement itself; give another station");
    }
    // The radial sweeps: one from each --radial-placement, else one from --placement.
    hm::net::CalibrationRequest request;
    for (const QString &text : parser.values(radialOpt)) {
        auto p = parsePlacement(text, *field, "--radial-placement", error);
        if (!p)
            return usage(kCmd, error);
        request.radial_spots.push_back({str(text), *p});
    }
    if (int(request.radial_spots.size()) > kMaxRadialSweepSpots)
        return usage(kCmd, QStringLiteral("at most %1 --radial-placement").arg(kMaxRadialSweepSpots));
    if (parser.isSet(configOpt)) {
        auto c = hm::RobotConfig::read(str(parser.value(configOpt)));
        if (!c)
            return fail(kCmd, qstr(c.message()));
        request.existing = *c;
    }
    const bool quiet = parser.isSet(quietOpt);
    // The image set: --save-set, else a temporary folder that is kept (its path is reported).
    QString set_dir = parser.value(saveOpt);
    if (set_dir.isEmpty()) {
        QTemporaryDir tmp(QDir::tempPath() + "/hm-calibrate-XXXXXX");
        if (!tmp.isValid())
            return fail(kCmd, "cannot create a temporary folder for the image set: " + tmp.errorString());
        tmp.setAutoRemove(false);
        set_dir = tmp.path();
    }
    request.field_preset = str(parser.value(fieldOpt));
    request.station = {str(parser.value(placementOpt)), *nominal};
    request.extra = extra;
    request.pitch_step_rad = hm::degToRad(step_deg);
    request.set_dir = str(set_dir);
    request.overwrite = parser.isSet(overwriteOpt);
    request.tool_version = HM_VERSION;
    request.timeout_ms = kConnectTimeoutMs;

    // The session reports on stderr as calibrate always did: notes, a progress line per step.
    hm::net::CalibrationObserver observer;
    observer.note = [quiet](const std::string &line) {
        if (!quiet)
            std::fprintf(stderr, "calibrate: %s\n", line.c_str());
    };
    std::unique_ptr<Progress> progress;
    std::string progress_label;
    observer.progress = [&](const std::string &label, int done, int total) {
        if (!progress || label != progress_label) {
            progress = std::make_unique<Progress>(qstr("calibrate: " + label), quiet);
            progress_label = label;
        }
        progress->update(done, total);
    };
    observer.stepFinished = [&](const std::string &label) {
        if (!progress || label != progress_label) // a step without shots still ends its line
            progress = std::make_unique<Progress>(qstr("calibrate: " + label), quiet);
        progress->finish();
        progress.reset();
    };
    // A real robot is put down by hand while calibrate waits at the terminal.
    observer.putDownByHand = [](const hm::Placement &at, const std::string &label) -> hm::Status {
        std::fprintf(stderr, "calibrate: put the robot down at %s (field frame) for the %s, then press Enter ",
                     hm::placementArgument(at).c_str(), label.c_str());
        std::fflush(stderr);
        std::string line;
        if (!std::getline(std::cin, line))
            return hm::Status(hm::makeError("no answer on the terminal; the robot was not moved"));
        return {};
    };

    hm::net::RobotClient client;
    hm::net::CalibrationSession session(client, request, observer);
    hm::Status st = session.connect(host, port);
    if (!st)
        return fail(kCmd, qstr(st.message()));
    if (session.needsHandPlacement() && !isatty(fileno(stdin)))
        return fail(kCmd, QStringLiteral("%1: robot %2 has to be moved by hand between the sweeps, "
                                         "and calibrate has no terminal to wait at; run it at a "
                                         "terminal")
                              .arg(extra ? "--extra-sweep" : "--radial-placement", session.hello().robot_id));
    for (auto step : {&hm::net::CalibrationSession::capturePitchSweep, &hm::net::CalibrationSession::captureOffset,
                      &hm::net::CalibrationSession::captureExtraSweep,
                      &hm::net::CalibrationSession::captureRadialSweeps,
                      &hm::net::CalibrationSession::finishCapture}) {
        st = (session.*step)();
        if (!st)
            return fail(kCmd, qstr(st.message()));
    }
    client.disconnectFromRobot();
    auto fitted = session.fit();
    if (!fitted)
        return fail(kCmd, qstr(fitted.message()));
    hm::net::CalibrationOutcome &outcome = *fitted;
    hm::ExtrinsicCalibration *cal = &outcome.extrinsic;
    const hm::Status saved = cal->config.write(str(parser.value(outOpt)));
    if (!saved)
        return fail(kCmd, qstr(saved.message()));
    const auto count = [&](hm::Purpose p) { return outcome.frames.count(p) ? outcome.frames.at(p) : 0; };
    const auto &spots = outcome.radial_spots;
    const QString extra_dir = qstr(outcome.extra_dir);
    const int extra_frames = outcome.extra_frames;
    const auto &live_offset = outcome.live_offset;
    const hm::net::Hello *hello = &outcome.hello;
    QJsonObject intrinsic;
    intrinsic["radial_frames"] = count(hm::Purpose::RadialSweep);
    intrinsic["status"] = qstr(outcome.intrinsic_status);
    if (!outcome.intrinsic_reason.empty())
        intrinsic["reason"] = qstr(outcome.intrinsic_reason);

    if (parser.isSet(jsonOpt)) {
        QJsonObject o = extrinsicCalibrationJson(*cal);
        o["config"] = parser.value(outOpt);
        o["image_set"] = set_dir;
        o["robot"] = QStringLiteral("%1:%2").arg(host).arg(port);
        o["robot_id"] = hello->robot_id;
        QJsonObject frames;
        frames["pitch_sweep"] = count(hm::Purpose::PitchSweep);
        frames["offset"] = count(hm::Purpose::Offset);
        frames["radial_sweep"] = count(hm::Purpose::RadialSweep);
        o["frames"] = frames;
        o["pitch_step_deg"] = step_deg;
        o["intrinsic"] = intrinsic;
        QJsonArray radial_placements;
        for (const hm::net::CalibrationRequest::Spot &spot : spots) {
            const QJsonObject rp = placementJson(spot.placement);
            if (radial_placements.isEmpty())
                o["radial_placement"] = rp; // the first, as before there could be more
            radial_placements.append(rp);
        }
        o["radial_placements"] = radial_placements;
        if (extra) {
            QJsonObject e;
            e["image_set"] = extra_dir;
            e["frames"] = extra_frames;
            e["placement"] = placementJson(*extra);
            if (cal->fit.placements.size() > 1)
                e["fitted_placement"] = placementJson(cal->fit.placements[1]);
            o["extra_sweep"] = e;
        }
        if (live_offset) {
            // The loop's own estimate, with the nominal placement and no profile (the written
            // offset is re-measured from the same views with the fitted ones).
            QJsonObject loop;
            loop["iterations_bottom"] = live_offset->loop_iterations_bottom;
            loop["iterations_top"] = live_offset->loop_iterations_top;
            loop["samples"] = live_offset->usedSamples();
            loop["pitch_deg"] = hm::radToDeg(live_offset->pitch_rad);
            loop["yaw_deg"] = hm::radToDeg(live_offset->yaw_rad);
            o["closed_loop"] = loop;
        }
        printJson(o);
    } else {
        std::printf("wrote %s (frames in %s)\n", qPrintable(parser.value(outOpt)), qPrintable(set_dir));
        std::printf("frames: %d pitch sweep, %d offset, %d radial sweep (%d sweep%s); intrinsic fit %s\n",
                    count(hm::Purpose::PitchSweep), count(hm::Purpose::Offset),
                    count(hm::Purpose::RadialSweep), int(spots.size()),
                    spots.size() == 1 ? "" : "s",
                    qPrintable(intrinsic["status"].toString()));
        if (extra)
            std::printf("extra pitch sweep: %d frames from %s in %s\n", extra_frames,
                        hm::placementArgument(*extra).c_str(), qPrintable(extra_dir));
        printExtrinsicSummary(*cal);
    }
    return kOk;
}

} // namespace hmcli
