#pragma once

#include "hm/core/nao_head.h"
#include "hm/core/renderer.h"
#include "hm/core/sim_truth.h"

#include <QImage>
#include <QObject>

#include <memory>
#include <optional>

namespace hm::widgets {

/// A camera source backed by the in-process renderer: a simulated robot with a hidden truth.
/// Owns the truth and the head state; re-renders both cameras when the head moves.
class SimCameraSource : public QObject
{
    Q_OBJECT
public:
    explicit SimCameraSource(QObject *parent = nullptr);
    ~SimCameraSource() override;

    /// Loads a field preset and draws a random truth on it; false (with error()) on failure.
    bool reset(const QString &field_preset, std::uint64_t truth_seed);
    const QString &error() const { return m_error; }
    const SimTruth *truth() const { return m_truth ? &*m_truth : nullptr; }
    const HeadAngles &head() const { return m_head; }
    const RenderedFrame &frame(CameraId camera) const;

public slots:
    void setHead(double yaw_rad, double pitch_rad);
    void setDegraded(bool degraded);
    void render();

signals:
    void frameReady(hm::CameraId camera, const QImage &image);
    void rendered(double milliseconds);

private:
    std::unique_ptr<Renderer> m_renderer;
    std::optional<SimTruth> m_truth;
    HeadAngles m_head{0.0, 0.1};
    bool m_degraded = true;
    std::uint64_t m_frame_counter = 0;
    RenderedFrame m_top, m_bottom;
    QString m_error;
};

} // namespace hm::widgets
