#pragma once

#include "hm/core/camera_model.h"
#include "hm/core/radial_fit.h"

#include <opencv2/core/mat.hpp>

#include <string>

namespace hm {

/// The paper's Fig. 5 picture of a lens: over the whole image, arrows from the ideal to the
/// distorted pixel (magnified 4x) and bands at every pixel of displacement. BGR, image-sized.
cv::Mat plotDistortionField(const CameraModel &model, const std::string &title);

/// Residuals by radius of a lens fit: per view the corner's u and v residual and the arms' RMS
/// against the corner's normalised radius. BGR, width x height.
cv::Mat plotRadialResiduals(const RadialFit &fit, int width = 640, int height = 360);

} // namespace hm
