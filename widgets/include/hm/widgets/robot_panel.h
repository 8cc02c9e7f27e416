#pragma once

#include "hm/core/nao_head.h"
#include "hm/net/robot_client.h"

#include <QWidget>

#include <optional>

class QComboBox;
class QDoubleSpinBox;
class QLabel;
class QPushButton;
class QSlider;
class QSpinBox;

namespace hm::widgets {

/// The robot dock: where the robot is (host, port, recent robots kept in QSettings), the
/// connection's state, the robot's id and the configuration it has loaded, where it stands on
/// the field, and the head sliders. Talks to the window's RobotClient; owns no connection.
class RobotPanel : public QWidget
{
    Q_OBJECT
public:
    explicit RobotPanel(hm::net::RobotClient *client, QWidget *parent = nullptr);

    QString host() const;
    quint16 port() const;
    void setAddress(const QString &host, quint16 port);
    QString fieldPreset() const;
    void setFieldPreset(const QString &preset);
    /// The placement the user entered (where the robot stands; recorded with every frame).
    std::optional<hm::Placement> placement() const;
    void setPlacement(const hm::Placement &placement);
    double streamRateHz() const;
    /// The head target the sliders show; moving them (or setHeadTarget) commands the head.
    hm::HeadAngles headTarget() const;
    void setHeadTarget(const hm::HeadAngles &target);
    /// Recent robots, most recent first ("host:port").
    QStringList recentRobots() const;
    /// Puts a robot first in the recent robots (QSettings), at most eight kept.
    void rememberRobot(const QString &host, quint16 port);

signals:
    void connectRequested(const QString &host, quint16 port);
    void disconnectRequested();
    void fieldPresetChanged(const QString &preset);
    void placementChanged(std::optional<hm::Placement> placement);
    /// "Put the robot there": a simulated robot (CapPlace) is moved to the placement.
    void placeRequested(const hm::Placement &placement);
    void headTargetChanged(const hm::HeadAngles &target);
    void streamRateChanged(double rate_hz);

private:
    void onSliderMoved();
    void updateState();

    hm::net::RobotClient *m_client;
    QComboBox *m_host = nullptr;
    QSpinBox *m_port = nullptr;
    QPushButton *m_connect = nullptr;
    QLabel *m_state = nullptr;
    QLabel *m_robot_id = nullptr;
    QLabel *m_config = nullptr;
    QComboBox *m_field = nullptr;
    QDoubleSpinBox *m_x = nullptr, *m_y = nullptr, *m_heading = nullptr;
    QComboBox *m_placement_known = nullptr;
    QPushButton *m_place = nullptr;
    QSlider *m_yaw = nullptr, *m_pitch = nullptr;
    QLabel *m_yaw_label = nullptr, *m_pitch_label = nullptr;
    QLabel *m_reading = nullptr;
    QDoubleSpinBox *m_rate = nullptr;
    QString m_last_error;
};

} // namespace hm::widgets
