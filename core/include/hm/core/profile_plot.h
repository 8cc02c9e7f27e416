#pragma once

#include "hm/core/extrinsic_fit.h"

#include <opencv2/core/mat.hpp>

namespace hm {

/// The paper's Fig. 4 for one camera: (a) measured ground distance against the equivalent angle
/// with the fitted profile, raw triangulation for comparison; (b) the fit's error per point in
/// percent; (c) where the fit has it, the angle correction's +-1 standard error against the head
/// pitch reading (angleProfileStdRad). A BGR image, width x height pixels.
cv::Mat plotPitchProfile(const ExtrinsicFit &fit, CameraId camera, int width = 900,
                         int height = 900);

} // namespace hm
