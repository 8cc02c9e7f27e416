#include "hm/net/sim_robot.h"

#include "hm/core/renderer.h"
#include "hm/core/units.h"

#include <QMetaObject>

#include <opencv2/imgcodecs.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstring>

namespace hm::net {

namespace {
constexpr double kSettledRad = 1e-4;
constexpr int kServoStepMs = 10;
} // namespace

double monotonicSeconds()
{
    using namespace std::chrono;
    return duration<double>(steady_clock::now().time_since_epoch()).count();
}

SimRobot::SimRobot(SimTruth truth, FieldModel field, Options options, QObject *parent)
    : QObject(parent), m_truth(std::make_shared<const SimTruth>(std::move(truth))), m_field(std::move(field)), m_options(options),
      m_servo(options.initial_head), m_target(options.initial_head), m_rng(options.seed),
      m_renderSeed(options.seed * 1000003u)
{
    m_servoTimer.setTimerType(Qt::PreciseTimer);
    m_servoTimer.setInterval(kServoStepMs);
    connect(&m_servoTimer, &QTimer::timeout, this, [this] { step(); });
    for (int i = 0; i < 2; ++i) {
        m_workers[std::size_t(i)] = std::make_unique<Worker>();
        const CameraId camera = i == 0 ? CameraId::Top : CameraId::Bottom;
        m_workers[std::size_t(i)]->thread = std::thread([this, camera] { workerLoop(camera); });
    }
}

SimRobot::~SimRobot()
{
    for (auto &w : m_workers) {
        {
            std::lock_guard<std::mutex> lock(w->mutex);
            w->stop = true;
        }
        w->wake.notify_all();
        w->thread.join();
    }
}

Hello SimRobot::hello() const
{
    Hello h;
    h.robot_id = QString::fromStdString(m_truth->robot_id);
    h.capabilities = CapImages | CapStream | CapHead | CapConfigStatus | CapJpeg | CapPlace;
    for (CameraId c : {CameraId::Top, CameraId::Bottom})
        h.cameras.push_back({c, m_truth->camera(c).intrinsics.width, m_truth->camera(c).intrinsics.height});
    return h;
}

void SimRobot::place(const Placement &nominal)
{
    m_truth = std::make_shared<const SimTruth>(m_truth->putDownAt(nominal));
    ++m_scene;
    for (auto &w : m_workers) {
        w->cache.clear();
        w->latest.reset();
        if (w->busy)
            w->again = true; // the render in flight shows the old spot: render again after it
    }
}

std::optional<ErrorMessage> SimRobot::commandHead(const HeadCommand &command)
{
    // 0 is HeadState's "no command accepted yet": a command with it could never be told apart.
    // Refused as the robot agent refuses it.
    if (command.command_id == 0)
        return ErrorMessage{ErrorMessage::BadRequest, 0, QStringLiteral("head command_id 0 is reserved")};
    if (!m_limits.contains(command.target)) {
        ErrorMessage e;
        e.code = ErrorMessage::OutOfRange;
        e.request_id = command.command_id;
        e.message = QStringLiteral("head target yaw %1°, pitch %2° is outside the reachable range "
                                   "(yaw %3°..%4°, pitch %5°..%6°)")
                        .arg(command.target.yaw_rad * 180.0 / kPi, 0, 'f', 2)
                        .arg(command.target.pitch_rad * 180.0 / kPi, 0, 'f', 2)
                        .arg(m_limits.min_yaw_rad * 180.0 / kPi, 0, 'f', 1)
                        .arg(m_limits.max_yaw_rad * 180.0 / kPi, 0, 'f', 1)
                        .arg(m_limits.min_pitch_rad * 180.0 / kPi, 0, 'f', 1)
                        .arg(m_limits.max_pitch_rad * 180.0 / kPi, 0, 'f', 1);
        return e;
    }
    m_command_id = command.command_id;
    m_target = command.target;
    m_speed_rad_s = command.max_speed_rad_s > 0.0
        ? std::min(command.max_speed_rad_s, m_options.max_speed_rad_s)
        : m_options.max_speed_rad_s;
    m_settled = false;
    m_stepClock.start();
    if (!m_servoTimer.isActive())
        m_servoTimer.start();
    step(); // a command to where the head already is settles at once
    return std::nullopt;
}

void SimRobot::step()
{
    // First-order servo with a saturated speed: far from the target it runs at the speed limit,
    // near it the error decays with the time constant (the settling a Nao's head shows).
    const double dt = std::clamp(m_stepClock.isValid() ? m_stepClock.restart() / 1000.0 : 0.0, 0.0, 0.05);
    auto move = [&](double &p, double target) {
        const double err = target - p;
        const double v = std::clamp(err / m_options.settle_time_constant_s, -m_speed_rad_s, m_speed_rad_s);
        const double dp = v * dt;
        p = std::abs(dp) >= std::abs(err) ? target : p + dp;
    };
    const HeadAngles before = m_servo;
    move(m_servo.yaw_rad, m_target.yaw_rad);
    move(m_servo.pitch_rad, m_target.pitch_rad);
    if (std::abs(m_target.yaw_rad - m_servo.yaw_rad) < kSettledRad &&
        std::abs(m_target.pitch_rad - m_servo.pitch_rad) < kSettledRad) {
        m_servo = m_target;
        m_settled = true;
        m_servoTimer.stop();
    }
    if (before.yaw_rad != m_servo.yaw_rad || before.pitch_rad != m_servo.pitch_rad)
        for (auto &w : m_workers)
            w->cache.clear(); // pictures of the old position are no longer "now"
    if (m_settled)
        emit headSettled(headState());
}

HeadAngles SimRobot::noisy(const HeadAngles &reading)
{
    if (m_truth->encoder_noise_rad <= 0.0)
        return reading;
    std::normal_distribution<double> n(0.0, m_truth->encoder_noise_rad);
    return {reading.yaw_rad + n(m_rng), reading.pitch_rad + n(m_rng)};
}

HeadState SimRobot::headState()
{
    HeadState s;
    s.command_id = m_command_id;
    s.settled = m_settled;
    s.reading = noisy(m_servo);
    s.target = m_target;
    s.timestamp_s = monotonicSeconds();
    return s;
}

std::shared_ptr<const SimFrame> SimRobot::cachedFrame(CameraId camera)
{
    Worker &w = worker(camera);
    if (!m_settled || w.cache.empty())
        return nullptr;
    if (int(w.cache.size()) < m_options.noise_variants)
        requestRender(camera); // fill up the variants in the background
    return w.cache[w.next++ % w.cache.size()];
}

std::shared_ptr<const SimFrame> SimRobot::latestFrame(CameraId camera)
{
    return worker(camera).latest;
}

void SimRobot::requestRender(CameraId camera)
{
    Worker &w = worker(camera);
    if (w.busy) {
        w.again = true;
        return;
    }
    startJob(camera);
}

void SimRobot::startJob(CameraId camera)
{
    Worker &w = worker(camera);
    w.busy = true;
    w.again = false;
    {
        std::lock_guard<std::mutex> lock(w.mutex);
        w.job = Job{m_servo, ++m_renderSeed, monotonicSeconds(), m_truth, m_scene};
    }
    w.wake.notify_one();
}

void SimRobot::workerLoop(CameraId camera)
{
    Worker &w = worker(camera);
    const Renderer renderer(m_field);
    for (;;) {
        Job job;
        {
            std::unique_lock<std::mutex> lock(w.mutex);
            w.wake.wait(lock, [&w] { return w.stop || w.job.has_value(); });
            if (w.stop)
                return;
            job = *w.job;
            w.job.reset();
        }
        RenderedFrame r = renderer.render(*job.truth, camera, job.reading, job.seed);
        auto frame = std::make_shared<SimFrame>();
        frame->camera = camera;
        frame->servo_reading = job.reading;
        frame->capture_s = job.capture_s;
        frame->scene = job.scene;
        frame->width = r.yuyv.cols;
        frame->height = r.yuyv.rows;
        const cv::Mat yuyv = r.yuyv.isContinuous() ? r.yuyv : r.yuyv.clone();
        frame->yuyv = QByteArray(reinterpret_cast<const char *>(yuyv.data), int(yuyv.total() * yuyv.elemSize()));
        frame->bgr = r.bgr;
        std::shared_ptr<const SimFrame> done = frame;
        QMetaObject::invokeMethod(this, [this, camera, done] { onRendered(camera, done); },
                                  Qt::QueuedConnection);
    }
}

void SimRobot::onRendered(CameraId camera, std::shared_ptr<const SimFrame> frame)
{
    Worker &w = worker(camera);
    w.busy = false;
    if (frame->scene != m_scene) { // rendered before the robot was put down elsewhere
        if (w.again)
            startJob(camera);
        return;
    }
    w.latest = frame;
    const bool current = showsCurrentPosition(*frame);
    if (current && m_options.noise_variants > 0) {
        w.cache.push_back(frame);
        while (int(w.cache.size()) > m_options.noise_variants)
            w.cache.pop_front();
    }
    if (w.again)
        startJob(camera);
    emit frameRendered(camera, frame);
}

bool SimRobot::showsCurrentPosition(const SimFrame &frame) const
{
    return m_settled && frame.scene == m_scene && frame.servo_reading.yaw_rad == m_servo.yaw_rad &&
           frame.servo_reading.pitch_rad == m_servo.pitch_rad;
}

double SimRobot::captureTime(const SimFrame &frame) const
{
    // A picture of the position the head still holds is a picture of now.
    return showsCurrentPosition(frame) ? monotonicSeconds() : frame.capture_s;
}

Image SimRobot::makeImage(const SimFrame &frame, ImageFormat format, std::uint32_t request_id)
{
    Image m;
    m.request_id = request_id;
    m.sequence = ++worker(frame.camera).sequence;
    m.camera = frame.camera;
    m.format = format;
    m.width = frame.width;
    m.height = frame.height;
    m.timestamp_s = captureTime(frame);
    m.head = noisy(frame.servo_reading);
    m.camera_height_mm = cameraHeightMm(m_truth->nominal_geometry, frame.camera, m.head);
    if (format == ImageFormat::Jpeg) {
        if (frame.jpeg.isEmpty()) {
            std::vector<uchar> buf;
            cv::imencode(".jpg", frame.bgr, buf, {cv::IMWRITE_JPEG_QUALITY, m_options.jpeg_quality});
            frame.jpeg = QByteArray(reinterpret_cast<const char *>(buf.data()), int(buf.size()));
        }
        m.data = frame.jpeg;
    } else {
        m.data = frame.yuyv;
    }
    return m;
}

} // namespace hm::net
