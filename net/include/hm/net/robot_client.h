#pragma once

#include "hm/core/result.h"
#include "hm/net/messages.h"

#include <QObject>
#include <QString>
#include <QTimer>

#include <opencv2/core/mat.hpp>

#include <array>
#include <functional>
#include <map>
#include <optional>

class QTcpSocket;

namespace hm::net {

/// Client side of the robot protocol, asynchronous, on the Qt event loop.
///
/// The caller's intent survives the connection: image requests not yet answered, the head
/// command not yet settled and the running streams are kept here and sent again after every
/// (re)connection, so a caller never has to notice a reconnect to get what it asked for. A lost
/// connection (peer closed, network error, or a frame the decoder refuses) is reported by
/// disconnected() and retried with exponential backoff until disconnectFromRobot().
class RobotClient : public QObject
{
    Q_OBJECT
public:
    enum class State { Disconnected, Connecting, Connected, WaitingToReconnect };
    Q_ENUM(State)

    struct Backoff {
        int initial_ms = 100;
        int max_ms = 5000;
        double factor = 2.0;
    };

    explicit RobotClient(QObject *parent = nullptr);
    ~RobotClient() override;

    void setBackoff(const Backoff &backoff) { m_backoff = backoff; }
    /// Connects and keeps reconnecting until disconnectFromRobot().
    void connectToRobot(const QString &host, quint16 port);
    /// Closes and stops reconnecting. Pending requests and streams are forgotten.
    void disconnectFromRobot();

    State state() const { return m_state; }
    bool isConnected() const { return m_state == State::Connected; }
    QString host() const { return m_host; }
    quint16 port() const { return m_port; }
    /// What the robot said in its last Hello (empty before the first connection).
    const Hello &hello() const { return m_hello; }
    const std::optional<HeadState> &lastHeadState() const { return m_headState; }
    const std::optional<ConfigStatus> &lastConfigStatus() const { return m_configStatus; }
    int connectionCount() const { return m_connections; }

    /// Asks for one image; imageReceived() carries the returned id. Kept until answered.
    std::uint32_t requestImage(CameraId camera, ImageFormat format = ImageFormat::Yuyv);
    /// Starts (or changes) a stream; it keeps running across reconnections until stopStream().
    void startStream(CameraId camera, double rate_hz, ImageFormat format = ImageFormat::Yuyv);
    void stopStream(CameraId camera);
    bool isStreaming(CameraId camera) const;
    /// Moves the head to sensor readings; headSettled() with this id follows when it got there.
    /// A newer command replaces an unsettled older one.
    std::uint32_t commandHead(const HeadAngles &target, double max_speed_rad_s = 0.0);
    void requestHeadState();
    void requestConfigStatus();
    /// Puts the robot down at a nominal placement (robots with CapPlace: a simulator);
    /// robotPlaced() with this id follows. Kept, and sent again after a reconnection, until answered.
    std::uint32_t placeRobot(const Placement &nominal);

signals:
    void stateChanged(hm::net::RobotClient::State state);
    void connected(const hm::net::Hello &hello);
    void disconnected(const QString &reason);
    void reconnectScheduled(int delay_ms);
    void imageReceived(const hm::net::Image &image);
    void headStateReceived(const hm::net::HeadState &state);
    void headSettled(const hm::net::HeadState &state);
    void configStatusReceived(const hm::net::ConfigStatus &status);
    void robotPlaced(const hm::net::PlaceRobot &placed);
    /// The robot refused a request (the connection stays up).
    void robotError(const hm::net::ErrorMessage &error);

private:
    void setState(State state);
    void openSocket();
    void onReadyRead();
    void onLost(const QString &reason);
    void handle(const Message &m);
    void send(const Message &m);
    void replay();
    std::uint32_t nextId();

    QTcpSocket *m_socket = nullptr;
    FrameDecoder m_decoder;
    QString m_host;
    quint16 m_port = 0;
    State m_state = State::Disconnected;
    bool m_helloSeen = false;
    bool m_wanted = false;
    Backoff m_backoff;
    int m_delay_ms = 0;
    QTimer m_retry;
    int m_connections = 0;
    std::uint32_t m_id;

    Hello m_hello;
    std::optional<HeadState> m_headState;
    std::optional<ConfigStatus> m_configStatus;
    std::map<std::uint32_t, ImageRequest> m_pendingImages;
    std::optional<HeadCommand> m_pendingHead;
    std::optional<PlaceRobot> m_pendingPlace;
    std::array<std::optional<StreamStart>, 2> m_streams;
};

/// Synchronous use of a RobotClient for headless commands (hmanager-cli calibrate): each call
/// runs the event loop until the answer arrives, the robot refuses, or the timeout passes.
/// Reconnections in between are invisible (RobotClient replays what is pending).
class RobotLink
{
public:
    explicit RobotLink(RobotClient &client) : m_client(client) {}

    Result<Hello> waitConnected(int timeout_ms);
    Result<Image> captureImage(CameraId camera, ImageFormat format, int timeout_ms);
    /// Commands the head and returns the settled head state (readings with encoder noise).
    Result<HeadState> moveHead(const HeadAngles &target, int timeout_ms, double max_speed_rad_s = 0.0);
    Result<HeadState> readHeadState(int timeout_ms);
    Result<ConfigStatus> readConfigStatus(int timeout_ms);
    /// Puts the robot down at a nominal placement and waits until it stands there; fails at once
    /// for a robot without CapPlace (a real robot is put down by a person).
    Status placeRobot(const Placement &nominal, int timeout_ms);
    /// Waits until a ConfigStatus satisfying `accept` arrives (e.g. a new digest after a push).
    Result<ConfigStatus> waitForConfig(const std::function<bool(const ConfigStatus &)> &accept,
                                       int timeout_ms);

private:
    RobotClient &m_client;
};

/// The picture of an Image as BGR (CV_8UC3): YUYV converted (BT.601 full range), JPEG decoded.
Result<cv::Mat> imageToBgr(const Image &image);
/// The YUYV bytes as a CV_8UC2 Mat (a copy); fails for JPEG.
Result<cv::Mat> imageToYuyv(const Image &image);

} // namespace hm::net
