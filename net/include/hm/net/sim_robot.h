#pragma once

#include "hm/core/field_model.h"
#include "hm/core/head_aiming.h"
#include "hm/core/sim_truth.h"
#include "hm/net/messages.h"

#include <QElapsedTimer>
#include <QObject>
#include <QTimer>

#include <opencv2/core/mat.hpp>

#include <array>
#include <condition_variable>
#include <deque>
#include <memory>
#include <mutex>
#include <optional>
#include <random>
#include <thread>

namespace hm::net {

/// Seconds of the monotonic clock (CLOCK_MONOTONIC): the robot protocol's timestamp_s. Two
/// processes on one machine share it, which the latency benchmark relies on.
double monotonicSeconds();

/// One rendered picture of a camera at one head position.
struct SimFrame {
    CameraId camera = CameraId::Top;
    HeadAngles servo_reading;  ///< noiseless sensor reading the picture was rendered at
    double capture_s = 0.0;    ///< monotonicSeconds() when the head was sampled
    std::uint32_t scene = 0;   ///< the robot's placement generation it shows (SimRobot::place)
    int width = 0;
    int height = 0;
    QByteArray yuyv;
    cv::Mat bgr;
    mutable QByteArray jpeg;   ///< encoded on first use (main thread only)
};

/// The simulated robot behind hm-robot-sim: a head that moves like a servo and two cameras
/// rendered from the truth on worker threads (one per camera, the renderer is single-threaded).
///
/// The head: a commanded target (sensor readings) is approached at a limited speed, then settles
/// exponentially (time constant 50 ms) until it is within 1e-4 rad, when the command counts as
/// settled. The picture is rendered at the servo's noiseless reading, which the truth's pitch
/// error profile turns into the true joint angles (SimTruth::trueAngles); every reading the
/// robot reports carries the truth's encoder noise on top.
///
/// Frames: rendering costs far more than 1/30 s (docs/benchmarks.md), so while the head stands
/// still the robot keeps up to `noise_variants` renders (different sensor noise) of the current
/// position and serves them in turn; each served frame gets fresh reading noise and the time it
/// was served. Moving the head invalidates them. noise_variants = 0 renders every frame afresh.
/// While the head moves, a stream is served like a camera delivers: the newest finished render
/// (at most one render period old, with its own readings and capture time), the next render
/// already running.
class SimRobot : public QObject
{
    Q_OBJECT
public:
    struct Options {
        int noise_variants = 8;
        double max_speed_rad_s = 2.0; ///< the servo's own speed limit
        double settle_time_constant_s = 0.05;
        int jpeg_quality = 90;
        std::uint64_t seed = 1;       ///< noise of renders and readings
        HeadAngles initial_head{0.0, 0.0};
    };

    SimRobot(SimTruth truth, FieldModel field, Options options, QObject *parent = nullptr);
    ~SimRobot() override;

    const SimTruth &truth() const { return *m_truth; }
    Hello hello() const;

    /// Puts the robot down where it is told it stands (a nominal placement): the truth's
    /// put-down error, nominal to true in the robot's own frame, comes along, as it would with a
    /// person placing it. Renders of the old spot in flight are dropped, never served.
    void place(const Placement &nominal);

    /// Starts moving; refuses targets outside HeadLimits (OutOfRange) with a reason.
    std::optional<ErrorMessage> commandHead(const HeadCommand &command);
    HeadState headState();
    /// Noiseless servo position (tests and the renderer's input).
    HeadAngles servoReading() const { return m_servo; }

    /// A frame of the current head position when one is ready, rotating through the variants.
    std::shared_ptr<const SimFrame> cachedFrame(CameraId camera);
    /// The newest finished render of the camera, at whatever head position it was taken (its
    /// readings and capture time travel with it); null before the first.
    std::shared_ptr<const SimFrame> latestFrame(CameraId camera);
    /// Asks for a fresh frame at the current head position; frameRendered follows.
    void requestRender(CameraId camera);
    /// Whether the frame is of the position the head holds, settled.
    bool showsCurrentPosition(const SimFrame &frame) const;
    /// When the frame was taken as the wire reports it: now for a picture of the position the
    /// head still holds, else the moment its render started.
    double captureTime(const SimFrame &frame) const;
    /// Turns a frame into the wire message: format conversion, fresh reading noise, timestamp.
    Image makeImage(const SimFrame &frame, ImageFormat format, std::uint32_t request_id);

signals:
    void frameRendered(hm::CameraId camera, std::shared_ptr<const hm::net::SimFrame> frame);
    void headSettled(const hm::net::HeadState &state);

private:
    struct Job {
        HeadAngles reading;
        std::uint64_t seed = 0;
        double capture_s = 0.0;
        std::shared_ptr<const SimTruth> truth; ///< the scene at the job's start
        std::uint32_t scene = 0;
    };
    struct Worker {
        std::thread thread;
        std::mutex mutex;
        std::condition_variable wake;
        std::optional<Job> job;
        bool stop = false;
        bool busy = false;                  ///< main thread's view: a job is out
        bool again = false;                 ///< requested while busy
        std::deque<std::shared_ptr<const SimFrame>> cache; ///< variants of the current position
        std::shared_ptr<const SimFrame> latest;             ///< newest render, any position
        std::size_t next = 0;
        std::uint32_t sequence = 0;
    };

    void step();
    void startJob(CameraId camera);
    void workerLoop(CameraId camera);
    void onRendered(CameraId camera, std::shared_ptr<const SimFrame> frame);
    HeadAngles noisy(const HeadAngles &reading);
    Worker &worker(CameraId camera) { return *m_workers[camera == CameraId::Top ? 0 : 1]; }

    std::shared_ptr<const SimTruth> m_truth; ///< replaced, never changed, by place()
    std::uint32_t m_scene = 0;
    FieldModel m_field;
    Options m_options;
    HeadLimits m_limits;
    HeadAngles m_servo;
    HeadAngles m_target;
    double m_speed_rad_s = 0.0;
    std::uint32_t m_command_id = 0;
    bool m_settled = true;
    QTimer m_servoTimer;
    QElapsedTimer m_stepClock;
    std::mt19937_64 m_rng;
    std::uint64_t m_renderSeed;
    std::array<std::unique_ptr<Worker>, 2> m_workers;
};

} // namespace hm::net
