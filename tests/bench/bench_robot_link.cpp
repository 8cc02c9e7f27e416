// Image streaming over loopback against the hm-robot-sim executable: frames/s and latency
// (median, p99) per camera, beside the raw loopback TCP throughput measured in the same run.
//   bench_robot_link [--seconds N]
// Prints a Markdown table (docs/benchmarks.md, "Robot link"). Latency is the client's monotonic
// clock at receipt minus the frame's timestamp_s (the robot's monotonic clock when it served or
// took the picture): meaningful because both processes run on this machine.
#include "hm/net/robot_client.h"
#include "hm/net/sim_robot.h"

#include <QCoreApplication>
#include <QDeadlineTimer>
#include <QProcess>
#include <QRegularExpression>

#include <netinet/in.h>
#include <netinet/tcp.h>
#include <sys/socket.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <thread>
#include <vector>

using namespace hm::net;

namespace {

constexpr int kFrameBytes = 640 * 480 * 2;

/// Raw TCP over loopback: one thread writes 640x480 YUYV-sized blocks, this one reads them.
double loopbackMegabytesPerSecond(double seconds)
{
    const int listener = ::socket(AF_INET, SOCK_STREAM, 0);
    sockaddr_in addr{};
    addr.sin_family = AF_INET;
    addr.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    socklen_t len = sizeof addr;
    if (listener < 0 || ::bind(listener, reinterpret_cast<sockaddr *>(&addr), sizeof addr) != 0 ||
        ::listen(listener, 1) != 0 || ::getsockname(listener, reinterpret_cast<sockaddr *>(&addr), &len) != 0)
        return 0.0;
    std::thread writer([addr, seconds] {
        const int s = ::socket(AF_INET, SOCK_STREAM, 0);
        if (::connect(s, reinterpret_cast<const sockaddr *>(&addr), sizeof addr) != 0)
            return;
        std::vector<char> block(kFrameBytes, 'x');
        const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
        while (std::chrono::steady_clock::now() < end) {
            std::size_t off = 0;
            while (off < block.size()) {
                const ssize_t n = ::write(s, block.data() + off, block.size() - off);
                if (n <= 0)
                    break;
                off += std::size_t(n);
            }
        }
        ::close(s);
    });
    const int c = ::accept(listener, nullptr, nullptr);
    std::vector<char> buf(1 << 20);
    long long total = 0;
    const auto start = std::chrono::steady_clock::now();
    for (;;) {
        const ssize_t n = ::read(c, buf.data(), buf.size());
        if (n <= 0)
            break;
        total += n;
    }
    const double elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    writer.join();
    ::close(c);
    ::close(listener);
    return total / elapsed / 1e6;
}

struct Stats {
    int frames = 0;
    double seconds = 0.0;
    std::vector<double> latency_ms;

