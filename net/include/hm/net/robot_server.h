#pragma once

#include "hm/net/messages.h"

#include <QHostAddress>
#include <QObject>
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
/// the peer is that far behind are dropped (counted in droppedFrames()), so a slow client costs
/// memory bounded per connection.
class RobotServer : public QObject
{
    Q_OBJECT
public:
    static constexpr qint64 kMaxQueuedBytes = 8 * 1024 * 1024;
    static constexpr int kMaxConnections = 16;

    explicit RobotServer(SimRobot *robot, ConfigWatcher *config = nullptr, QObject *parent = nullptr);
    ~RobotServer() override;

    /// Binds; port 0 picks a free one (serverPort() tells which).
    bool listen(const QHostAddress &address, quint16 port);
    QString errorString() const;
    quint16 serverPort() const;
    QHostAddress serverAddress() const;
    int connectionCount() const;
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

    SimRobot *m_robot;
    ConfigWatcher *m_config;
    QTcpServer *m_server;
    std::vector<std::unique_ptr<Connection>> m_connections;
    std::uint64_t m_dropped = 0;
};

} // namespace hm::net
