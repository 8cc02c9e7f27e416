#pragma once

#include "hm/core/imageset.h"
#include "hm/core/lut.h"
#include "hm/core/result.h"

#include <functional>
#include <string>
#include <vector>

namespace hm {

/// How a colour table classifies the frames of an image set: a table made under other light shows
/// as a large unknown share, and a class that swallows others as a share far from the usual.
struct ColourStatistics {
    struct ClassShare {
        std::string name;
        double share = 0.0; ///< fraction of all classified pixels
    };
    int frames = 0;
    std::vector<ClassShare> classes; ///< every class of the table, "unknown" first
    double unknown_share = 0.0;
    double worst_frame_unknown_share = 0.0;
    std::string worst_frame; ///< the frame with the largest unknown share
};

/// Classifies (at half resolution) the colour frames of the sets, or every frame when no set has
/// colour frames. A frame that cannot be read fails the whole statistic, naming the frame.
Result<ColourStatistics> colourStatistics(const std::vector<ImageSet> &sets, const ColourLut &lut,
                                          const std::function<void(int, int)> &progress = {});

} // namespace hm
