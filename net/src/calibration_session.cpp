#include "hm/net/calibration_session.h"

#include "hm/core/pitch_profile.h"
#include "hm/core/sweep_advice.h"
#include "hm/net/link_camera_head.h"

#include <algorithm>

namespace hm::net {

namespace {

bool samePlace(const hm::Placement &a, const hm::Placement &b)
{
    return a.x_mm == b.x_mm && a.y_mm == b.y_mm && a.heading_rad == b.heading_rad;
}

hm::Status failure(const std::string &message)
{
    return hm::Status(hm::makeError(message));
}

} // namespace

/// Saves every frame it is shown into an image set, as the purpose currently being captured.
class CalibrationSession::Recorder
{
public:
    Recorder(hm::ImageSetWriter &writer, const hm::Placement &nominal, std::string robot_id)
        : m_writer(writer), m_nominal(nominal), m_robot_id(std::move(robot_id))
    {
    }
    void setPurpose(hm::Purpose purpose) { m_purpose = purpose; }
    void setPlacement(const hm::Placement &nominal) { m_nominal = nominal; }
    void record(const Image &image)
    {
        if (!m_status)
            return;
        auto yuyv = imageToYuyv(image);
        if (!yuyv) {
            m_status = hm::Status(yuyv.error());
            return;
        }
        hm::FrameInfo info;
        info.camera = image.camera;
        info.head = image.head; // the robot's readings, encoder noise included
        info.camera_height_mm = image.camera_height_mm;
        info.timestamp_s = image.timestamp_s;
        info.robot_id = m_robot_id;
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
    const std::map<hm::Purpose, int> &counts() const { return m_counts; }

private:
    hm::ImageSetWriter &m_writer;
    hm::Placement m_nominal;
    std::string m_robot_id;
    hm::Purpose m_purpose = hm::Purpose::Free;
    hm::Status m_status;
    std::map<hm::Purpose, int> m_counts;
};

CalibrationSession::CalibrationSession(RobotClient &client, CalibrationRequest request, CalibrationObserver observer)
    : m_client(client), m_link(client), m_request(std::move(request)), m_observer(std::move(observer)),
      m_geometry(hm::HeadGeometry::naoNominal())
{
    m_outcome.set_dir = m_request.set_dir;
    for (hm::Intrinsics &s : m_size) {
        s.width = 640;
        s.height = 480;
    }
}

CalibrationSession::~CalibrationSession()
{
    // A session dropped half-way still leaves a valid set of what it captured.
    if (m_writer && !m_finished)
        (void)finishCapture();
}

void CalibrationSession::note(const std::string &line) const
{
    if (m_observer.note)
        m_observer.note(line);
}

hm::Status CalibrationSession::connect(const QString &host, quint16 port)
{
    auto field = hm::FieldModel::preset(m_request.field_preset);
    if (!field)
        return hm::Status(field.error());
    m_field = std::move(*field);
    m_client.connectToRobot(host, port);
    auto hello = m_link.waitConnected(m_request.timeout_ms);
    if (!hello)
        return failure("robot " + host.toStdString() + ":" + std::to_string(port) + ": " + hello.message());
    m_outcome.hello = *hello;
    for (const CameraInfo &c : hello->cameras) {
        hm::Intrinsics &s = m_size[c.camera == hm::CameraId::Top ? 0 : 1];
        s.width = c.width;
        s.height = c.height;
    }
    m_can_place = (hello->capabilities & CapPlace) != 0;
    const hm::Placement nominal = m_request.station.placement;
    note("connected to " + hello->robot_id.toStdString() + " (" + host.toStdString() + ":" + std::to_string(port) +
         "); frames go to " + m_request.set_dir);

    // A station with few lines in view fits a wrong profile with small errors: say so before the
    // sweep (the fit's warnings repeat it).
    if (auto poor = hm::poorSweepStation(*m_field, m_geometry,
                                         hm::naoV6NominalIntrinsics(m_size[1].width, m_size[1].height), nominal))
        note(*poor);
    hm::CapturePlanOptions plan_options;
    plan_options.pitch_step_rad = m_request.pitch_step_rad;
    auto sweep = hm::planCapture(hm::Plan::PitchSweep, *m_field, nominal, m_geometry, m_size[0], m_size[1], plan_options);
    if (!sweep)
        return hm::Status(sweep.error());
    m_sweep = std::move(*sweep);
    if (m_request.extra) {
        auto planned = hm::planCapture(hm::Plan::PitchSweep, *m_field, *m_request.extra, m_geometry, m_size[0],
                                       m_size[1], plan_options);
        if (!planned)
            return failure("--extra-sweep: " + planned.message());
        m_extra_sweep = std::move(*planned);
    } else {
        // The offset is read against the bottom profile where the top camera centres the mark:
        // say so when this station's bottom camera sees no line there.
        const hm::Intrinsics bottom = hm::naoV6NominalIntrinsics(m_size[1].width, m_size[1].height);
        if (auto second = hm::adviseOffsetSweep(*m_field, m_geometry, bottom,
                                                hm::adviseSweepAt(*m_field, m_geometry, bottom, nominal))) {
            const std::string where = hm::placementArgument(second->placement);
            note("the bottom camera sees no line where the top camera centres the offset's mark from here, so "
                 "the offset rests on the bottom profile extrapolated; --extra-sweep=" +
                 where + " sweeps a station whose bottom camera does");
            m_warnings.push_back("the offset rests on the bottom profile extrapolated (no line under the bottom "
                                 "camera where the top camera centres the mark); --extra-sweep=" +
                                 where + " would carry it");
        }
    }
    // The radial sweeps: one from each spot given, else one from the station.
    const bool given_spots = !m_request.radial_spots.empty();
    std::vector<CalibrationRequest::Spot> spots = given_spots ? m_request.radial_spots
                                                              : std::vector<CalibrationRequest::Spot>{m_request.station};
    for (const CalibrationRequest::Spot &spot : spots) {
        auto plan = hm::planCapture(hm::Plan::RadialSweep, *m_field, spot.placement, m_geometry, m_size[0], m_size[1]);
        if (plan) {
            m_radial_shots.push_back(std::move(*plan));
            m_outcome.radial_spots.push_back(spot);
            m_move_for_radial = m_move_for_radial || !samePlace(spot.placement, nominal);
            continue;
        }
        if (given_spots)
            return failure("--radial-placement " + spot.text + ": " + plan.message());
        std::string hint;
        if (auto s = hm::suggestRadialPlacement(*m_field, nominal, m_geometry, m_size[0], m_size[1]))
            hint = "; for a lens calibration give --radial-placement " + hm::placementArgument(*s);
        m_warnings.push_back(plan.message() + ": radial sweep skipped, the lens of --config (else the nominal "
                                              "Nao V6 lens) is used" + hint);
        m_radial_shots.clear(); // the one spot, the station's
        m_outcome.radial_spots.clear();
        break;
    }
    return hm::Status::success();
}

bool CalibrationSession::needsHandPlacement() const
{
    return (m_move_for_radial || m_request.extra) && !m_can_place;
}

hm::Status CalibrationSession::captureShots(std::vector<hm::PlannedShot> shots, const std::string &label)
{
    // Shots with the same head angles one after the other: the head moves once for both cameras.
    std::stable_sort(shots.begin(), shots.end(), [](const hm::PlannedShot &a, const hm::PlannedShot &b) {
        if (a.command.yaw_rad != b.command.yaw_rad)
            return a.command.yaw_rad < b.command.yaw_rad;
        return a.command.pitch_rad < b.command.pitch_rad;
    });
    const int total = int(shots.size());
    for (int i = 0; i < total; ++i) {
        if (m_observer.cancelled && m_observer.cancelled())
            return failure("cancelled");
        const hm::PlannedShot &shot = shots[std::size_t(i)];
        auto moved = m_head->moveHead(shot.command);
        if (!moved)
            return hm::Status(moved.error());
        auto grab = m_head->grab(shot.camera);
        if (!grab)
            return hm::Status(grab.error());
        if (!m_capturing->status())
            return m_capturing->status();
        if (m_observer.progress)
            m_observer.progress(label, i + 1, total);
    }
    if (m_observer.stepFinished)
        m_observer.stepFinished(label);
    return {};
}

hm::Status CalibrationSession::abandon(const std::string &step, const hm::Status &why)
{
    (void)finishCapture();
    return failure(step + ": " + why.message());
}

hm::Status CalibrationSession::capturePitchSweep()
{
    if (!m_field)
        return failure("not connected");
    const std::string robot_id = m_outcome.hello.robot_id.toStdString();
    auto writer = hm::ImageSetWriter::create(m_request.set_dir, m_request.field_preset, robot_id, m_request.overwrite);
    if (!writer)
        return hm::Status(writer.error());
    m_writer.emplace(std::move(*writer));
    m_recorder = std::make_unique<Recorder>(*m_writer, m_request.station.placement, robot_id);
    m_capturing = m_recorder.get();
    m_standing = m_request.station.placement;
    m_head = std::make_unique<LinkCameraHead>(m_link);
    // Every frame goes into the set being captured: the main one, or the extra sweep's.
    m_head->setFrameObserver([this](const Image &image, const cv::Mat &bgr) {
        m_capturing->record(image);
        if (m_observer.frame)
            m_observer.frame(image, bgr);
    });
    // A robot that can be put down over the link (a simulator) is put on the station first: it
    // may still stand where an earlier calibration's last sweep left it. A real robot stands
    // where the person put it.
    if (m_can_place) {
        const hm::Status placed = m_link.placeRobot(m_request.station.placement, m_request.timeout_ms);
        if (!placed)
            return abandon("pitch sweep", placed);
    }
    m_recorder->setPurpose(hm::Purpose::PitchSweep);
    hm::Status st = captureShots(m_sweep, "pitch sweep");
    return st ? st : abandon("pitch sweep", st);
}

hm::Status CalibrationSession::captureOffset()
{
    // The closed loop on the mark ahead; every view it takes is saved, so the fit measures the
    // offset from them with the refined placement and profile.
    m_recorder->setPurpose(hm::Purpose::Offset);
    const hm::RobotConfig *existing = m_request.existing ? &*m_request.existing : nullptr;
    hm::OffsetModel loop_model;
    loop_model.nominal = m_geometry;
    loop_model.top_lens = hm::configuredLens(existing, hm::CameraId::Top, m_size[0].width, m_size[0].height);
    loop_model.bottom_lens = hm::configuredLens(existing, hm::CameraId::Bottom, m_size[1].width, m_size[1].height);
    loop_model.placement = m_request.station.placement;
    const auto mark = hm::offsetTargetMark(*m_field, m_request.station.placement);
    if (!mark) {
        m_warnings.push_back("no field mark 1-3.5 m ahead of the placement: the top/bottom offset comes from the "
                             "sweep alone");
        return hm::Status::success();
    }
    char where[96];
    std::snprintf(where, sizeof where, "centring the mark at (%.0f, %.0f) mm in each camera", mark->x(), mark->y());
    note(where);
    if (m_observer.cancelled && m_observer.cancelled())
        return abandon("offset", failure("cancelled"));
    auto loop = hm::centreAndMeasureOffset(*m_head, *m_field, loop_model, *mark);
    if (!m_recorder->status())
        return abandon("offset", m_recorder->status());
    if (loop) {
        m_outcome.live_offset = *loop;
        return hm::Status::success();
    }
    // The loop lost the mark (or did not converge): the planned views around it instead; the
    // fit centres them virtually.
    m_warnings.push_back("closed loop: " + loop.message() + "; the planned offset views were taken instead");
    auto planned = hm::planCapture(hm::Plan::Offset, *m_field, m_request.station.placement, m_geometry, m_size[0],
                                   m_size[1]);
    if (planned) {
        hm::Status st = captureShots(*planned, "offset views");
        if (!st)
            return abandon("offset", st);
    }
    return hm::Status::success();
}

hm::Status CalibrationSession::putDown(const hm::Placement &at, const std::string &label)
{
    if (samePlace(at, m_standing))
        return {};
    if (m_can_place) {
        note("putting the robot down at " + hm::placementArgument(at) + " for the " + label);
        const hm::Status placed = m_link.placeRobot(at, m_request.timeout_ms);
        if (!placed)
            return placed;
    } else {
        if (!m_observer.putDownByHand)
            return failure("the robot has to be put down at " + hm::placementArgument(at) + " by hand for the " +
                           label + ", and nobody can be asked");
        hm::Status asked = m_observer.putDownByHand(at, label);
        if (!asked)
            return asked;
    }
    m_standing = at;
    return {};
}

hm::Status CalibrationSession::captureExtraSweep()
{
    if (!m_request.extra)
        return hm::Status::success();
    // A second image set: the fit takes one station per set.
    m_outcome.extra_dir = m_request.set_dir + "-extra-sweep";
    const std::string robot_id = m_outcome.hello.robot_id.toStdString();
    auto extra_writer = hm::ImageSetWriter::create(m_outcome.extra_dir, m_request.field_preset, robot_id,
                                                   m_request.overwrite);
    if (!extra_writer)
        return abandon("extra pitch sweep", failure("--extra-sweep: " + extra_writer.message()));
    hm::Status st = putDown(*m_request.extra, "extra pitch sweep");
    if (!st)
        return abandon("extra pitch sweep", st);
    m_extra_recorder = std::make_unique<Recorder>(*extra_writer, *m_request.extra, robot_id);
    m_extra_recorder->setPurpose(hm::Purpose::PitchSweep);
    m_capturing = m_extra_recorder.get();
    st = captureShots(m_extra_sweep, "extra pitch sweep");
    m_capturing = m_recorder.get();
    auto finished = extra_writer->finish(); // valid with what it holds, even after a failure
    m_extra_recorder.reset();
    if (!st)
        return abandon("extra pitch sweep", st);
    if (!finished)
        return abandon("extra pitch sweep", hm::Status(finished.error()));
    m_outcome.extra_frames = int(finished->frames.size());
    m_recorder->setPlacement(m_standing);
    return hm::Status::success();
}

hm::Status CalibrationSession::captureRadialSweeps()
{
    const std::size_t n = m_outcome.radial_spots.size();
    for (std::size_t i = 0; i < n; ++i) {
        const hm::Placement &at = m_outcome.radial_spots[i].placement;
        const std::string label =
            n == 1 ? "radial sweep" : "radial sweep " + std::to_string(i + 1) + " of " + std::to_string(n);
        if (!samePlace(at, m_standing)) {
            hm::Status st = putDown(at, label);
            if (!st)
                return abandon(label, st);
            m_recorder->setPlacement(m_standing);
        }
        m_recorder->setPurpose(hm::Purpose::RadialSweep);
        hm::Status st = captureShots(m_radial_shots[i], label);
        if (!st)
            return abandon(label, st);
    }
    return hm::Status::success();
}

hm::Status CalibrationSession::finishCapture()
{
    if (!m_writer)
        return failure("nothing was captured");
    if (m_finished)
        return hm::Status::success();
    m_finished = true;
    auto set = m_writer->finish();
    if (m_recorder)
        m_outcome.frames = m_recorder->counts();
    if (!set)
        return hm::Status(set.error());
    return hm::Status::success();
}

hm::Status fitCalibrationSets(const std::string &set_dir, const std::string &extra_dir,
                              const std::optional<hm::RobotConfig> &existing, const std::string &tool_version,
                              const CalibrationObserver &observer, std::vector<std::string> warnings,
                              CalibrationOutcome &outcome)
{
    auto progress = [&](const std::string &label) {
        return [&observer, label](int done, int total) {
            if (observer.progress)
                observer.progress(label, done, total);
        };
    };
    auto finished = [&](const std::string &label) {
        if (observer.stepFinished)
            observer.stepFinished(label);
    };
    if (outcome.frames.empty()) { // from a saved set: count what it holds
        auto set = hm::ImageSet::read(set_dir);
        if (!set)
            return hm::Status(set.error());
        for (const hm::FrameInfo &f : set->frames)
            ++outcome.frames[f.purpose];
        outcome.hello.robot_id = QString::fromStdString(set->robot_id);
    }
    outcome.set_dir = set_dir;
    outcome.extra_dir = extra_dir;
    // Intrinsic first (its lens turns pixels into angles), then extrinsic.
    std::optional<hm::RobotConfig> lens_config = existing;
    if (outcome.frames[hm::Purpose::RadialSweep] > 0) {
        auto in = hm::calibrateIntrinsics({set_dir}, existing, progress("fit intrinsic"));
        finished("fit intrinsic");
        if (in) {
            lens_config = in->config;
            outcome.intrinsic_status = "fitted";
            for (const std::string &p : in->problems)
                warnings.push_back("intrinsic: " + p);
            outcome.intrinsic = std::move(*in);
        } else {
            outcome.intrinsic_status = "failed";
            outcome.intrinsic_reason = in.message();
            warnings.push_back("intrinsic fit failed (" + in.message() +
                               "): the lens of --config (else the nominal lens) is used");
        }
    } else {
        outcome.intrinsic_status = "skipped";
    }

    hm::ExtrinsicRunOptions options;
    options.tool_version = tool_version;
    const auto extrinsic_progress = progress("fit extrinsic");
    options.progress = [&](const std::string &, int done, int total) { extrinsic_progress(done, total); };
    std::vector<std::string> fit_sets = {set_dir};
    if (!extra_dir.empty())
        fit_sets.push_back(extra_dir);
    auto cal = hm::calibrateExtrinsicFromSets(fit_sets, lens_config ? &*lens_config : nullptr, options);
    finished("fit extrinsic");
    if (!cal)
        return failure("fit (image set " + set_dir + " kept): " + cal.message());
    outcome.extrinsic = std::move(*cal);
    outcome.extrinsic.warnings.insert(outcome.extrinsic.warnings.begin(), warnings.begin(), warnings.end());
    return hm::Status::success();
}

hm::Result<CalibrationOutcome> CalibrationSession::fit()
{
    if (!m_finished)
        return hm::makeError("the capture is not finished");
    hm::Status st = fitCalibrationSets(m_request.set_dir, m_outcome.extra_dir, m_request.existing,
                                       m_request.tool_version, m_observer, m_warnings, m_outcome);
    if (!st)
        return hm::makeError(st.message());
    return m_outcome;
}

hm::Result<CalibrationOutcome> CalibrationSession::run(const QString &host, quint16 port)
{
    hm::Status st = connect(host, port);
    if (!st)
        return hm::makeError(st.message());
    for (auto step : {&CalibrationSession::capturePitchSweep, &CalibrationSession::captureOffset,
                      &CalibrationSession::captureExtraSweep, &CalibrationSession::captureRadialSweeps,
                      &CalibrationSession::finishCapture}) {
        st = (this->*step)();
        if (!st)
            return hm::makeError(st.message());
    }
    m_client.disconnectFromRobot();
    return fit();
}

} // namespace hm::net
