// V4L2 capture against a fake device behind the injected system-call table: format negotiation,
// buffer request/map/queue/dequeue, streaming, controls, and a device that goes away mid-stream.
#include "hm/agent/v4l2_camera.h"
#include "fake_v4l2.h"

#include <gtest/gtest.h>

#include <cerrno>
#include <deque>
#include <map>
#include <set>

#include <linux/videodev2.h>
#include <sys/mman.h>

using namespace hm::agent;
using hm::agent::test::FakeDevice;

namespace {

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
