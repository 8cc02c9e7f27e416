#pragma once
// A V4L2 capture device in memory behind the agent's system-call table: format negotiation,
// mmap buffers, queue/dequeue, stream on/off, controls, a device that goes away. Frames are the
// test's: a luma pattern by default, or whatever a renderer draws (a picture of a truth).
#include "hm/agent/v4l2_camera.h"

#include <algorithm>
#include <cerrno>
#include <deque>
#include <functional>
#include <map>
#include <set>
#include <vector>

#include <linux/videodev2.h>
#include <sys/mman.h>

namespace hm::agent::test {

/// A V4L2 capture device in memory. Frames are rendered from a known truth: the luma of pixel
/// x in frame s is (x + s) mod 256, so a test can tell which frame it got and that it is whole.
class FakeDevice
{
public:
    std::uint32_t width = 640, height = 480;
    std::set<std::pair<std::uint32_t, std::uint32_t>> sizes{{640, 480}, {1280, 960}};
    std::uint32_t granted_buffers = 4;
    std::uint32_t capabilities = V4L2_CAP_VIDEO_CAPTURE | V4L2_CAP_STREAMING;
    bool gone = false;            ///< unplugged: every call fails with ENODEV
    bool open_fails = false;
    std::int64_t bytesused_delta = 0; ///< a driver reporting a wrong frame size
    bool bad_index = false;
    /// Fills a dequeued buffer (width * height YUYV); empty: the luma pattern above.
    std::function<void(std::uint8_t *yuyv, std::uint32_t width, std::uint32_t height)> renderer;
    /// The buffer's timestamp, CLOCK_MONOTONIC seconds; empty: 100 s + sequence / 30.
    std::function<double()> clock;
    int open_fds = 0, mapped = 0, unmapped = 0, streamons = 0, streamoffs = 0;
    std::map<std::uint32_t, std::int32_t> controls{{V4L2_CID_EXPOSURE_AUTO, V4L2_EXPOSURE_APERTURE_PRIORITY},
                                                   {V4L2_CID_EXPOSURE_ABSOLUTE, 100},
                                                   {V4L2_CID_GAIN, 32},
                                                   {V4L2_CID_AUTO_WHITE_BALANCE, 1},
                                                   {V4L2_CID_WHITE_BALANCE_TEMPERATURE, 4500}};

    SysCalls sys()
    {
        SysCalls s;
        s.open = [this](const char *, int) {
            if (open_fails || gone) {
                errno = ENOENT;
                return -1;
            }
            ++open_fds;
            return 42;
        };
        s.close = [this](int) {
            --open_fds;
            return 0;
        };
        s.ioctl = [this](int, unsigned long request, void *arg) { return ioctl(request, arg); };
        s.mmap = [this](void *, std::size_t length, int, int, int, off_t offset) -> void * {
            const std::size_t i = std::size_t(offset) / kStride;
            if (gone || i >= memory.size() || length != memory[i].size()) {
                errno = EINVAL;
                return MAP_FAILED;
            }
            ++mapped;
            return memory[i].data();
        };
        s.munmap = [this](void *, std::size_t) {
            ++unmapped;
            return 0;
        };
        s.poll = [this](pollfd *fds, nfds_t, int) {
            fds[0].revents = gone ? POLLERR : (streaming && !queued.empty() ? POLLIN : 0);
            return fds[0].revents ? 1 : 0;
        };
        return s;
    }

    std::vector<std::vector<std::uint8_t>> memory;
    std::deque<std::uint32_t> queued;
    bool streaming = false;
    std::uint32_t sequence = 0;

private:
    static constexpr std::size_t kStride = 1 << 24; ///< mmap offsets of the buffers

    int fail(int e)
    {
        errno = e;
        return -1;
    }

    void render(std::uint32_t index)
    {
        auto &m = memory[index];
        if (renderer) {
            renderer(m.data(), width, height);
            return;
        }
        for (std::uint32_t y = 0; y < height; ++y)
            for (std::uint32_t x = 0; x < width; ++x) {
                m[(y * width + x) * 2] = std::uint8_t((x + sequence) & 0xff);
                m[(y * width + x) * 2 + 1] = 128;
            }
    }

