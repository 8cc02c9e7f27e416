#pragma once

#include "hm/widgets/camera_frame.h"

#include "hm/core/field_model.h"
#include "hm/core/landmark_profiles.h"
#include "hm/core/lut.h"
#include "hm/core/robot_config.h"

#include <QObject>

#include <array>
#include <memory>
#include <optional>

namespace hm::widgets {

/// Decodes, classifies and analyses frames off the UI thread: one worker thread per camera, so
/// both cameras keep their rate. Each worker holds the newest frame of its camera and drops older
/// ones it had no time for. A change of the table, profiles, configuration, placement or overlays
/// processes the frame in view again, so the views always show the current inputs.
///
/// Results come in two stages (processed()): the segmentation first, as soon as the table is
/// applied (what a click on the table changes), then the complete analysis. A worker whose
/// inputs changed meanwhile (a click on the table) skips the second stage of the older ones.
class FrameProcessor : public QObject
{
    Q_OBJECT
public:
    explicit FrameProcessor(QObject *parent = nullptr);
    ~FrameProcessor() override;

    /// A new frame of its camera (replaces one not yet taken up).
    void submit(RawFrame raw);
    /// generation identifies the edit (ProcessedFrame::lut_generation), for tests and benchmarks.
    void setLut(std::shared_ptr<const hm::ColourLut> lut, std::uint64_t generation);
    void setProfiles(std::shared_ptr<const hm::LandmarkProfiles> profiles);
    void setConfig(std::shared_ptr<const hm::RobotConfig> config);
    void setField(std::shared_ptr<const hm::FieldModel> field);
    /// Where a live robot stands (the robot panel's placement); frames of a set carry their own.
    void setLivePlacement(std::optional<hm::Placement> placement);
    void setOverlays(const Overlays &overlays);
    /// Forgets the frames (another robot or set is opened).
    void clear();

    /// True when no work is queued or running (tests and screenshots wait for it).
    bool isIdle() const;

signals:
    void processed(hm::widgets::ProcessedFramePtr result);

private:
    class Worker;
    std::array<std::unique_ptr<Worker>, 2> m_workers;
};

/// The stages, callable alone (the workers use them; tests and benchmarks may too).
hm::Result<CameraFramePtr> decodeFrame(const RawFrame &raw);
/// Class image in display colours with unknown pixels transparent (ARGB32).
QImage segmentationImage(const hm::ColourLut &lut, const cv::Mat &classes);
/// The field's lines and circles as seen through a posed camera from a placement, as polylines
/// in distorted pixels (pieces outside the image dropped).
FieldProjection projectField(const hm::FieldModel &field, const hm::CameraView &view,
                             const hm::Placement &placement);
/// The camera as a configuration calibrated it at the frame's readings (nominal without one).
hm::CameraView frameView(const hm::RobotConfig *config, const FrameMeta &meta, int width, int height);

} // namespace hm::widgets
