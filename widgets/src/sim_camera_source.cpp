#include "hm/widgets/sim_camera_source.h"

#include "hm/widgets/mat_image.h"

#include <QElapsedTimer>

namespace hm::widgets {

SimCameraSource::SimCameraSource(QObject *parent) : QObject(parent) {}

SimCameraSource::~SimCameraSource() = default;

bool SimCameraSource::reset(const QString &field_preset, std::uint64_t truth_seed)
{
    auto field = FieldModel::preset(field_preset.toStdString());
    if (!field) {
        m_error = QString::fromStdString(field.message());
        return false;
    }
    m_truth = SimTruth::random(truth_seed, *field);
    m_renderer = std::make_unique<Renderer>(*field);
    m_error.clear();
    return true;
}

const RenderedFrame &SimCameraSource::frame(CameraId camera) const
{
    return camera == CameraId::Top ? m_top : m_bottom;
}

void SimCameraSource::setHead(double yaw_rad, double pitch_rad)
{
    m_head = {yaw_rad, pitch_rad};
    render();
}

void SimCameraSource::setDegraded(bool degraded)
{
    m_degraded = degraded;
    render();
}

void SimCameraSource::render()
{
    if (!m_truth || !m_renderer)
        return;
    QElapsedTimer timer;
    timer.start();
    RenderOptions options;
    options.degrade = m_degraded;
    ++m_frame_counter;
    m_top = m_renderer->render(*m_truth, CameraId::Top, m_head, 2 * m_frame_counter, options);
    m_bottom = m_renderer->render(*m_truth, CameraId::Bottom, m_head, 2 * m_frame_counter + 1, options);
    emit frameReady(CameraId::Top, toQImage(m_top.bgr));
    emit frameReady(CameraId::Bottom, toQImage(m_bottom.bgr));
    emit rendered(double(timer.nsecsElapsed()) / 1e6);
}

} // namespace hm::widgets
