#include "hm/widgets/robot_panel.h"

#include "hm/core/head_aiming.h"
#include "hm/core/units.h"

#include <QComboBox>
#include <QDoubleSpinBox>
#include <QFormLayout>
#include <QGroupBox>
#include <QHBoxLayout>
#include <QLabel>
#include <QPushButton>
#include <QSettings>
#include <QSlider>
#include <QSpinBox>
#include <QVBoxLayout>

namespace hm::widgets {

namespace {

constexpr int kSliderScale = 10; // sliders step in tenths of a degree
constexpr int kMaxRecent = 8;
constexpr const char *kRecentKey = "robots/recent";

} // namespace

RobotPanel::RobotPanel(hm::net::RobotClient *client, QWidget *parent) : QWidget(parent), m_client(client)
{
    auto *layout = new QVBoxLayout(this);

    auto *link = new QGroupBox(tr("Connection"));
    auto *lf = new QFormLayout(link);
    m_host = new QComboBox;
    m_host->setObjectName("robotHost");
    m_host->setEditable(true);
    m_host->setToolTip(tr("The robot's address, or one of the recent robots"));
    m_host->addItems(recentRobots());
    if (m_host->count() == 0)
        m_host->setEditText("127.0.0.1");
    m_port = new QSpinBox;
    m_port->setObjectName("robotPort");
    m_port->setRange(1, 65535);
    m_port->setValue(5710);
    connect(m_host, QOverload<int>::of(&QComboBox::activated), this, [this](int) {
        const QStringList hp = m_host->currentText().split(':');
        if (hp.size() == 2) {
            m_host->setEditText(hp[0]);
            m_port->setValue(hp[1].toInt());
        }
    });
    m_connect = new QPushButton(tr("Connect"));
    m_connect->setObjectName("robotConnect");
    connect(m_connect, &QPushButton::clicked, this, [this] {
        if (m_client->state() == hm::net::RobotClient::State::Disconnected) {
            emit connectRequested(host(), port());
        } else {
            emit disconnectRequested();
        }
    });
    m_state = new QLabel;
    m_state->setObjectName("robotState");
    m_state->setWordWrap(true);
    m_robot_id = new QLabel(tr("—"));
    m_robot_id->setObjectName("robotId");
    m_config = new QLabel(tr("—"));
    m_config->setObjectName("robotConfig");
    m_config->setWordWrap(true);
    m_config->setTextInteractionFlags(Qt::TextSelectableByMouse);
    lf->addRow(tr("Host"), m_host);
    lf->addRow(tr("Port"), m_port);
    lf->addRow(QString(), m_connect);
    lf->addRow(tr("State"), m_state);
    lf->addRow(tr("Robot"), m_robot_id);
    lf->addRow(tr("Configuration"), m_config);
    m_rate = new QDoubleSpinBox;
    m_rate->setRange(1, 30);
    m_rate->setValue(30);
    m_rate->setSuffix(tr(" frames/s"));
    connect(m_rate, QOverload<double>::of(&QDoubleSpinBox::valueChanged), this, &RobotPanel::streamRateChanged);
    lf->addRow(tr("Stream"), m_rate);
    layout->addWidget(link);

    auto *where = new QGroupBox(tr("Where the robot stands"));
    auto *wf = new QFormLayout(where);
    m_field = new QComboBox;
    m_field->setObjectName("fieldPreset");
    m_field->addItems({"spl2012", "spl2020"});
    connect(m_field, &QComboBox::currentTextChanged, this, &RobotPanel::fieldPresetChanged);
    wf->addRow(tr("Field"), m_field);
    m_placement_known = new QComboBox;
    m_placement_known->addItems({tr("not known"), tr("as entered below")});
    m_placement_known->setToolTip(tr("The field model overlay and recorded frames use the placement when it is known"));
    wf->addRow(tr("Placement"), m_placement_known);
    auto spin = [](double lo, double hi, const QString &suffix) {
        auto *s = new QDoubleSpinBox;
        s->setRange(lo, hi);
        s->setDecimals(0);
        s->setSuffix(suffix);
        return s;
    };
    m_x = spin(-6000, 6000, tr(" mm"));
    m_y = spin(-4500, 4500, tr(" mm"));
    m_heading = spin(-180, 180, tr("°"));
    m_x->setSingleStep(50);
    m_y->setSingleStep(50);
    m_heading->setSingleStep(5);
    wf->addRow(tr("x"), m_x);
    wf->addRow(tr("y"), m_y);
    wf->addRow(tr("Heading"), m_heading);
    auto placementEdited = [this] { emit placementChanged(placement()); };
    for (QDoubleSpinBox *s : {m_x, m_y, m_heading})
        connect(s, QOverload<double>::of(&QDoubleSpinBox::valueChanged), this, [this, placementEdited] {
            m_placement_known->setCurrentIndex(1);
            placementEdited();
        });
    connect(m_placement_known, QOverload<int>::of(&QComboBox::currentIndexChanged), this, placementEdited);
    m_place = new QPushButton(tr("Put the robot there"));
    m_place->setObjectName("robotPlace");
    m_place->setToolTip(tr("A simulated robot moves there (with its hidden put-down error); a real robot "
                           "is put down by hand"));
    connect(m_place, &QPushButton::clicked, this, [this] {
        m_placement_known->setCurrentIndex(1);
        emit placeRequested(*placement());
    });
    wf->addRow(QString(), m_place);
    layout->addWidget(where);

    auto *head = new QGroupBox(tr("Head"));
    auto *hf = new QFormLayout(head);
    const hm::HeadLimits limits;
    m_yaw = new QSlider(Qt::Horizontal);
    m_yaw->setObjectName("headYaw");
    m_yaw->setRange(int(hm::radToDeg(limits.min_yaw_rad) * kSliderScale), int(hm::radToDeg(limits.max_yaw_rad) * kSliderScale));
    m_yaw->setInvertedAppearance(true); // left on the slider turns the head left
    m_pitch = new QSlider(Qt::Horizontal);
    m_pitch->setObjectName("headPitch");
    m_pitch->setRange(int(hm::radToDeg(limits.min_pitch_rad) * kSliderScale),
                      int(hm::radToDeg(limits.max_pitch_rad) * kSliderScale));
    m_yaw_label = new QLabel;
    m_pitch_label = new QLabel;
    m_reading = new QLabel(tr("—"));
    m_reading->setObjectName("headReading");
    hf->addRow(tr("Yaw"), m_yaw);
    hf->addRow(QString(), m_yaw_label);
    hf->addRow(tr("Pitch"), m_pitch);
    hf->addRow(QString(), m_pitch_label);
    hf->addRow(tr("Reading"), m_reading);
    auto *hint = new QLabel(tr("Arrow keys in a camera view move the head; the Look tool turns it to a clicked pixel."));
    hint->setWordWrap(true);
    hint->setStyleSheet("color: gray");
    hf->addRow(hint);
    connect(m_yaw, &QSlider::valueChanged, this, &RobotPanel::onSliderMoved);
    connect(m_pitch, &QSlider::valueChanged, this, &RobotPanel::onSliderMoved);
    layout->addWidget(head);
    layout->addStretch(1);

    connect(m_client, &hm::net::RobotClient::stateChanged, this, &RobotPanel::updateState);
    connect(m_client, &hm::net::RobotClient::connected, this, [this](const hm::net::Hello &hello) {
        m_robot_id->setText(hello.robot_id);
        m_place->setEnabled(hello.capabilities & hm::net::CapPlace);
        if (!(hello.capabilities & hm::net::CapConfigStatus))
            m_config->setText(tr("the robot reports no configuration"));
        m_last_error.clear();
        updateState();
    });
    connect(m_client, &hm::net::RobotClient::disconnected, this, [this](const QString &reason) {
        m_last_error = reason;
        updateState();
    });
    connect(m_client, &hm::net::RobotClient::robotError, this, [this](const hm::net::ErrorMessage &e) {
        // A robot without a configuration module says so when asked for its configuration.
        if (e.code == hm::net::ErrorMessage::Unsupported && e.message.contains("configuration"))
            m_config->setText(e.message);
    });
    connect(m_client, &hm::net::RobotClient::configStatusReceived, this, [this](const hm::net::ConfigStatus &s) {
        QString text = s.loaded ? tr("%1 (sha256 %2…, load %3)").arg(s.robot_id.isEmpty() ? tr("loaded") : s.robot_id,
                                                                    s.digest.left(12)).arg(s.generation)
                                : tr("none loaded");
        if (!s.error.isEmpty())
            text += "\n" + tr("last load failed: %1").arg(s.error);
        m_config->setText(text);
        m_config->setToolTip(s.digest);
    });
    connect(m_client, &hm::net::RobotClient::headStateReceived, this, [this](const hm::net::HeadState &s) {
        m_reading->setText(tr("yaw %1°, pitch %2°%3").arg(hm::radToDeg(s.reading.yaw_rad), 0, 'f', 1)
                               .arg(hm::radToDeg(s.reading.pitch_rad), 0, 'f', 1)
                               .arg(s.settled ? tr(", settled") : QString()));
    });
    onSliderMoved();
    updateState();
}

void RobotPanel::onSliderMoved()
{
    const hm::HeadAngles t = headTarget();
    m_yaw_label->setText(tr("%1° (positive turns left)").arg(hm::radToDeg(t.yaw_rad), 0, 'f', 1));
    m_pitch_label->setText(tr("%1° (positive looks down)").arg(hm::radToDeg(t.pitch_rad), 0, 'f', 1));
    emit headTargetChanged(t);
}

QString RobotPanel::host() const
{
    return m_host->currentText().section(':', 0, 0).trimmed();
}

quint16 RobotPanel::port() const
{
    return quint16(m_port->value());
}

void RobotPanel::setAddress(const QString &host, quint16 port)
{
    m_host->setEditText(host);
    m_port->setValue(port);
}

QString RobotPanel::fieldPreset() const
{
    return m_field->currentText();
}

void RobotPanel::setFieldPreset(const QString &preset)
{
    if (m_field->findText(preset) < 0)
        m_field->addItem(preset);
    m_field->setCurrentText(preset);
}

std::optional<hm::Placement> RobotPanel::placement() const
{
    if (m_placement_known->currentIndex() == 0)
        return std::nullopt;
    return hm::Placement{m_x->value(), m_y->value(), hm::degToRad(m_heading->value())};
}

void RobotPanel::setPlacement(const hm::Placement &placement)
{
    for (QDoubleSpinBox *s : {m_x, m_y, m_heading})
        s->blockSignals(true);
    m_x->setValue(placement.x_mm);
    m_y->setValue(placement.y_mm);
    m_heading->setValue(hm::radToDeg(placement.heading_rad));
    for (QDoubleSpinBox *s : {m_x, m_y, m_heading})
        s->blockSignals(false);
    m_placement_known->setCurrentIndex(1);
    emit placementChanged(this->placement());
}

double RobotPanel::streamRateHz() const
{
    return m_rate->value();
}

hm::HeadAngles RobotPanel::headTarget() const
{
    return {hm::degToRad(double(m_yaw->value()) / kSliderScale), hm::degToRad(double(m_pitch->value()) / kSliderScale)};
}

void RobotPanel::setHeadTarget(const hm::HeadAngles &target)
{
    // Both sliders, then one command for both axes (a setValue per slider would send two).
    for (QSlider *s : {m_yaw, m_pitch})
        s->blockSignals(true);
    m_yaw->setValue(int(std::lround(hm::radToDeg(target.yaw_rad) * kSliderScale)));
    m_pitch->setValue(int(std::lround(hm::radToDeg(target.pitch_rad) * kSliderScale)));
    for (QSlider *s : {m_yaw, m_pitch})
        s->blockSignals(false);
    onSliderMoved();
}

QStringList RobotPanel::recentRobots() const
{
    return QSettings().value(kRecentKey).toStringList();
}

void RobotPanel::rememberRobot(const QString &host, quint16 port)
{
    QStringList recent = recentRobots();
    const QString entry = host + ":" + QString::number(port);
    recent.removeAll(entry);
    recent.prepend(entry);
    while (recent.size() > kMaxRecent)
        recent.removeLast();
    QSettings().setValue(kRecentKey, recent);
    m_host->blockSignals(true);
    const QString text = m_host->currentText();
    m_host->clear();
    m_host->addItems(recent);
    m_host->setEditText(text);
    m_host->blockSignals(false);
}

void RobotPanel::updateState()
{
    using State = hm::net::RobotClient::State;
    const State s = m_client->state();
    QString text;
    switch (s) {
    case State::Disconnected:
        text = tr("not connected");
        break;
    case State::Connecting:
        text = tr("connecting to %1:%2…").arg(m_client->host()).arg(m_client->port());
        break;
    case State::Connected:
        text = tr("connected to %1:%2").arg(m_client->host()).arg(m_client->port());
        break;
    case State::WaitingToReconnect:
        text = tr("connection lost, reconnecting…");
        break;
    }
    if (s != State::Connected && !m_last_error.isEmpty())
        text += "\n" + m_last_error;
    m_state->setText(text);
    m_state->setStyleSheet(s == State::Connected ? "color: #2a2" : (s == State::Disconnected ? "" : "color: #c60"));
    m_connect->setText(s == State::Disconnected ? tr("Connect") : tr("Disconnect"));
    m_host->setEnabled(s == State::Disconnected);
    m_port->setEnabled(s == State::Disconnected);
    if (s != State::Connected)
        m_place->setEnabled(false);
}

} // namespace hm::widgets
