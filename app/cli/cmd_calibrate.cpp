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
// the first); every frame is saved with the
// robot's readings and placement into one image set, which is then fitted exactly as
// `fit intrinsic` and `fit extrinsic` would fit it.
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
#include "hm/net/link_camera_head.h"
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

// One radial sweep: where the robot stands for it, as given, and the planned shots.
struct RadialSweepSpot {
    QString text;
    hm::Placement placement;
    std::vector<hm::PlannedShot> shots;
};

bool samePlace(const hm::Placement &a, const hm::Placement &b)
{
    return a.x_mm == b.x_mm && a.y_mm == b.y_mm && a.heading_rad == b.heading_rad;
}

// Saves every frame it is shown into the image set, as the purpose currently being captured.
class SetRecorder
{
public:
    SetRecorder(hm::ImageSetWriter &writer, const hm::Placement &nominal, std::string robot_id)
        : m_writer(writer), m_nominal(nominal), m_robotId(std::move(robot_id))
    {
    }
    void setPurpose(hm::Purpose purpose) { m_purpose = purpose; }
    void setPlacement(const hm::Placement &nominal) { m_nominal = nominal; }
    void record(const hm::net::Image &image)
    {
        if (!m_status)
            return;
        auto yuyv = hm::net::imageToYuyv(image);
        if (!yuyv) {
            m_status = hm::Status(yuyv.error());
            return;
        }
        hm::FrameInfo info;
        info.camera = image.camera;
        info.head = image.head; // the robot's readings, encoder noise included
        info.camera_height_mm = image.camera_height_mm;
        info.timestamp_s = image.timestamp_s;
        info.robot_id = m_robotId;
        info.placement = hm::FramePlacement{m_nominal, hm::PlacementKind::Nominal};
        info.purpose = m_purpose;
        info.format = hm::ImageFormat::Yuyv;
        m_status = m_writer.addFrame(info, *yuyv);
        if (m_status)
            ++m_counts[m_purpose];
    }
    const hm::Status &status() const { return m_status; }
    int count(hm::Purpose purpose) const
    {
        auto it = m_counts.find(purpose);
        return it == m_counts.end() ? 0 : it->second;
    }

private:
    hm::ImageSetWriter &m_writer;
    hm::Placement m_nominal;
    std::string m_robotId;
    hm::Purpose m_purpose = hm::Purpose::Free;
    hm::Status m_status;
    std::map<hm::Purpose, int> m_counts;
};

