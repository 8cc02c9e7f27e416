// V4L2 capture against a fake device behind the injected system-call table: format negotiation,
// buffer request/map/queue/dequeue, streaming, controls, and a device that goes away mid-stream.
#include "hm/agent/v4l2_camera.h"

#include <gtest/gtest.h>

#include <cerrno>
#include <deque>
#include <map>
#include <set>

#include <linux/videodev2.h>
#include <sys/mman.h>

using namespace hm::agent;

namespace {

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
            b->timestamp.tv_sec = 100 + b->sequence / 30;
            b->timestamp.tv_usec = (b->sequence % 30) * 33333;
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

V4l2Camera::Options options(int width = 640, int height = 480)
{
    V4l2Camera::Options o;
    o.device = "/dev/video-fake";
    o.width = width;
    o.height = height;
    return o;
}

} // namespace

TEST(AgentV4l2, StreamsWholeFramesInOrderWithTheDriversTimestamps)
{
    FakeDevice dev;
    V4l2Camera cam(dev.sys(), options());
    ASSERT_TRUE(cam.open().ok());
    EXPECT_EQ(cam.mappedBuffers(), 4u);
    EXPECT_EQ(dev.queued.size(), 4u);
    ASSERT_TRUE(cam.start().ok());
    for (std::uint32_t s = 0; s < 10; ++s) { // more frames than buffers: each goes back
        auto f = cam.capture(100);
        ASSERT_TRUE(f.ok()) << f.message();
        EXPECT_EQ(f->sequence, s);
        ASSERT_EQ(f->yuyv.size(), 640u * 480u * 2u);
        EXPECT_EQ(f->yuyv[0], std::uint8_t(s));
        EXPECT_EQ(f->yuyv[2 * 639], std::uint8_t((639 + s) & 0xff));
        EXPECT_NEAR(f->timestamp_s, 100.0 + s / 30 + (s % 30) * 0.033333, 1e-6);
        EXPECT_EQ(dev.queued.size(), 4u);
    }
    ASSERT_TRUE(cam.stop().ok());
    EXPECT_FALSE(cam.capture(10).ok());
    cam.close();
    EXPECT_EQ(dev.unmapped, dev.mapped);
    EXPECT_EQ(dev.open_fds, 0);
}

TEST(AgentV4l2, TheTopCamerasLargeSizeIsNegotiatedAndAnOfferedOtherSizeRefused)
{
    FakeDevice dev;
    V4l2Camera large(dev.sys(), options(1280, 960));
    ASSERT_TRUE(large.open().ok());
    ASSERT_TRUE(large.start().ok());
    auto f = large.capture(100);
    ASSERT_TRUE(f.ok()) << f.message();
    EXPECT_EQ(f->yuyv.size(), 1280u * 960u * 2u);
    large.close();

    FakeDevice other;
    V4l2Camera odd(other.sys(), options(320, 240)); // the driver offers 640x480 instead
    const hm::Status s = odd.open();
    ASSERT_FALSE(s.ok());
    EXPECT_NE(s.message().find("offers 640x480"), std::string::npos) << s.message();
    EXPECT_EQ(other.open_fds, 0);
    EXPECT_FALSE(V4l2Camera(other.sys(), options(1281, 960)).open().ok()); // checked before any call
}

TEST(AgentV4l2, OpeningErrorsAreReportedAndLeaveNothingOpen)
{
    FakeDevice missing;
    missing.open_fails = true;
    V4l2Camera a(missing.sys(), options());
    const hm::Status s = a.open();
    ASSERT_FALSE(s.ok());
    EXPECT_NE(s.message().find("/dev/video-fake"), std::string::npos);

    FakeDevice noStream;
    noStream.capabilities = V4L2_CAP_VIDEO_CAPTURE;
    EXPECT_FALSE(V4l2Camera(noStream.sys(), options()).open().ok());
    EXPECT_EQ(noStream.open_fds, 0);

    FakeDevice oneBuffer;
    oneBuffer.granted_buffers = 1;
    EXPECT_FALSE(V4l2Camera(oneBuffer.sys(), options()).open().ok());
    EXPECT_EQ(oneBuffer.open_fds, 0);
    EXPECT_EQ(oneBuffer.mapped, oneBuffer.unmapped);
}

TEST(AgentV4l2, WrongFrameSizesAndBufferIndicesFromTheDriverAreRefused)
{
    FakeDevice dev;
    V4l2Camera cam(dev.sys(), options());
    ASSERT_TRUE(cam.open().ok());
    ASSERT_TRUE(cam.start().ok());
    dev.bytesused_delta = 1'000'000; // more than the buffer holds
    EXPECT_FALSE(cam.capture(100).ok());
    EXPECT_EQ(dev.queued.size(), 4u); // the buffer went back all the same
    dev.bytesused_delta = -2;
    EXPECT_FALSE(cam.capture(100).ok());
    dev.bytesused_delta = 0;
    EXPECT_TRUE(cam.capture(100).ok());
    dev.bad_index = true;
    EXPECT_FALSE(cam.capture(100).ok());
    EXPECT_FALSE(cam.isOpen()); // nothing the driver says can be trusted any more
    EXPECT_EQ(dev.mapped, dev.unmapped);
}

TEST(AgentV4l2, ADeviceThatGoesAwayMidStreamIsReportedAndReleased)
{
    FakeDevice dev;
    V4l2Camera cam(dev.sys(), options());
    ASSERT_TRUE(cam.open().ok());
    ASSERT_TRUE(cam.start().ok());
    ASSERT_TRUE(cam.capture(100).ok());
    dev.gone = true;
    auto f = cam.capture(100);
    ASSERT_FALSE(f.ok());
    EXPECT_NE(f.message().find("went away"), std::string::npos) << f.message();
    EXPECT_FALSE(cam.isOpen());
    EXPECT_EQ(dev.mapped, dev.unmapped);
    EXPECT_EQ(dev.open_fds, 0);
    EXPECT_FALSE(cam.capture(100).ok());
    // It comes back: opening again works.
    dev.gone = false;
    ASSERT_TRUE(cam.open().ok());
    ASSERT_TRUE(cam.start().ok());
    EXPECT_TRUE(cam.capture(100).ok());
}

TEST(AgentV4l2, ExposureGainAndWhiteBalanceAreReadSetAndLocked)
{
    FakeDevice dev;
    V4l2Camera cam(dev.sys(), options());
    ASSERT_TRUE(cam.open().ok());
    ASSERT_TRUE(cam.lockExposure(250, 40).ok());
    EXPECT_EQ(dev.controls[V4L2_CID_EXPOSURE_AUTO], V4L2_EXPOSURE_MANUAL);
    EXPECT_EQ(*cam.control(V4L2_CID_EXPOSURE_ABSOLUTE), 250);
    EXPECT_EQ(*cam.control(V4L2_CID_GAIN), 40);
    ASSERT_TRUE(cam.lockWhiteBalance(5200).ok());
    EXPECT_EQ(dev.controls[V4L2_CID_AUTO_WHITE_BALANCE], 0);
    EXPECT_EQ(*cam.control(V4L2_CID_WHITE_BALANCE_TEMPERATURE), 5200);
    EXPECT_FALSE(cam.setControl(V4L2_CID_GAIN, -5).ok());   // out of the driver's range
    EXPECT_FALSE(cam.control(V4L2_CID_HUE).ok());            // a control it lacks
    EXPECT_EQ(*cam.control(V4L2_CID_GAIN), 40);
}
