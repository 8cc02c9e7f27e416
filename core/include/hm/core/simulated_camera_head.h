#pragma once

#include "hm/core/camera_offset.h"
#include "hm/core/renderer.h"
#include "hm/core/sim_truth.h"

#include <cstdint>
#include <random>

namespace hm {

/// The simulated robot in-process: its head settles on each command as its own sensors read it,
/// the reading carries encoder noise, and frames are rendered from the hidden truth.
class SimulatedCameraHead : public CameraHead
{
public:
    SimulatedCameraHead(SimTruth truth, FieldModel field, std::uint64_t seed);

    Result<HeadAngles> moveHead(const HeadAngles &command) override;
    Result<Grab> grab(CameraId camera) override;

    int grabs() const { return m_grabs; }

private:
    SimTruth m_truth;
    Renderer m_renderer;
    std::mt19937_64 m_rng;
    HeadAngles m_position;  ///< where the servo's own sensor says it is
    HeadAngles m_reading;   ///< last reported reading (with encoder noise)
    std::uint64_t m_seed;
    int m_grabs = 0;
};

} // namespace hm
