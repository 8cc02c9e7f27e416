#include "hm/agent/v4l2_camera.h"

#include <cerrno>
#include <cstring>

#include <fcntl.h>
#include <linux/videodev2.h>
#include <sys/ioctl.h>
#include <sys/mman.h>
#include <unistd.h>

namespace hm::agent {

SysCalls SysCalls::system()
{
    SysCalls s;
    s.open = [](const char *path, int flags) { return ::open(path, flags); };
    s.close = [](int fd) { return ::close(fd); };
    s.ioctl = [](int fd, unsigned long request, void *arg) { return ::ioctl(fd, request, arg); };
    s.mmap = [](void *addr, std::size_t length, int prot, int flags, int fd, off_t offset) {
        return ::mmap(addr, length, prot, flags, fd, offset);
    };
    s.munmap = [](void *addr, std::size_t length) { return ::munmap(addr, length); };
    s.poll = [](pollfd *fds, nfds_t count, int timeout_ms) { return ::poll(fds, count, timeout_ms); };
    return s;
}

V4l2Camera::V4l2Camera(SysCalls sys, Options options) : m_sys(std::move(sys)), m_options(std::move(options)) {}

V4l2Camera::~V4l2Camera() { close(); }

Error V4l2Camera::failure(const std::string &what, int error) const
{
    return makeError(m_options.device + ": " + what + (error ? std::string(": ") + std::strerror(error) : ""));
}

int V4l2Camera::xioctl(unsigned long request, void *arg)
{
    int r;
    do {
        r = m_sys.ioctl(m_fd, request, arg);
    } while (r < 0 && errno == EINTR);
    return r;
}

Status V4l2Camera::open()
{
    close();
    if (m_options.width < 2 || m_options.height < 1 || m_options.width > kMaxImageWidth ||
        m_options.height > kMaxImageHeight || m_options.width % 2 != 0)
        return failure("size " + std::to_string(m_options.width) + "x" + std::to_string(m_options.height) +
                       " is no YUYV size up to 1280x960", 0);
    if (m_options.buffer_count < 2 || m_options.buffer_count > 32)
        return failure("buffer count " + std::to_string(m_options.buffer_count) + " outside 2..32", 0);
    m_fd = m_sys.open(m_options.device.c_str(), O_RDWR | O_NONBLOCK | O_CLOEXEC);
    if (m_fd < 0)
        return failure("cannot open", errno);

    v4l2_capability cap{};
    if (xioctl(VIDIOC_QUERYCAP, &cap) < 0) {
        const int e = errno;
        close();
        return failure("VIDIOC_QUERYCAP (not a V4L2 device?)", e);
    }
    const std::uint32_t caps = (cap.capabilities & V4L2_CAP_DEVICE_CAPS) ? cap.device_caps : cap.capabilities;
    if (!(caps & V4L2_CAP_VIDEO_CAPTURE) || !(caps & V4L2_CAP_STREAMING)) {
        close();
        return failure("does not capture video by streaming", 0);
    }

    v4l2_format fmt{};
    fmt.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
    fmt.fmt.pix.width = std::uint32_t(m_options.width);
    fmt.fmt.pix.height = std::uint32_t(m_options.height);
    fmt.fmt.pix.pixelformat = V4L2_PIX_FMT_YUYV;
    fmt.fmt.pix.field = V4L2_FIELD_NONE;
    if (xioctl(VIDIOC_S_FMT, &fmt) < 0) {
        const int e = errno;
        close();
        return failure("VIDIOC_S_FMT", e);
    }
    // The driver answers with what it will deliver: anything else than asked is refused.
    if (fmt.fmt.pix.pixelformat != V4L2_PIX_FMT_YUYV || fmt.fmt.pix.width != std::uint32_t(m_options.width) ||
        fmt.fmt.pix.height != std::uint32_t(m_options.height)) {
        const std::string offered = std::to_string(fmt.fmt.pix.width) + "x" + std::to_string(fmt.fmt.pix.height);
        close();
        return failure("driver offers " + offered + " (or not YUYV) instead of " + std::to_string(m_options.width) +
                       "x" + std::to_string(m_options.height) + " YUYV", 0);
    }

    // Frame rate: a driver without it (EINVAL, ENOTTY) keeps its own; that is not an error.
    v4l2_streamparm parm{};
    parm.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
    parm.parm.capture.timeperframe.numerator = 1;
    parm.parm.capture.timeperframe.denominator = m_options.fps;
    xioctl(VIDIOC_S_PARM, &parm);

    v4l2_requestbuffers req{};
    req.count = m_options.buffer_count;
    req.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
    req.memory = V4L2_MEMORY_MMAP;
    if (xioctl(VIDIOC_REQBUFS, &req) < 0) {
        const int e = errno;
        close();
        return failure("VIDIOC_REQBUFS", e);
    }
    if (req.count < 2 || req.count > 32) {
        close();
        return failure("driver granted " + std::to_string(req.count) + " buffers, 2..32 needed", 0);
    }
    const std::size_t frameBytes = std::size_t(m_options.width) * std::size_t(m_options.height) * 2;
    for (std::uint32_t i = 0; i < req.count; ++i) {
        v4l2_buffer buf{};
        buf.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
        buf.memory = V4L2_MEMORY_MMAP;
        buf.index = i;
        if (xioctl(VIDIOC_QUERYBUF, &buf) < 0) {
            const int e = errno;
            close();
            return failure("VIDIOC_QUERYBUF " + std::to_string(i), e);
        }
        if (buf.length < frameBytes || buf.length > 2 * kMaxFrameBytes) {
            close();
            return failure("buffer " + std::to_string(i) + " of " + std::to_string(buf.length) +
                           " bytes does not fit a frame of " + std::to_string(frameBytes), 0);
        }
        void *p = m_sys.mmap(nullptr, buf.length, PROT_READ | PROT_WRITE, MAP_SHARED, m_fd, off_t(buf.m.offset));
        if (p == MAP_FAILED) {
            const int e = errno;
            close();
            return failure("mmap of buffer " + std::to_string(i), e);
        }
        m_buffers.push_back({p, buf.length});
    }
    for (std::uint32_t i = 0; i < m_buffers.size(); ++i) {
        v4l2_buffer buf{};
        buf.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
        buf.memory = V4L2_MEMORY_MMAP;
        buf.index = i;
        if (xioctl(VIDIOC_QBUF, &buf) < 0) {
            const int e = errno;
            close();
            return failure("VIDIOC_QBUF " + std::to_string(i), e);
        }
    }
    return {};
}

Status V4l2Camera::start()
{
    if (m_fd < 0)
        return failure("not open", 0);
    int type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
    if (xioctl(VIDIOC_STREAMON, &type) < 0)
        return failure("VIDIOC_STREAMON", errno);
    m_streaming = true;
    return {};
}

Status V4l2Camera::stop()
{
    if (m_fd < 0 || !m_streaming)
        return {};
    m_streaming = false;
    int type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
    if (xioctl(VIDIOC_STREAMOFF, &type) < 0)
        return failure("VIDIOC_STREAMOFF", errno);
    return {};
}

void V4l2Camera::close()
{
    if (m_fd >= 0 && m_streaming) {
        int type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
        xioctl(VIDIOC_STREAMOFF, &type); // best effort: a device that went away refuses it
    }
    m_streaming = false;
    for (const Buffer &b : m_buffers)
        m_sys.munmap(b.start, b.length);
    m_buffers.clear();
    if (m_fd >= 0)
        m_sys.close(m_fd);
    m_fd = -1;
}

Result<CapturedFrame> V4l2Camera::capture(int timeout_ms)
{
    if (m_fd < 0 || !m_streaming)
        return failure("not streaming", 0);
    pollfd p{m_fd, POLLIN, 0};
    int n;
    do {
        n = m_sys.poll(&p, 1, timeout_ms);
    } while (n < 0 && errno == EINTR);
    if (n < 0)
        return failure("poll", errno);
    if (n == 0)
        return failure("no frame within " + std::to_string(timeout_ms) + " ms", 0);
    if (p.revents & (POLLERR | POLLHUP | POLLNVAL)) {
        close();
        return failure("device went away", ENODEV);
    }
    v4l2_buffer buf{};
    buf.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
    buf.memory = V4L2_MEMORY_MMAP;
    if (xioctl(VIDIOC_DQBUF, &buf) < 0) {
        const int e = errno;
        if (e == EAGAIN)
            return failure("no frame ready", e);
        close();
        return failure("VIDIOC_DQBUF", e);
    }
    if (buf.index >= m_buffers.size()) {
        close(); // the driver and we disagree on the buffers: nothing it says can be trusted
        return failure("driver returned buffer " + std::to_string(buf.index) + " of " +
                       std::to_string(m_buffers.size()), 0);
    }
    const std::size_t frameBytes = std::size_t(m_options.width) * std::size_t(m_options.height) * 2;
    Result<CapturedFrame> result = failure("", 0);
    if (buf.flags & V4L2_BUF_FLAG_ERROR) {
        result = failure("driver marked frame " + std::to_string(buf.sequence) + " as damaged", 0);
    } else if (buf.bytesused != frameBytes || buf.bytesused > m_buffers[buf.index].length) {
        result = failure("frame of " + std::to_string(buf.bytesused) + " bytes, " + std::to_string(frameBytes) +
                         " expected", 0);
    } else {
        CapturedFrame f;
        f.width = m_options.width;
        f.height = m_options.height;
        f.sequence = buf.sequence;
        f.timestamp_s = double(buf.timestamp.tv_sec) + 1e-6 * double(buf.timestamp.tv_usec);
        const auto *data = static_cast<const std::uint8_t *>(m_buffers[buf.index].start);
        f.yuyv.assign(data, data + frameBytes);
        result = std::move(f);
    }
    // Back to the driver whatever the frame was: a buffer never leaks out of the queue.
    if (xioctl(VIDIOC_QBUF, &buf) < 0) {
        const int e = errno;
        close();
        return failure("VIDIOC_QBUF", e);
    }
    return result;
}

Result<std::int32_t> V4l2Camera::control(std::uint32_t id)
{
    if (m_fd < 0)
        return failure("not open", 0);
    v4l2_control c{};
    c.id = id;
    if (xioctl(VIDIOC_G_CTRL, &c) < 0)
        return failure("VIDIOC_G_CTRL " + std::to_string(id), errno);
    return c.value;
}

Status V4l2Camera::setControl(std::uint32_t id, std::int32_t value)
{
    if (m_fd < 0)
        return failure("not open", 0);
    v4l2_control c{};
    c.id = id;
    c.value = value;
    if (xioctl(VIDIOC_S_CTRL, &c) < 0)
        return failure("VIDIOC_S_CTRL " + std::to_string(id) + " = " + std::to_string(value), errno);
    return {};
}

Status V4l2Camera::lockExposure(std::int32_t exposure, std::int32_t gain)
{
    if (Status s = setControl(V4L2_CID_EXPOSURE_AUTO, V4L2_EXPOSURE_MANUAL); !s)
        return s;
    if (Status s = setControl(V4L2_CID_EXPOSURE_ABSOLUTE, exposure); !s)
        return s;
    return setControl(V4L2_CID_GAIN, gain);
}

Status V4l2Camera::lockWhiteBalance(std::int32_t kelvin)
{
    if (Status s = setControl(V4L2_CID_AUTO_WHITE_BALANCE, 0); !s)
        return s;
    return setControl(V4L2_CID_WHITE_BALANCE_TEMPERATURE, kelvin);
}

} // namespace hm::agent