// Drives the head through the shots and grabs each; the recorder sees every frame. Shots with the
// same head angles are taken one after the other so the head moves once for both cameras.
hm::Status captureShots(hm::net::LinkCameraHead &head, std::vector<hm::PlannedShot> shots,
                        const SetRecorder &recorder, const QString &label, bool quiet)
{
    std::stable_sort(shots.begin(), shots.end(), [](const hm::PlannedShot &a, const hm::PlannedShot &b) {
        if (a.command.yaw_rad != b.command.yaw_rad)
            return a.command.yaw_rad < b.command.yaw_rad;
        return a.command.pitch_rad < b.command.pitch_rad;
    });
    Progress progress(label, quiet);
    const int total = int(shots.size());
    for (int i = 0; i < total; ++i) {
        const hm::PlannedShot &shot = shots[std::size_t(i)];
        auto moved = head.moveHead(shot.command);
        if (!moved)
            return hm::Status(moved.error());
        auto grab = head.grab(shot.camera);
        if (!grab)
            return hm::Status(grab.error());
        if (!recorder.status())
            return recorder.status();
        progress.update(i + 1, total);
    }
    progress.finish();
    return {};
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
    std::vector<RadialSweepSpot> spots;
    for (const QString &text : parser.values(radialOpt)) {
        auto p = parsePlacement(text, *field, "--radial-placement", error);
        if (!p)
            return usage(kCmd, error);
        spots.push_back({text, *p, {}});
    }
    if (int(spots.size()) > kMaxRadialSweepSpots)
        return usage(kCmd, QStringLiteral("at most %1 --radial-placement").arg(kMaxRadialSweepSpots));
    const bool given_spots = !spots.empty();
    if (!given_spots)
        spots.push_back({parser.value(placementOpt), *nominal, {}});
    std::optional<hm::RobotConfig> existing;
    if (parser.isSet(configOpt)) {
        auto c = hm::RobotConfig::read(str(parser.value(configOpt)));
        if (!c)
            return fail(kCmd, qstr(c.message()));
        existing = *c;
    }
    const bool quiet = parser.isSet(quietOpt);
    auto note = [quiet](const QString &line) {
        if (!quiet)
            std::fprintf(stderr, "calibrate: %s\n", qPrintable(line));
    };
    std::vector<std::string> warnings;

    hm::net::RobotClient client;
    client.connectToRobot(host, port);
    hm::net::RobotLink link(client);
    auto hello = link.waitConnected(kConnectTimeoutMs);
    if (!hello)
        return fail(kCmd, QStringLiteral("robot %1:%2: %3").arg(host).arg(port).arg(qstr(hello.message())));
    const std::string robot_id = str(hello->robot_id);
    hm::Intrinsics size[2]; // [0] top, [1] bottom; 640x480 unless the robot says otherwise
    for (hm::Intrinsics &s : size) {
        s.width = 640;
        s.height = 480;
    }
    for (const hm::net::CameraInfo &c : hello->cameras) {
        hm::Intrinsics &s = size[c.camera == hm::CameraId::Top ? 0 : 1];
        s.width = c.width;
        s.height = c.height;
    }
    // The image set: --save-set, else a temporary folder that is kept (its path is reported).
    QString set_dir = parser.value(saveOpt);
    if (set_dir.isEmpty()) {
        QTemporaryDir tmp(QDir::tempPath() + "/hm-calibrate-XXXXXX");
        if (!tmp.isValid())
            return fail(kCmd, "cannot create a temporary folder for the image set: " + tmp.errorString());
        tmp.setAutoRemove(false);
        set_dir = tmp.path();
    }

    note(QStringLiteral("connected to %1 (%2:%3); frames go to %4")
             .arg(hello->robot_id, host).arg(port).arg(set_dir));

    const hm::HeadGeometry geometry = hm::HeadGeometry::naoNominal();
    // A station with few lines in view fits a wrong profile with small errors: say so before the
    // sweep (the fit's warnings repeat it).
    if (auto poor = hm::poorSweepStation(*field, geometry,
                                         hm::naoV6NominalIntrinsics(size[1].width, size[1].height),
                                         *nominal))
        note(qstr(*poor));
    hm::CapturePlanOptions plan_options;
    plan_options.pitch_step_rad = hm::degToRad(step_deg);
    auto sweep = hm::planCapture(hm::Plan::PitchSweep, *field, *nominal, geometry, size[0], size[1],
                                 plan_options);
    if (!sweep)
        return fail(kCmd, qstr(sweep.message()));
    std::vector<hm::PlannedShot> extra_sweep;
    if (extra) {
        auto planned = hm::planCapture(hm::Plan::PitchSweep, *field, *extra, geometry, size[0], size[1],
                                       plan_options);
        if (!planned)
            return fail(kCmd, "--extra-sweep: " + qstr(planned.message()));
        extra_sweep = std::move(*planned);
    } else {
        // The offset is read against the bottom profile where the top camera centres the mark:
        // say so when this station's bottom camera sees no line there.
        const hm::Intrinsics bottom = hm::naoV6NominalIntrinsics(size[1].width, size[1].height);
        if (auto second = hm::adviseOffsetSweep(*field, geometry, bottom,
                                                hm::adviseSweepAt(*field, geometry, bottom, *nominal))) {
            const std::string where = hm::placementArgument(second->placement);
            note(qstr("the bottom camera sees no line where the top camera centres the offset's "
                      "mark from here, so the offset rests on the bottom profile extrapolated; "
                      "--extra-sweep=" + where + " sweeps a station whose bottom camera does"));
            warnings.push_back("the offset rests on the bottom profile extrapolated (no line under "
                               "the bottom camera where the top camera centres the mark); "
                               "--extra-sweep=" + where + " would carry it");
        }
    }
    bool move_for_radial = false;
    for (RadialSweepSpot &spot : spots) {
        auto plan = hm::planCapture(hm::Plan::RadialSweep, *field, spot.placement, geometry, size[0], size[1]);
        if (plan) {
            spot.shots = std::move(*plan);
            move_for_radial = move_for_radial || !samePlace(spot.placement, *nominal);
            continue;
        }
        if (given_spots)
            return fail(kCmd, "--radial-placement " + spot.text + ": " + qstr(plan.message()));
        std::string hint;
        if (auto s = hm::suggestRadialPlacement(*field, *nominal, geometry, size[0], size[1]))
            hint = "; for a lens calibration give --radial-placement " + hm::placementArgument(*s);
        warnings.push_back(plan.message() + ": radial sweep skipped, the lens of --config (else "
                                            "the nominal Nao V6 lens) is used" + hint);
        spots.clear(); // the one spot, --placement's
        break;
    }
    const bool can_place = (hello->capabilities & hm::net::CapPlace) != 0;
    if ((move_for_radial || extra) && !can_place && !isatty(fileno(stdin)))
        return fail(kCmd, QStringLiteral("%1: robot %2 has to be moved by hand between the sweeps, "
                                         "and calibrate has no terminal to wait at; run it at a "
                                         "terminal")
                              .arg(extra ? "--extra-sweep" : "--radial-placement", hello->robot_id));

    auto writer = hm::ImageSetWriter::create(str(set_dir), str(parser.value(fieldOpt)), robot_id,
                                             parser.isSet(overwriteOpt));
    if (!writer)
        return fail(kCmd, qstr(writer.message()));
    SetRecorder recorder(*writer, *nominal, robot_id);
    hm::net::LinkCameraHead head(link);
    // Every frame goes into the set being captured: the main one, or the extra sweep's.
    SetRecorder *capturing = &recorder;
    head.setFrameObserver([&capturing](const hm::net::Image &image, const cv::Mat &) { capturing->record(image); });

    // 1. Pitch sweep.
    recorder.setPurpose(hm::Purpose::PitchSweep);
    hm::Status st = captureShots(head, *sweep, recorder, "calibrate: pitch sweep", quiet);
    if (!st)
        return fail(kCmd, "pitch sweep: " + qstr(st.message()));

    // 2. Top/bottom offset: the closed loop on the mark ahead; every view it takes is saved, so the
    //    fit below measures the offset from them with the refined placement and profile.
    recorder.setPurpose(hm::Purpose::Offset);
    hm::OffsetModel loop_model;
    loop_model.nominal = geometry;
    loop_model.top_lens = hm::configuredLens(existing ? &*existing : nullptr, hm::CameraId::Top, size[0].width, size[0].height);
    loop_model.bottom_lens = hm::configuredLens(existing ? &*existing : nullptr, hm::CameraId::Bottom, size[1].width, size[1].height);
    loop_model.placement = *nominal;
    std::optional<hm::OffsetResult> live_offset;
    const auto mark = hm::offsetTargetMark(*field, *nominal);
    if (!mark) {
        warnings.push_back("no field mark 1-3.5 m ahead of the placement: the top/bottom offset comes "
                           "from the sweep alone");
    } else {
        note(QStringLiteral("centring the mark at (%1, %2) mm in each camera")
                 .arg(mark->x(), 0, 'f', 0).arg(mark->y(), 0, 'f', 0));
        auto loop = hm::centreAndMeasureOffset(head, *field, loop_model, *mark);
        if (!recorder.status())
            return fail(kCmd, "offset: " + qstr(recorder.status().message()));
        if (loop) {
            live_offset = *loop;
        } else {
            // The loop lost the mark (or did not converge): take the planned views around it
            // instead; the fit centres them virtually.
            warnings.push_back("closed loop: " + loop.message() + "; the planned offset views were "
                                                                  "taken instead");
            auto planned = hm::planCapture(hm::Plan::Offset, *field, *nominal, geometry, size[0], size[1]);
            if (planned) {
                st = captureShots(head, *planned, recorder, "calibrate: offset views", quiet);
                if (!st)
                    return fail(kCmd, "offset: " + qstr(st.message()));
            }
        }
    }

    // 4. Radial sweeps of an L corner, for the intrinsic fit; the robot is put down for each
    //    first when it has to stand elsewhere. Every frame records where, so the fit tells the
    //    sweeps apart.
    hm::Placement standing = *nominal;
    // Puts the robot down at `at` for `label`: over the link where the robot can be placed (the
    // simulator), else by hand while calibrate waits at the terminal.
    auto putDown = [&](const hm::Placement &at, const QString &label) -> hm::Status {
        if (samePlace(at, standing))
            return {};
        const std::string where = hm::placementArgument(at);
        if (can_place) {
            note(QStringLiteral("putting the robot down at %1 for the %2").arg(qstr(where), label));
            const hm::Status placed = link.placeRobot(at, kConnectTimeoutMs);
            if (!placed)
                return placed;
        } else {
            std::fprintf(stderr, "calibrate: put the robot down at %s (field frame) for the %s, "
                                 "then press Enter ",
                         where.c_str(), qPrintable(label));
            std::fflush(stderr);
            std::string line;
            if (!std::getline(std::cin, line))
                return hm::Status(hm::makeError("no answer on the terminal; the robot was not moved"));
        }
        standing = at;
        return {};
    };

    // 3. The extra pitch sweep, into a second image set: the fit takes one station per set.
    QString extra_dir;
    int extra_frames = 0;
    if (extra) {
        extra_dir = set_dir + "-extra-sweep";
        auto extra_writer = hm::ImageSetWriter::create(str(extra_dir), str(parser.value(fieldOpt)), robot_id,
                                                       parser.isSet(overwriteOpt));
        if (!extra_writer)
            return fail(kCmd, "--extra-sweep: " + qstr(extra_writer.message()));
        st = putDown(*extra, QStringLiteral("extra pitch sweep"));
        if (!st)
            return fail(kCmd, "extra pitch sweep: " + qstr(st.message()));
        SetRecorder extra_recorder(*extra_writer, *extra, robot_id);
        extra_recorder.setPurpose(hm::Purpose::PitchSweep);
        capturing = &extra_recorder;
        st = captureShots(head, extra_sweep, extra_recorder, "calibrate: extra pitch sweep", quiet);
        capturing = &recorder;
        if (!st)
            return fail(kCmd, "extra pitch sweep: " + qstr(st.message()));
        auto finished = extra_writer->finish();
        if (!finished)
            return fail(kCmd, "extra pitch sweep: " + qstr(finished.message()));
        extra_frames = extra_recorder.count(hm::Purpose::PitchSweep);
        recorder.setPlacement(standing);
    }

    for (std::size_t i = 0; i < spots.size(); ++i) {
        const RadialSweepSpot &spot = spots[i];
        const QString label = spots.size() == 1 ? QStringLiteral("radial sweep")
                                                : QStringLiteral("radial sweep %1 of %2").arg(i + 1).arg(spots.size());
        if (!samePlace(spot.placement, standing)) {
            st = putDown(spot.placement, label);
            if (!st)
                return fail(kCmd, label + ": " + qstr(st.message()));
            recorder.setPlacement(standing);
        }
        recorder.setPurpose(hm::Purpose::RadialSweep);
        st = captureShots(head, spot.shots, recorder, "calibrate: " + label, quiet);
        if (!st)
            return fail(kCmd, label + ": " + qstr(st.message()));
    }
    auto set = writer->finish();
    if (!set)
        return fail(kCmd, qstr(set.message()));
    client.disconnectFromRobot();

    // 5. The fits, from the saved set: intrinsic first (its lens turns pixels into angles), then
    //    extrinsic.
    std::optional<hm::RobotConfig> lens_config = existing;
    QJsonObject intrinsic;
    intrinsic["radial_frames"] = recorder.count(hm::Purpose::RadialSweep);
    if (recorder.count(hm::Purpose::RadialSweep) > 0) {
        Progress progress("calibrate: fit intrinsic", quiet);
        auto in = hm::calibrateIntrinsics({str(set_dir)}, existing,
                                          [&](int done, int total) { progress.update(done, total); });
        progress.finish();
        if (in) {
            lens_config = in->config;
            intrinsic["status"] = "fitted";
            for (const std::string &p : in->problems)
                warnings.push_back("intrinsic: " + p);
        } else {
            intrinsic["status"] = "failed";
            intrinsic["reason"] = qstr(in.message());
            warnings.push_back("intrinsic fit failed (" + in.message() + "): the lens of --config (else "
                                                                          "the nominal lens) is used");
        }
    } else {
        intrinsic["status"] = "skipped";
    }

    hm::ExtrinsicRunOptions options;
    options.tool_version = HM_VERSION;
    Progress progress("calibrate: fit extrinsic", quiet);
    options.progress = [&progress](const std::string &, int done, int total) { progress.update(done, total); };
    std::vector<std::string> fit_sets = {str(set_dir)};
    if (extra)
        fit_sets.push_back(str(extra_dir));
    auto cal = hm::calibrateExtrinsicFromSets(fit_sets, lens_config ? &*lens_config : nullptr, options);
    progress.finish();
    if (!cal)
        return fail(kCmd, "fit (image set " + set_dir + " kept): " + qstr(cal.message()));
    const hm::Status saved = cal->config.write(str(parser.value(outOpt)));
    if (!saved)
        return fail(kCmd, qstr(saved.message()));
    cal->warnings.insert(cal->warnings.begin(), warnings.begin(), warnings.end());

    if (parser.isSet(jsonOpt)) {
        QJsonObject o = extrinsicCalibrationJson(*cal);
        o["config"] = parser.value(outOpt);
        o["image_set"] = set_dir;
        o["robot"] = QStringLiteral("%1:%2").arg(host).arg(port);
        o["robot_id"] = hello->robot_id;
        QJsonObject frames;
        frames["pitch_sweep"] = recorder.count(hm::Purpose::PitchSweep);
        frames["offset"] = recorder.count(hm::Purpose::Offset);
        frames["radial_sweep"] = recorder.count(hm::Purpose::RadialSweep);
        o["frames"] = frames;
        o["pitch_step_deg"] = step_deg;
        o["intrinsic"] = intrinsic;
        QJsonArray radial_placements;
        for (const RadialSweepSpot &spot : spots) {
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
                    recorder.count(hm::Purpose::PitchSweep), recorder.count(hm::Purpose::Offset),
                    recorder.count(hm::Purpose::RadialSweep), int(spots.size()),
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
