#pragma once

#include "hm/core/field_model.h"
#include "hm/core/sim_truth.h"

#include <opencv2/core/mat.hpp>

#include <cstdint>

namespace hm {

/// What a pixel of a rendered frame shows (the label image).
enum class Label : std::uint8_t {
    Background = 0, ///< above the horizon / beyond the carpet
    Field = 1,      ///< green carpet
    Line = 2,       ///< white paint (lines, circle, marks)
    Goal = 3,       ///< goal posts, crossbar, net frame
    Robot = 4,      ///< another robot (distractor)
    Ball = 5,
};

struct RenderedFrame {
    cv::Mat bgr;    ///< CV_8UC3
    cv::Mat yuyv;   ///< CV_8UC2, YUYV 4:2:2
    cv::Mat labels; ///< CV_8UC1 of Label, when requested
};

struct RenderOptions {
    bool labels = false;
    bool degrade = true; ///< noise, blur, lighting, vignetting from the truth's ImagingTruth
};

/// Renders what a camera of a simulated robot sees: ray-traced ground with analytic anti-aliasing
/// of the paint (sub-pixel accurate edges through the exact lens model), goals and distractors
/// supersampled, then the optics and sensor degradations. Deterministic for a given seed.
class Renderer
{
public:
    explicit Renderer(FieldModel field);

    const FieldModel &field() const { return m_field; }

    /// reading: the head angles as the robot's sensors read them (the truth's pitch error profile
    /// turns them into the true angles).
    RenderedFrame render(const SimTruth &truth, CameraId camera, const HeadAngles &reading,
                         std::uint64_t seed, const RenderOptions &options = {}) const;
    /// Renders with an explicit posed camera and placement (no servo model).
    RenderedFrame renderView(const CameraView &view, const Placement &placement,
                             const SimTruth &truth, std::uint64_t seed,
                             const RenderOptions &options = {}) const;

private:
    FieldModel m_field;
};

} // namespace hm
