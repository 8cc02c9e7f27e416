#pragma once

#include "hm/core/blobs.h"
#include "hm/core/corner_detector.h"
#include "hm/core/imageset.h"
#include "hm/core/landmarks.h"
#include "hm/core/line_scan.h"
#include "hm/core/nao_head.h"

#include <QByteArray>
#include <QImage>
#include <QMetaType>
#include <QPolygonF>
#include <QString>

#include <opencv2/core/mat.hpp>

#include <cstdint>
#include <memory>
#include <optional>
#include <vector>

namespace hm::widgets {

/// What the sensors read when a frame was taken, as a robot reports it or a manifest records it.
struct FrameMeta {
    hm::CameraId camera = hm::CameraId::Top;
    hm::HeadAngles head;
    double camera_height_mm = 0.0;
    double timestamp_s = 0.0;
    std::uint32_t sequence = 0;
    std::optional<hm::FramePlacement> placement; ///< from the manifest or the robot panel
    hm::Purpose purpose = hm::Purpose::Free;
    int set_index = -1; ///< index in the opened image set; -1 for a live frame
};

/// A frame as it arrives, not yet decoded: the robot's YUYV or JPEG bytes, or a frame of an image
/// set on disk. Decoding happens on the processing thread, never the UI thread.
struct RawFrame {
    FrameMeta meta;
    enum class Kind { Yuyv, Jpeg, SetFile } kind = Kind::Yuyv;
    int width = 0;
    int height = 0;
    QByteArray bytes;                      ///< Yuyv / Jpeg
    std::shared_ptr<const hm::ImageSet> set; ///< SetFile: the set and its frame
    hm::FrameInfo info;
};

/// A decoded frame: the picture in BGR and, where the camera delivered it, its YUYV bytes (the
/// colours the table classifies, with the pair's shared chroma).
struct CameraFrame {
    FrameMeta meta;
    cv::Mat bgr;  ///< CV_8UC3
    cv::Mat yuyv; ///< CV_8UC2, empty for PNG/JPEG frames
    QImage image; ///< bgr as a QImage for painting
};
using CameraFramePtr = std::shared_ptr<const CameraFrame>;

/// Which overlays the views draw; the processor computes only what is shown.
struct Overlays {
    bool segmentation = false;
    bool blobs = false;
    bool landmarks = false;
    bool lines = false;       ///< detected line crossings and L-corners
    bool field_model = false; ///< the field's lines projected through the configuration
};

/// The field's painted lines projected into a frame through the current configuration.
struct FieldProjection {
    std::vector<QPolygonF> lines; ///< one polyline per visible piece of paint's centre line
};

/// Everything the views show of one frame. Produced in two stages: the segmentation first (what
/// a click on the table changes, shown at once), then blobs, landmarks and lines (complete).
struct ProcessedFrame {
    CameraFramePtr frame;
    std::uint64_t lut_generation = 0; ///< the table edit this was classified with
    std::uint64_t inputs_generation = 0;
    bool complete = false;
    cv::Mat classes;      ///< CV_8UC1 ClassId per pixel (empty without a table)
    QImage segmentation;  ///< ARGB32: classes in their display colours, unknown transparent
    std::vector<hm::Blob> blobs;
    std::optional<hm::Landmarks> landmarks;
    std::vector<hm::LineCrossingPx> line_points;
    std::vector<hm::DetectedJunction> junctions;
    std::optional<FieldProjection> field;
    QString error; ///< why a stage could not run (a frame that does not decode, a missing table)
    double classify_ms = 0.0;
    double analyse_ms = 0.0;
};
using ProcessedFramePtr = std::shared_ptr<const ProcessedFrame>;

} // namespace hm::widgets

Q_DECLARE_METATYPE(hm::widgets::ProcessedFramePtr)
