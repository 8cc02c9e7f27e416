#pragma once

#include "hm/core/nao_head.h"
#include "hm/core/result.h"

#include <opencv2/core/mat.hpp>

#include <map>
#include <optional>
#include <string>
#include <vector>

namespace hm {

enum class Purpose { PitchSweep, Offset, RadialSweep, Colour, Validation, Free };
std::string toString(Purpose purpose);
std::optional<Purpose> purposeFromString(const std::string &name);

enum class ImageFormat { Png, Jpeg, Yuyv };
std::string toString(ImageFormat format);
std::optional<ImageFormat> imageFormatFromString(const std::string &name);

/// How a frame's placement was obtained: the spot the robot was put down at (nominal, to be refined
/// by the placement search) or a tape measurement (measured, used for evaluation).
enum class PlacementKind { Nominal, Measured };

struct FramePlacement {
    Placement placement;
    PlacementKind kind = PlacementKind::Nominal;
};

/// One frame's record in the manifest. Head angles are the robot's sensor readings.
struct FrameInfo {
    std::string file; ///< relative to the set's folder
    CameraId camera = CameraId::Bottom;
    HeadAngles head;
    double camera_height_mm = 0.0;
    double timestamp_s = 0.0;
    std::string robot_id;
    std::optional<FramePlacement> placement;
    Purpose purpose = Purpose::Free;
    int width = 640;
    int height = 480;
    ImageFormat format = ImageFormat::Png;
};

/// A folder with manifest.xml and frames. See docs/imageset.md.
struct ImageSet {
    static constexpr int kVersion = 1;
    std::string dir;          ///< folder on disk (set by read / write)
    std::string field_preset; ///< e.g. "spl2012"
    std::string robot_id;
    std::vector<FrameInfo> frames;

    /// Reads and validates manifest.xml: every frame file exists, stays inside the folder, has a
    /// known camera, purpose and format. Errors name the file and line.
    static Result<ImageSet> read(const std::string &dir);
    /// Writes manifest.xml atomically (temporary file, then rename). Frames must be saved already.
    Status writeManifest() const;

    /// Loads a frame as BGR (PNG/JPEG decoded, YUYV converted); checks the recorded size.
    Result<cv::Mat> loadBgr(const FrameInfo &frame) const;
    /// Loads a frame as YUYV (CV_8UC2); PNG/JPEG are converted.
    Result<cv::Mat> loadYuyv(const FrameInfo &frame) const;
};

/// Writes frames into a new or empty folder, then the manifest.
class ImageSetWriter
{
public:
    /// Creates dir if needed; refuses a folder that already holds a manifest unless overwrite.
    static Result<ImageSetWriter> create(const std::string &dir, const std::string &field_preset,
                                         const std::string &robot_id, bool overwrite = false);

    /// Saves the image (BGR CV_8UC3 for PNG/JPEG, YUYV CV_8UC2 for raw) under frames/ and
    /// records it; fills in file, width, height.
    Status addFrame(FrameInfo info, const cv::Mat &image);
    /// Writes the manifest and returns the finished set.
    Result<ImageSet> finish();

    const ImageSet &set() const { return m_set; }

private:
    ImageSet m_set;
};

/// A summary for `hmanager-cli info`.
struct ImageSetSummary {
    std::size_t frames = 0;
    std::map<std::string, std::map<std::string, int>> per_camera_purpose; ///< camera -> purpose -> n
    double min_pitch_rad = 0.0;
    double max_pitch_rad = 0.0;
    double min_yaw_rad = 0.0;
    double max_yaw_rad = 0.0;
    std::map<std::string, int> sizes; ///< "640x480" -> n
    std::map<std::string, int> formats;
    bool has_truth = false; ///< a truth.xml lies beside the manifest (never read by fits)
    std::vector<std::string> problems; ///< frames that failed to load or do not match the manifest
};

/// Summarises a set; with decode_frames every frame is loaded and checked against the manifest.
ImageSetSummary summarize(const ImageSet &set, bool decode_frames = true);

} // namespace hm
