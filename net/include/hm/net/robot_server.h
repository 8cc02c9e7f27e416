#pragma once

#include "hm/net/messages.h"

#include <QHostAddress>
#include <QObject>
#include <QTimer>
#include <QString>

#include <memory>
#include <vector>

class QTcpServer;
class QTcpSocket;

namespace hm::net {

class ConfigWatcher;
class SimRobot;
struct SimFrame;

/// The robot protocol's server side for a simulated robot (docs/protocol.md). Every connection
/// gets Hello first, then is served requests and streams. A connection that sends a frame the
/// codec or the message decoder refuses is closed with the reason logged (and reported through
/// connectionClosed); other connections and the process carry on.
///
/// Back-pressure: a stream never queues more than kMaxQueuedBytes on a socket; frames due while
/// the peer is that far behind are dropped (counted in droppedFrames()), image requests beyond
/// it (or beyond kMaxPendingRequests awaiting a render) are answered Busy, and a connection whose
/// unread replies pass kMaxQueuedBytes + kMaxOverflowBytes is closed: a client that does not
/// read costs memory bounded per connection.
///
/// Timeouts, so that idle or slow clients cannot hold every connection slot: a connection that
/// sends no message for idleTimeoutMs() (and streams nothing) is closed, and so is one that
/// leaves a message half-sent, or its replies unread beyond kMaxQueuedBytes, for
/// slowClientTimeoutMs().
class RobotServer : public QObject
{
    Q_OBJECT
public:
    static constexpr qint64 kMaxQueuedBytes = 8 * 1024 * 1024;
    static constexpr int kMaxConnections = 16;
    static constexpr qint64 kMaxOverflowBytes = 1024 * 1024;
    static constexpr int kMaxPendingRequests = 8; ///< per camera, awaiting a render
    static constexpr int kDefaultIdleTimeoutMs = 300 * 1000; ///< a person may move the robot
    static constexpr int kDefaultSlowClientTimeoutMs = 10 * 1000;

    explicit RobotServer(SimRobot *robot, ConfigWatcher *config = nullptr, QObject *parent = nullptr);
    ~RobotServer() override;

    /// Binds; port 0 picks a free one (serverPort() tells which).
    bool listen(const QHostAddress &address, quint16 port);
    QString errorString() const;
    quint16 serverPort() const;
    QHostAddress serverAddress() const;
    int connectionCount() const;
    /// Both timeouts in ms (> 0); tests shorten them.
    void setTimeouts(int idle_ms, int slow_client_ms);
    int idleTimeoutMs() const { return m_idle_ms; }
    int slowClientTimeoutMs() const { return m_slow_ms; }
    std::uint64_t droppedFrames() const { return m_dropped; }

signals:
    void connectionClosed(const QString &peer, const QString &reason);

private:
    struct Connection;
    struct Stream;

    void onNewConnection();
    void onReadyRead(Connection *c);
    void handle(Connection *c, const Message &m);
    void send(Connection *c, const Message &m);
    void close(Connection *c, const QString &reason);
    void onStreamTick(Connection *c, CameraId camera);
    /// Sends a streamed frame unless it is not newer than the last one; true when sent.
    bool sendStreamed(Connection *c, Stream &s, const std::shared_ptr<const SimFrame> &frame);
    void onFrameRendered(CameraId camera, const std::shared_ptr<const SimFrame> &frame);
    void broadcast(const Message &m);
    /// Closes the connections past a timeout (a timer calls it).
    void checkTimeouts();

    SimRobot *m_robot;
    ConfigWatcher *m_config;
    QTcpServer *m_server;
    std::vector<std::unique_ptr<Connection>> m_connections;
    std::uint64_t m_dropped = 0;
    QTimer *m_watchdog;
    int m_idle_ms = kDefaultIdleTimeoutMs;
    int m_slow_ms = kDefaultSlowClientTimeoutMs;
};

} // namespace hm::net
