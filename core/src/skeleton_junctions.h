#pragma once
// Internal to hm_core: T and X junctions from the branch points of the paint's skeleton (used by
// detectJunctions beside its straight-line candidates).
#include "hm/core/corner_detector.h"

#include <Eigen/Core>
#include <opencv2/core/mat.hpp>

#include <functional>
#include <vector>

namespace hm::detail {

/// T and X junctions read off the skeleton graph of the paint mask: branch points closer than a
/// few line widths are one junction; its arms are the skeleton branches leaving it (short spurs
/// dropped). Two arms running on in one straight line are the through line; a third arm on one
/// side makes a T; two more arms, one on each side, an X, whether that second element is a
/// straight line or a curve (the centre circle) — its crossing is found by fitting it as a function
/// of the distance from the through line, so its curvature does not matter. Gates: every arm long
/// enough, of a line's width and about the through line's width, on the carpet, and no paint
/// around the junction that the arms do not explain (robots, balls, goals). Where the arms on one
/// side are cut off by the image border too short to fit (wide near lines), the crossing of the
/// other two arms' fitted centre lines is taken, X or T by whether each element's paint runs on
/// through it to the border.
/// mask and skeleton are 0/255 CV_8U.
std::vector<DetectedJunction>
skeletonJunctions(const cv::Mat &mask, const cv::Mat &skeleton,
                  const std::function<bool(const Eigen::Vector2d &)> &on_carpet,
                  const CornerDetectorOptions &options);

} // namespace hm::detail
