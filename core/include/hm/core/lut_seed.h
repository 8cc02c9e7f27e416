#pragma once

#include "hm/core/imageset.h"
#include "hm/core/lut.h"
#include "hm/core/nao_head.h"
#include "hm/core/result.h"

#include <opencv2/core/mat.hpp>

#include <optional>
#include <string>
#include <vector>

namespace hm {

/// A frame to seed from: YUYV (CV_8UC2) or BGR (CV_8UC3), and the camera pose that tells which
/// pixels see the ground. Without a view the lower half of the frame is taken as ground.
struct SeedFrame {
    cv::Mat image;
    std::optional<CameraView> view;
};

struct SeedOptions {
    int bits = ColourLut::kDefaultBits;
    /// Only pixels whose ray meets the ground nearer than this are samples: a few degrees of
    /// head-angle error then still keep the horizon (and what stands on it) out.
    double max_ground_distance_mm = 5000.0;
    /// Every n-th pixel along rows and columns is sampled.
    int sample_step_px = 2;
    /// Widening of the observed field colour ranges, so that the table covers frames it has not
    /// seen (other lighting, other corners of the image).
    double field_margin = 0.25;
};

/// What the seeding found, for the user (and `hmanager-cli lut seed`). Chromaticity q is the
/// chroma offset over luma, q = (U - 128, V - 128) / Y: a brighter or darker light scales chroma
/// and luma alike, so q stays put while Y moves.
struct SeedReport {
    std::size_t frames = 0;
    std::size_t ground_samples = 0;
    std::size_t field_samples = 0;
    std::size_t line_samples = 0;
    Yuv field_median; ///< per channel
    Yuv line_median;
    double field_q_u = 0.0, field_q_v = 0.0; ///< mean chromaticity of the carpet
    double line_q_u = 0.0, line_q_v = 0.0;
    double field_gate_sigma = 0.0; ///< Mahalanobis gate of the field in q
    double split_t = 0.0; ///< position on the carpet -> paint segment of a half-and-half mix
    int field_luma_min = 0, field_luma_max = 0;
    int line_luma_min = 0;
    std::size_t field_cells = 0, line_cells = 0;
    std::vector<std::string> notes;
};

/// Seeds a table from frames and the field's look: green dominates the ground, lines are bright
/// and unsaturated. Field and line are modelled in (hue, saturation = chroma / luma, luma), which
/// a change of illumination leaves unchanged except for luma; the boundary between them is the
/// saturation of a half-and-half mix of carpet and paint, which is where the renderer's label
/// image (and a person) switches from field to line. Fails when no frame shows enough ground or
/// no dominant chroma.
Result<ColourLut> seedLut(const ColourClasses &classes, const std::vector<SeedFrame> &frames,
                          const SeedOptions &options = {}, SeedReport *report = nullptr);

/// The view a frame of an image set had, from its recorded head angles and the nominal Nao V6
/// geometry and intrinsics (no calibration needed: only the horizon matters here).
CameraView nominalView(const FrameInfo &frame);

/// Seeds from every frame of an image set (frames that fail to load are an error).
Result<ColourLut> seedLutFromSet(const ImageSet &set, const ColourClasses &classes,
                                 const SeedOptions &options = {}, SeedReport *report = nullptr);

} // namespace hm