    double fps() const { return seconds > 0 ? frames / seconds : 0.0; }
    double percentile(double p) const
    {
        if (latency_ms.empty())
            return 0.0;
        std::vector<double> v = latency_ms;
        std::sort(v.begin(), v.end());
        return v[std::min(v.size() - 1, std::size_t(p * double(v.size() - 1) + 0.5))];
    }
};

bool waitFor(const std::function<bool()> &done, int safety_ms)
{
    QDeadlineTimer deadline(safety_ms);
    while (!done() && !deadline.hasExpired())
        QCoreApplication::processEvents(QEventLoop::AllEvents | QEventLoop::WaitForMoreEvents, 20);
    return done();
}

struct Sim {
    QProcess process;
    quint16 port = 0;
    bool start(const QStringList &extra)
    {
        process.setProgram(HM_ROBOT_SIM);
        process.setArguments(QStringList{"--random-truth", "7", "--port", "0"} + extra);
        process.setProcessChannelMode(QProcess::ForwardedErrorChannel);
        process.start();
        QString out;
        const QRegularExpression re("listening on [0-9.]+:(\\d+)");
        return waitFor([&] {
            out += QString::fromUtf8(process.readAllStandardOutput());
            auto m = re.match(out);
            if (m.hasMatch())
                port = quint16(m.captured(1).toUInt());
            return port != 0 || process.state() == QProcess::NotRunning;
        }, 60000) && port != 0;
    }
    ~Sim()
    {
        process.kill();
        process.waitForFinished();
    }
};

/// Streams both cameras at rate_hz for `seconds` after a warm-up.
std::array<Stats, 2> stream(RobotClient &client, double rate_hz, double seconds, ImageFormat format)
{
    std::array<Stats, 2> stats;
    bool measuring = false;
    auto c = QObject::connect(&client, &RobotClient::imageReceived, [&](const Image &im) {
        if (!measuring || im.request_id != 0)
            return;
        Stats &s = stats[im.camera == hm::CameraId::Top ? 0 : 1];
        ++s.frames;
        s.latency_ms.push_back((monotonicSeconds() - im.timestamp_s) * 1000.0);
    });
    for (hm::CameraId cam : {hm::CameraId::Top, hm::CameraId::Bottom})
        client.startStream(cam, rate_hz, format);
    QDeadlineTimer warm(2000);
    waitFor([&] { return warm.hasExpired(); }, 5000);
    measuring = true;
    const double t0 = monotonicSeconds();
    QDeadlineTimer run(int(seconds * 1000));
    waitFor([&] { return run.hasExpired(); }, int(seconds * 1000) + 5000);
    const double t1 = monotonicSeconds();
    measuring = false;
    for (hm::CameraId cam : {hm::CameraId::Top, hm::CameraId::Bottom})
        client.stopStream(cam);
    QObject::disconnect(c);
    for (auto &s : stats)
        s.seconds = t1 - t0;
    return stats;
}

/// Sequential image requests: round trip from request to complete image.
Stats roundTrips(RobotClient &client, hm::CameraId camera, int count)
{
    Stats s;
    RobotLink link(client);
    const double t0 = monotonicSeconds();
    for (int i = 0; i < count; ++i) {
        const double sent = monotonicSeconds();
        if (!link.captureImage(camera, ImageFormat::Yuyv, 60000).ok())
            break;
        s.latency_ms.push_back((monotonicSeconds() - sent) * 1000.0);
        ++s.frames;
    }
    s.seconds = monotonicSeconds() - t0;
    return s;
}

void row(const char *what, const char *camera, const Stats &s)
{
    std::printf("| %s | %s | %.1f | %.2f | %.2f |\n", what, camera, s.fps(), s.percentile(0.5), s.percentile(0.99));
}

} // namespace

int main(int argc, char *argv[])
{
    QCoreApplication app(argc, argv);
    double seconds = 10.0;
    const QStringList args = app.arguments();
    if (int i = int(args.indexOf("--seconds")); i > 0 && i + 1 < args.size())
        seconds = args[i + 1].toDouble();

    const double raw = loopbackMegabytesPerSecond(3.0);
    std::printf("Raw loopback TCP: %.0f MB/s = %.0f frames/s of 640x480 YUYV (%d bytes)\n\n", raw,
                raw * 1e6 / kFrameBytes, kFrameBytes);
    std::printf("| case | camera | frames/s | latency median ms | latency p99 ms |\n|---|---|---|---|---|\n");

    for (const char *variants : {"8", "0"}) {
        Sim sim;
        if (!sim.start({"--noise-variants", variants})) {
            std::fprintf(stderr, "bench_robot_link: hm-robot-sim did not start\n");
            return 1;
        }
        RobotClient client;
        client.connectToRobot("127.0.0.1", sim.port);
        RobotLink link(client);
        if (!link.waitConnected(60000).ok())
            return 1;
        const bool cached = QString(variants) != "0";
        if (cached) // fill the variant cache of both cameras before measuring
            for (int i = 0; i < 9; ++i)
                for (hm::CameraId cam : {hm::CameraId::Top, hm::CameraId::Bottom})
                    (void)link.captureImage(cam, ImageFormat::Yuyv, 60000);
        const std::string label = cached ? "still head, 8 noise variants" : "every frame rendered";
        for (double rate : cached ? std::vector<double>{30.0, 60.0} : std::vector<double>{30.0}) {
            const auto st = stream(client, rate, seconds, ImageFormat::Yuyv);
            const std::string what = "YUYV stream @" + std::to_string(int(rate)) + " Hz, " + label;
            row(what.c_str(), "top", st[0]);
            row(what.c_str(), "bottom", st[1]);
        }
        if (cached) {
            const auto jp = stream(client, 30.0, seconds, ImageFormat::Jpeg);
            row(("JPEG stream @30 Hz, " + label).c_str(), "top", jp[0]);
            row(("JPEG stream @30 Hz, " + label).c_str(), "bottom", jp[1]);
        }
        row(("request/response, " + label).c_str(), "top", roundTrips(client, hm::CameraId::Top, cached ? 200 : 20));
        row(("request/response, " + label).c_str(), "bottom", roundTrips(client, hm::CameraId::Bottom, cached ? 200 : 20));
    }
    return 0;
}
