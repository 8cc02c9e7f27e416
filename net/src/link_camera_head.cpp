#include "hm/net/link_camera_head.h"

#include <cmath>
#include <string>

namespace hm::net {

Result<HeadAngles> LinkCameraHead::moveHead(const HeadAngles &command)
{
    auto state = m_link.moveHead(command, m_options.move_timeout_ms);
    if (!state)
        return Error{"moving the head over the link: " + state.message()};
    m_settled = state->reading;
    return state->reading;
}

Result<CameraHead::Grab> LinkCameraHead::grab(CameraId camera)
{
    for (int attempt = 0;; ++attempt) {
        auto image = m_link.captureImage(camera, ImageFormat::Yuyv, m_options.image_timeout_ms);
        if (!image)
            return Error{"image from the " + toString(camera) + " camera: " + image.message()};
        const bool stale = m_settled &&
                           (std::abs(image->head.pitch_rad - m_settled->pitch_rad) >
                                m_options.max_reading_jump_rad ||
                            std::abs(image->head.yaw_rad - m_settled->yaw_rad) >
                                m_options.max_reading_jump_rad);
        if (stale && attempt < m_options.max_stale_frames)
            continue;
        if (stale)
            return makeError("the " + toString(camera) + " camera keeps sending frames taken away from "
                             "the settled head position (" + std::to_string(attempt + 1) + " tries)");
        auto bgr = imageToBgr(*image);
        if (!bgr)
            return Error{"image from the " + toString(camera) + " camera: " + bgr.message()};
        m_lastImage = *image;
        ++m_grabs;
        if (m_observer)
            m_observer(*image, *bgr);
        return Grab{*bgr, image->head, image->camera_height_mm};
    }
}

} // namespace hm::net
