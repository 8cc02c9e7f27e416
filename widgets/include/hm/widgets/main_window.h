#pragma once

#include <QMainWindow>

class QComboBox;
class QLabel;
class QSlider;
class QSpinBox;

namespace hm::widgets {

class ImageView;
class SimCameraSource;

/// The workbench window: both cameras of the robot and the head controls.
class MainWindow : public QMainWindow
{
    Q_OBJECT
public:
    explicit MainWindow(QWidget *parent = nullptr);

    SimCameraSource *source() const { return m_source; }
    ImageView *view(bool top) const { return top ? m_top_view : m_bottom_view; }
    /// Loads the robot (field preset + truth seed) and renders; shows an error dialog on failure.
    bool loadRobot(const QString &field_preset, quint64 truth_seed);

private:
    void buildControls();
    void onHeadSliderMoved();
    void saveFrames();

    SimCameraSource *m_source = nullptr;
    ImageView *m_top_view = nullptr;
    ImageView *m_bottom_view = nullptr;
    QSlider *m_yaw = nullptr;
    QSlider *m_pitch = nullptr;
    QLabel *m_yaw_label = nullptr;
    QLabel *m_pitch_label = nullptr;
    QComboBox *m_field = nullptr;
    QSpinBox *m_seed = nullptr;
    QLabel *m_status_pixel = nullptr;
    QLabel *m_status_render = nullptr;
};

} // namespace hm::widgets
