#pragma once

// One Nao V6 camera through V4L2 memory-mapped streaming (YUYV). Every system call goes through
// an injected table, so that the tests run the same code against a fake device.

#include "hm/agent/protocol.h"
#include "hm/core/result.h"

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include <poll.h>
#include <sys/types.h>

namespace hm::agent {

/// The system calls the capture code makes; system() gives the real ones.
struct SysCalls {
    std::function<int(const char *path, int flags)> open;
    std::function<int(int fd)> close;
    std::function<int(int fd, unsigned long request, void *arg)> ioctl;
    std::function<void *(void *addr, std::size_t length, int prot, int flags, int fd, off_t offset)> mmap;
    std::function<int(void *addr, std::size_t length)> munmap;
    std::function<int(pollfd *fds, nfds_t count, int timeout_ms)> poll;

    static SysCalls system();
};

/// A frame copied out of the driver's buffer (which is queued again at once).
struct CapturedFrame {
    int width = 0;
    int height = 0;
    double timestamp_s = 0.0;  ///< the driver's buffer time (CLOCK_MONOTONIC)
    std::uint32_t sequence = 0; ///< the driver's frame counter
    Bytes yuyv;
};

class V4l2Camera
{
public:
    struct Options {
        std::string device = "/dev/video-top";
        int width = 640;
        int height = 480;
        std::uint32_t buffer_count = 4;
        std::uint32_t fps = 30;
    };

    V4l2Camera(SysCalls sys, Options options);
    ~V4l2Camera();
    V4l2Camera(const V4l2Camera &) = delete;
    V4l2Camera &operator=(const V4l2Camera &) = delete;

    /// Opens the device, checks it captures and streams, sets YUYV at the size (refused if the
    /// driver offers another), maps and queues the buffers.
    Status open();
    Status start();
    Status stop();
    /// Unmaps every buffer and closes the device (also done by the destructor).
    void close();
    bool isOpen() const { return m_fd >= 0; }
    bool isStreaming() const { return m_streaming; }

    /// Waits up to timeout_ms for a frame, copies it and queues the buffer again. A device that
    /// went away (ENODEV, POLLERR) is closed and reported.
    Result<CapturedFrame> capture(int timeout_ms);

    Result<std::int32_t> control(std::uint32_t id);
    Status setControl(std::uint32_t id, std::int32_t value);
    /// Manual exposure (V4L2 units of 100 µs) and gain, auto exposure off: a sweep keeps them.
    Status lockExposure(std::int32_t exposure, std::int32_t gain);
    /// Manual white balance (kelvin), auto white balance off.
    Status lockWhiteBalance(std::int32_t kelvin);

    const Options &options() const { return m_options; }
    std::size_t mappedBuffers() const { return m_buffers.size(); }

private:
    struct Buffer {
        void *start = nullptr;
        std::size_t length = 0;
    };
    int xioctl(unsigned long request, void *arg);
    Error failure(const std::string &what, int error) const;

    SysCalls m_sys;
    Options m_options;
    int m_fd = -1;
    bool m_streaming = false;
    std::vector<Buffer> m_buffers;
};

/// Largest YUYV frame accepted from a driver: the Nao V6's 1280x960.
constexpr std::size_t kMaxFrameBytes = std::size_t(kMaxImageWidth) * kMaxImageHeight * 2;

} // namespace hm::agent
