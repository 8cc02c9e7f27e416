#pragma once

#include "hm/core/camera_offset.h"
#include "hm/core/capture_plan.h"
#include "hm/core/extrinsic_calibration.h"
#include "hm/core/field_model.h"
#include "hm/core/imageset.h"
#include "hm/core/radial_sweep.h"
#include "hm/core/result.h"
#include "hm/core/robot_config.h"
#include "hm/net/robot_client.h"

#include <functional>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

namespace hm::net {

class LinkCameraHead;

/// What to calibrate and how (hmanager-cli calibrate's options, parsed).
struct CalibrationRequest {
    struct Spot {
        std::string text; ///< as the user gave it, for messages
        hm::Placement placement;
    };
    std::string field_preset = "spl2012";
    Spot station;                       ///< where the robot is put down for the pitch sweep
    std::optional<hm::Placement> extra; ///< a second pitch-sweep station (--extra-sweep)
    /// Spots for the radial sweeps; empty: one sweep from the station, skipped when no L corner
    /// is in reach from there.
    std::vector<Spot> radial_spots;
    double pitch_step_rad = 0.5 * 3.14159265358979323846 / 180.0;
    std::optional<hm::RobotConfig> existing; ///< its lenses turn pixels into angles, its rest is kept
    std::string set_dir;                     ///< the image set the frames go to
    bool overwrite = false;
    std::string tool_version;
    int timeout_ms = 15000;
};

/// What the session tells its front end while it works. Every member may be left empty.
struct CalibrationObserver {
    /// A line for the user ("centring the mark at (1200, 0) mm in each camera").
    std::function<void(const std::string &line)> note;
    /// Progress of a step: its label ("pitch sweep", "radial sweep 1 of 2", "fit intrinsic"),
    /// shots or fit stages done of total.
    std::function<void(const std::string &label, int done, int total)> progress;
    /// A step's progress is over.
    std::function<void(const std::string &label)> stepFinished;
    /// A robot that cannot be put down over the link (a real one) is carried by a person: return
    /// once it stands there, or an error (nobody to ask, cancelled).
    std::function<hm::Status(const hm::Placement &at, const std::string &label)> putDownByHand;
    /// Every frame captured, as it arrives (the live view), with its picture.
    std::function<void(const Image &image, const cv::Mat &bgr)> frame;
    /// Asked between shots: true stops the capture; the frames so far stay a valid set.
    std::function<bool()> cancelled;
};

/// Everything a calibration produced, for the front ends to show.
struct CalibrationOutcome {
    Hello hello;
    std::string set_dir;
    std::string extra_dir; ///< the extra sweep's set, when there was one
    std::map<hm::Purpose, int> frames;
    int extra_frames = 0;
    std::vector<CalibrationRequest::Spot> radial_spots; ///< the radial sweeps taken
    std::optional<hm::OffsetResult> live_offset;        ///< the closed loop's own estimate
    std::string intrinsic_status = "skipped";           ///< fitted, failed, skipped
    std::string intrinsic_reason;
    std::optional<hm::IntrinsicCalibration> intrinsic;
    hm::ExtrinsicCalibration extrinsic; ///< its warnings begin with the capture's
};

/// The fits of a calibration from saved image sets, as `fit intrinsic` then `fit extrinsic` fit
/// them: the lens from the radial-sweep frames of `set_dir` (when it has any), then the profile,
/// placement and offset through it; `extra_dir` (may be empty) is a second pitch-sweep station.
/// `outcome` carries what the capture knew (frames, spots) and gets the fits; `warnings` go
/// first in the extrinsic result's.
hm::Status fitCalibrationSets(const std::string &set_dir, const std::string &extra_dir,
                              const std::optional<hm::RobotConfig> &existing, const std::string &tool_version,
                              const CalibrationObserver &observer, std::vector<std::string> warnings,
                              CalibrationOutcome &outcome);

/// One calibration of a live robot (what `hmanager-cli calibrate` runs; docs/extrinsic.md): the
/// pitch sweep with the head driven over the robot protocol, the top/bottom offset by closed-loop
/// centring of a field mark, an optional second sweep station, the radial sweeps of an L corner
/// (the robot put down for each: over the link where it can be, by a person otherwise), every
/// frame recorded into one image set; then the fits from that set, exactly as `fit intrinsic` and
/// `fit extrinsic` fit it. The steps run one after the other through run(), or one at a time so
/// that a front end can show each; the session blocks its thread (RobotLink's event loop), so a
/// GUI runs it on a worker thread with a RobotClient of that thread.
///
/// A capture that fails or is cancelled closes the image set with the frames taken so far (a
/// valid set) and writes no configuration: nothing is half-written.
class CalibrationSession
{
public:
    CalibrationSession(RobotClient &client, CalibrationRequest request, CalibrationObserver observer = {});
    ~CalibrationSession();

    /// Connects, reads the cameras' sizes, loads the field and plans every sweep.
    hm::Status connect(const QString &host, quint16 port);
    const Hello &hello() const { return m_outcome.hello; }
    /// Between the sweeps the robot must be carried by a person (no CapPlace).
    bool needsHandPlacement() const;
    const std::vector<hm::PlannedShot> &pitchSweepPlan() const { return m_sweep; }

    hm::Status capturePitchSweep();
    hm::Status captureOffset();
    hm::Status captureExtraSweep();
    hm::Status captureRadialSweeps();
    /// Writes the image set's manifest (after the last capture step).
    hm::Status finishCapture();
    /// The fits from the saved set; the configuration in the outcome is not written anywhere.
    hm::Result<CalibrationOutcome> fit();

    /// connect, every capture step, finishCapture, fit.
    hm::Result<CalibrationOutcome> run(const QString &host, quint16 port);

    const CalibrationOutcome &outcome() const { return m_outcome; }
    const std::vector<std::string> &warnings() const { return m_warnings; }

private:
    class Recorder;
    hm::Status captureShots(std::vector<hm::PlannedShot> shots, const std::string &label);
    hm::Status putDown(const hm::Placement &at, const std::string &label);
    /// Closes the set after a failed step and passes the failure on.
    hm::Status abandon(const std::string &step, const hm::Status &why);
    void note(const std::string &line) const;

    RobotClient &m_client;
    RobotLink m_link;
    CalibrationRequest m_request;
    CalibrationObserver m_observer;
    std::optional<hm::FieldModel> m_field;
    hm::HeadGeometry m_geometry;
    hm::Intrinsics m_size[2]; ///< [0] top, [1] bottom
    std::vector<hm::PlannedShot> m_sweep;
    std::vector<hm::PlannedShot> m_extra_sweep;
    std::vector<std::vector<hm::PlannedShot>> m_radial_shots; ///< one per m_outcome.radial_spots
    bool m_can_place = false;
    bool m_move_for_radial = false;
    hm::Placement m_standing;
    std::optional<hm::ImageSetWriter> m_writer;
    std::unique_ptr<Recorder> m_recorder;
    std::unique_ptr<Recorder> m_extra_recorder;
    Recorder *m_capturing = nullptr;
    std::unique_ptr<LinkCameraHead> m_head;
    bool m_finished = false;
    std::vector<std::string> m_warnings;
    CalibrationOutcome m_outcome;
};

} // namespace hm::net
