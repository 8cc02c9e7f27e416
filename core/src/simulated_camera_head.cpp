#include "hm/core/simulated_camera_head.h"

#include "hm/core/head_aiming.h"

#include <algorithm>

namespace hm {

SimulatedCameraHead::SimulatedCameraHead(SimTruth truth, FieldModel field, std::uint64_t seed)
    : m_truth(std::move(truth)), m_renderer(std::move(field)), m_rng(seed), m_seed(seed)
{
}

Result<HeadAngles> SimulatedCameraHead::moveHead(const HeadAngles &command)
{
    const HeadLimits limits;
    if (!limits.contains(command))
        return makeError("head command (" + std::to_string(command.yaw_rad) + ", " +
                         std::to_string(command.pitch_rad) + ") rad is outside the head's range");
    m_position = command;
    std::normal_distribution<double> noise(0.0, m_truth.encoder_noise_rad);
    m_reading = {command.yaw_rad + noise(m_rng), command.pitch_rad + noise(m_rng)};
    return m_reading;
}

Result<CameraHead::Grab> SimulatedCameraHead::grab(CameraId camera)
{
    Grab g;
    const RenderedFrame f = m_renderer.render(m_truth, camera, m_position, m_seed * 7919 + std::uint64_t(++m_grabs));
    g.bgr = f.bgr;
    g.reading = m_reading;
    g.camera_height_mm = cameraHeightMm(m_truth.nominal_geometry, camera, m_reading);
    return g;
}

} // namespace hm