    int ioctl(unsigned long request, void *arg)
    {
        if (gone)
            return fail(ENODEV);
        switch (request) {
        case VIDIOC_QUERYCAP: {
            auto *c = static_cast<v4l2_capability *>(arg);
            c->capabilities = capabilities;
            return 0;
        }
        case VIDIOC_S_FMT: {
            auto *f = static_cast<v4l2_format *>(arg);
            // As drivers do: adjust to the nearest format it has rather than refuse.
            f->fmt.pix.pixelformat = V4L2_PIX_FMT_YUYV;
            if (!sizes.count({f->fmt.pix.width, f->fmt.pix.height})) {
                f->fmt.pix.width = 640;
                f->fmt.pix.height = 480;
            }
            width = f->fmt.pix.width;
            height = f->fmt.pix.height;
            f->fmt.pix.bytesperline = width * 2;
            f->fmt.pix.sizeimage = width * height * 2;
            return 0;
        }
        case VIDIOC_S_PARM:
            return fail(ENOTTY); // a driver without frame-rate control
        case VIDIOC_REQBUFS: {
            auto *r = static_cast<v4l2_requestbuffers *>(arg);
            if (r->memory != V4L2_MEMORY_MMAP)
                return fail(EINVAL);
            r->count = std::min(r->count, granted_buffers);
            queued.clear(); // REQBUFS frees the old buffers and their queue
            streaming = false;
            memory.assign(r->count, std::vector<std::uint8_t>(std::size_t(width) * height * 2));
            return 0;
        }
        case VIDIOC_QUERYBUF: {
            auto *b = static_cast<v4l2_buffer *>(arg);
            if (b->index >= memory.size())
                return fail(EINVAL);
            b->length = std::uint32_t(memory[b->index].size());
            b->m.offset = std::uint32_t(b->index * kStride);
            return 0;
        }
        case VIDIOC_QBUF: {
            auto *b = static_cast<v4l2_buffer *>(arg);
            if (b->index >= memory.size() || std::count(queued.begin(), queued.end(), b->index))
                return fail(EINVAL);
            queued.push_back(b->index);
            return 0;
        }
        case VIDIOC_DQBUF: {
            auto *b = static_cast<v4l2_buffer *>(arg);
            if (!streaming || queued.empty())
                return fail(EAGAIN);
            const std::uint32_t i = queued.front();
            queued.pop_front();
            render(i);
            b->index = bad_index ? 99 : i;
            b->bytesused = std::uint32_t(std::int64_t(memory[i].size()) + bytesused_delta);
            b->sequence = sequence++;
            b->flags = V4L2_BUF_FLAG_TIMESTAMP_MONOTONIC;
            if (clock) {
                const double t = clock();
                b->timestamp.tv_sec = decltype(b->timestamp.tv_sec)(t);
                b->timestamp.tv_usec = decltype(b->timestamp.tv_usec)((t - double(b->timestamp.tv_sec)) * 1e6);
            } else {
                b->timestamp.tv_sec = 100 + b->sequence / 30;
                b->timestamp.tv_usec = (b->sequence % 30) * 33333;
            }
            return 0;
        }
        case VIDIOC_STREAMON:
            ++streamons;
            streaming = true;
            return 0;
        case VIDIOC_STREAMOFF:
            ++streamoffs;
            streaming = false;
            return 0;
        case VIDIOC_G_CTRL:
        case VIDIOC_S_CTRL: {
            auto *c = static_cast<v4l2_control *>(arg);
            auto it = controls.find(c->id);
            if (it == controls.end())
                return fail(EINVAL);
            if (request == VIDIOC_G_CTRL)
                c->value = it->second;
            else if (c->value < 0 || c->value > 100000)
                return fail(ERANGE);
            else
                it->second = c->value;
            return 0;
        }
        }
        return fail(ENOTTY);
    }
};

} // namespace hm::agent::test
