#pragma once

// Which line crossings of a pitch sweep the extrinsic fit uses, shared with the sweep advice.

#include "hm/core/units.h"

namespace hm {

// Crossings closer than this or farther than this from the camera's foot are not used: too close
// the line is cut by the image border, too far it is a pixel wide and its distance is ill-posed.
constexpr double kMinCrossingMm = 250.0;
constexpr double kMaxCrossingMm = 6000.0;
// Lines met at a grazing angle have an ill-defined crossing distance along the ray. (The
// evaluation leaves out lines below 41 degrees because its truth depends on a bearing known to a
// degree only; the fit estimates the heading with the yaw errors in it, so it keeps them.)
constexpr double kMinIncidenceRad = degToRad(25.0);

} // namespace hm
