#pragma once

#include "hm/core/camera_model.h"
#include "hm/core/result.h"

#include <string>

namespace hm {

/// The Brown model (k1, k2, k3 shared by both axes, no tangential terms) nearest to a camera's
/// distortion field, with the same pinhole, and how far it is from it over the image.
struct BrownApproximation {
    Distortion brown;
    double rms_px = 0.0; ///< distortion-field difference over a grid of the image
    double max_px = 0.0;
};

/// Least squares over a grid of the image (ideal pixels of a distorted-pixel grid).
Result<BrownApproximation> nearestBrown(const CameraModel &camera);

/// Writes OpenCV FileStorage YAML (or XML by extension) that cv::FileStorage reads back:
/// camera_matrix (3x3), distortion_coefficients (1x5: k1 k2 p1 p2 k3), image_width,
/// image_height, plus the source model and the Brown approximation error (px) when the model is
/// the per-axis one.
Status writeOpenCvCalibration(const std::string &path, const CameraModel &camera);

} // namespace hm
