#pragma once

#include "hm/core/camera_offset.h"
#include "hm/net/robot_client.h"

#include <functional>

namespace hm::net {

/// A robot over the network as a core CameraHead, so that core's closed loops
/// (centreAndMeasureOffset) drive a live robot: moveHead waits until the head settled, grab
/// fetches one YUYV frame of a camera and returns it as BGR with the readings and camera height the
/// robot reported with that frame.
///
/// A frame whose reported head reading is more than `max_reading_jump_rad` away from the settled
/// reading was taken before the head got there; it is dropped and fetched again (a few times).
class LinkCameraHead : public hm::CameraHead
{
public:
    struct Options {
        int move_timeout_ms = 15000;
        int image_timeout_ms = 15000;
        double max_reading_jump_rad = 0.01;
        int max_stale_frames = 3;
    };
    /// Sees every frame grab() returns (the wire message and its BGR picture), e.g. to save it.
    using FrameObserver = std::function<void(const Image &image, const cv::Mat &bgr)>;

    explicit LinkCameraHead(RobotLink &link) : m_link(link) {}
    LinkCameraHead(RobotLink &link, const Options &options) : m_link(link), m_options(options) {}

    void setFrameObserver(FrameObserver observer) { m_observer = std::move(observer); }

    Result<HeadAngles> moveHead(const HeadAngles &command) override;
    Result<Grab> grab(CameraId camera) override;

    /// The last grab's wire message (valid after a successful grab()).
    const Image &lastImage() const { return m_lastImage; }
    int grabs() const { return m_grabs; }

private:
    RobotLink &m_link;
    Options m_options;
    FrameObserver m_observer;
    std::optional<HeadAngles> m_settled;
    Image m_lastImage;
    int m_grabs = 0;
};

} // namespace hm::net
