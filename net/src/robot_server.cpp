#include "hm/net/robot_server.h"

#include "hm/net/config_watcher.h"
#include "hm/net/sim_robot.h"

#include <QElapsedTimer>
#include <QTcpServer>
#include <QTcpSocket>
#include <QTimer>

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace hm::net {

namespace {
int index(CameraId c) { return c == CameraId::Top ? 0 : 1; }
} // namespace

struct RobotServer::Stream {
    bool active = false;
    ImageFormat format = ImageFormat::Yuyv;
    QTimer *timer = nullptr; ///< owned by the socket
    bool waiting = false;    ///< a tick found no frame; the next render is sent
    std::shared_ptr<const SimFrame> last_sent; ///< never the same render twice while moving
    double last_time_s = -1.0; ///< capture times sent only grow: an older render is skipped
};

struct RobotServer::Connection {
    QTcpSocket *socket = nullptr; ///< deleteLater'd on close
    QString peer;
    FrameDecoder decoder;
    struct Pending {
        std::uint32_t request_id;
        ImageFormat format;
    };
    std::array<std::vector<Pending>, 2> pending; ///< image requests per camera
    std::array<Stream, 2> streams;
    bool closing = false;
    QElapsedTimer last_message; ///< since the last complete message (or the connect)
    QElapsedTimer partial_since; ///< since a message began arriving; invalid between messages
    QElapsedTimer backlog_since; ///< since the unread replies passed kMaxQueuedBytes; or invalid
};

RobotServer::RobotServer(SimRobot *robot, ConfigWatcher *config, QObject *parent)
    : QObject(parent), m_robot(robot), m_config(config), m_server(new QTcpServer(this)),
      m_watchdog(new QTimer(this))
{
    connect(m_watchdog, &QTimer::timeout, this, [this] { checkTimeouts(); });
    setTimeouts(kDefaultIdleTimeoutMs, kDefaultSlowClientTimeoutMs);
    m_server->setMaxPendingConnections(kMaxConnections);
    connect(m_server, &QTcpServer::newConnection, this, [this] { onNewConnection(); });
    connect(m_robot, &SimRobot::frameRendered, this,
            [this](CameraId camera, std::shared_ptr<const SimFrame> frame) { onFrameRendered(camera, frame); });
    connect(m_robot, &SimRobot::headSettled, this, [this](const HeadState &s) { broadcast(s); });
    if (m_config)
        connect(m_config, &ConfigWatcher::statusChanged, this,
                [this](const ConfigStatus &s) { broadcast(s); });
}

RobotServer::~RobotServer()
{
    for (auto &c : m_connections)
        if (c->socket)
            c->socket->disconnect(this);
}

bool RobotServer::listen(const QHostAddress &address, quint16 port)
{
    return m_server->listen(address, port);
}

QString RobotServer::errorString() const { return m_server->errorString(); }
quint16 RobotServer::serverPort() const { return m_server->serverPort(); }
QHostAddress RobotServer::serverAddress() const { return m_server->serverAddress(); }

void RobotServer::setTimeouts(int idle_ms, int slow_client_ms)
{
    m_idle_ms = std::max(1, idle_ms);
    m_slow_ms = std::max(1, slow_client_ms);
    // Checked four times per the shorter timeout: a connection goes at most a quarter late.
    m_watchdog->start(std::clamp(std::min(m_idle_ms, m_slow_ms) / 4, 10, 1000));
}

void RobotServer::checkTimeouts()
{
    for (auto &conn : m_connections) {
        Connection *c = conn.get();
        if (c->closing)
            continue;
        const bool streaming = c->streams[0].active || c->streams[1].active;
        if (c->socket->bytesToWrite() > kMaxQueuedBytes) {
            if (!c->backlog_since.isValid())
                c->backlog_since.start();
        } else {
            c->backlog_since.invalidate();
        }
        if (c->partial_since.isValid() && c->partial_since.elapsed() > m_slow_ms)
            close(c, QStringLiteral("slow client: a message half-sent for more than %1 ms")
                         .arg(m_slow_ms));
        else if (c->backlog_since.isValid() && c->backlog_since.elapsed() > m_slow_ms)
            close(c, QStringLiteral("slow client: more than %1 bytes of replies unread for more "
                                    "than %2 ms").arg(kMaxQueuedBytes).arg(m_slow_ms));
        else if (!streaming && c->last_message.elapsed() > m_idle_ms)
            close(c, QStringLiteral("idle for more than %1 ms").arg(m_idle_ms));
    }
}

int RobotServer::connectionCount() const
{
    return int(std::count_if(m_connections.begin(), m_connections.end(),
                             [](const auto &c) { return !c->closing; }));
}

void RobotServer::onNewConnection()
{
    while (QTcpSocket *socket = m_server->nextPendingConnection()) {
        const QString peer = QStringLiteral("%1:%2").arg(socket->peerAddress().toString()).arg(socket->peerPort());
        // Full: an idle connection (no message for the slow-client timeout, no stream) gives its
        // slot to the newcomer, so that idle sockets cannot lock well-behaved clients out.
        if (connectionCount() >= kMaxConnections) {
            Connection *idlest = nullptr;
            for (auto &conn : m_connections) {
                Connection *o = conn.get();
                if (o->closing || o->streams[0].active || o->streams[1].active ||
                    o->last_message.elapsed() <= m_slow_ms)
                    continue;
                if (!idlest || o->last_message.elapsed() > idlest->last_message.elapsed())
                    idlest = o;
            }
            if (idlest)
                close(idlest, QStringLiteral("idle, its slot given to a new connection"));
        }
        if (connectionCount() >= kMaxConnections) {
            std::fprintf(stderr, "hm-robot-sim: refusing %s: %d connections already\n",
                         qPrintable(peer), kMaxConnections);
            socket->write(encodeMessageBytes(ErrorMessage{ErrorMessage::Busy, 0,
                                                          QStringLiteral("too many connections")}));
            socket->disconnectFromHost();
            connect(socket, &QTcpSocket::disconnected, socket, &QObject::deleteLater);
            continue;
        }
        auto conn = std::make_unique<Connection>();
        Connection *c = conn.get();
        c->socket = socket;
        c->peer = peer;
        c->last_message.start();
        socket->setSocketOption(QAbstractSocket::LowDelayOption, 1);
        m_connections.push_back(std::move(conn));
        connect(socket, &QTcpSocket::readyRead, this, [this, c] { onReadyRead(c); });
        connect(socket, &QTcpSocket::disconnected, this, [this, c] { close(c, QStringLiteral("peer disconnected")); });
        for (CameraId camera : {CameraId::Top, CameraId::Bottom}) {
            auto *timer = new QTimer(socket);
            timer->setTimerType(Qt::PreciseTimer);
            connect(timer, &QTimer::timeout, this, [this, c, camera] { onStreamTick(c, camera); });
            c->streams[std::size_t(index(camera))].timer = timer;
        }
        send(c, m_robot->hello());
        if (m_config)
            send(c, m_config->status());
    }
}

void RobotServer::onReadyRead(Connection *c)
{
    if (c->closing)
        return;
    c->decoder.feed(c->socket->readAll());
    while (auto frame = c->decoder.next()) {
        c->last_message.start();
        c->partial_since.invalidate();
        auto message = decodeMessage(*frame);
        if (!message) {
            close(c, QString::fromStdString(message.message()));
            return;
        }
        handle(c, *message);
        if (c->closing)
            return;
    }
    if (c->decoder.failed()) {
        close(c, c->decoder.error());
        return;
    }
    // The slow-client clock runs from the first byte of a message to its last.
    if (c->decoder.buffered() == 0)
        c->partial_since.invalidate();
    else if (!c->partial_since.isValid())
        c->partial_since.start();
}

void RobotServer::handle(Connection *c, const Message &m)
{
    if (auto *req = std::get_if<ImageRequest>(&m)) {
        // A client asking faster than it reads: refuse rather than queue its replies.
        auto &pending = c->pending[std::size_t(index(req->camera))];
        if (c->socket->bytesToWrite() > kMaxQueuedBytes ||
            pending.size() >= std::size_t(kMaxPendingRequests)) {
            send(c, ErrorMessage{ErrorMessage::Busy, req->request_id,
                                 QStringLiteral("too many replies unread or requests pending; "
                                                "read the images asked for first")});
            return;
        }
        if (auto frame = m_robot->cachedFrame(req->camera)) {
            send(c, m_robot->makeImage(*frame, req->format, req->request_id));
        } else {
            c->pending[std::size_t(index(req->camera))].push_back({req->request_id, req->format});
            m_robot->requestRender(req->camera);
        }
    } else if (auto *start = std::get_if<StreamStart>(&m)) {
        Stream &s = c->streams[std::size_t(index(start->camera))];
        s.active = true;
        s.format = start->format;
        // The codec keeps the rate within [kMinStreamRateHz, kMaxStreamRateHz]; clamped again
        // so that the period in ms can never overflow.
        const double rate_hz = std::clamp(start->rate_hz, kMinStreamRateHz, kMaxStreamRateHz);
        s.timer->start(std::max(1, int(std::lround(1000.0 / rate_hz))));
        onStreamTick(c, start->camera); // first frame now, not one period later
    } else if (auto *stop = std::get_if<StreamStop>(&m)) {
        Stream &s = c->streams[std::size_t(index(stop->camera))];
        s.active = false;
        s.waiting = false;
        s.timer->stop();
    } else if (auto *cmd = std::get_if<HeadCommand>(&m)) {
        if (auto error = m_robot->commandHead(*cmd))
            send(c, *error);
    } else if (std::holds_alternative<HeadStateRequest>(m)) {
        send(c, m_robot->headState());
    } else if (auto *place = std::get_if<PlaceRobot>(&m)) {
        m_robot->place({place->x_mm, place->y_mm, place->heading_rad});
        send(c, *place); // the robot stands there now
    } else if (std::holds_alternative<ConfigStatusRequest>(m)) {
        if (m_config)
            send(c, m_config->status());
        else
            send(c, ErrorMessage{ErrorMessage::Unsupported, 0,
                                 QStringLiteral("this robot runs without a configuration directory")});
    } else {
        // Hello, Image, HeadState, ConfigStatus only travel robot -> client.
        close(c, QStringLiteral("unexpected %1 message from a client").arg(toString(typeOf(m))));
    }
}

void RobotServer::onStreamTick(Connection *c, CameraId camera)
{
    Stream &s = c->streams[std::size_t(index(camera))];
    if (!s.active || c->closing)
        return;
    if (c->socket->bytesToWrite() > kMaxQueuedBytes) {
        ++m_dropped; // the peer is behind: skip this frame rather than queue without bound
        return;
    }
    if (auto frame = m_robot->cachedFrame(camera)) {
        if (sendStreamed(c, s, frame))
            return;
    }
    // The head moves (or nothing is rendered yet): keep the renderer busy, and send the newest
    // render this stream has not sent, as a camera delivers at its rate whatever the head does.
    m_robot->requestRender(camera);
    auto latest = m_robot->latestFrame(camera);
    s.waiting = !(latest && latest != s.last_sent && sendStreamed(c, s, latest));
}

bool RobotServer::sendStreamed(Connection *c, Stream &s, const std::shared_ptr<const SimFrame> &frame)
{
    // A render that started before the last frame sent (a variant of the old position while the
    // head begins to move, say) would take the stream back in time: wait for a newer one.
    const double t = m_robot->captureTime(*frame);
    if (t <= s.last_time_s)
        return false;
    Image m = m_robot->makeImage(*frame, s.format, 0);
    m.timestamp_s = t;
    s.waiting = false;
    s.last_sent = frame;
    s.last_time_s = t;
    send(c, m);
    return true;
}

void RobotServer::onFrameRendered(CameraId camera, const std::shared_ptr<const SimFrame> &frame)
{
    const auto i = std::size_t(index(camera));
    for (auto &conn : m_connections) {
        Connection *c = conn.get();
        if (c->closing)
            continue;
        auto pending = std::move(c->pending[i]);
        c->pending[i].clear();
        for (const auto &p : pending)
            send(c, m_robot->makeImage(*frame, p.format, p.request_id));
        Stream &s = c->streams[i];
        if (s.active && s.waiting)
            sendStreamed(c, s, frame);
    }
}

void RobotServer::send(Connection *c, const Message &m)
{
    if (c->closing)
        return;
    // Whatever else queues replies (Busy errors, head states), a peer that reads none of them
    // is dropped before it costs more than this.
    if (c->socket->bytesToWrite() > kMaxQueuedBytes + kMaxOverflowBytes) {
        close(c, QStringLiteral("does not read its replies (%1 bytes queued)")
                     .arg(c->socket->bytesToWrite()));
        return;
    }
    c->socket->write(encodeMessageBytes(m));
}

void RobotServer::broadcast(const Message &m)
{
    for (auto &c : m_connections)
        send(c.get(), m);
}

void RobotServer::close(Connection *c, const QString &reason)
{
    if (c->closing)
        return;
    c->closing = true;
    std::fprintf(stderr, "hm-robot-sim: closing connection from %s: %s\n", qPrintable(c->peer),
                 qPrintable(reason));
    emit connectionClosed(c->peer, reason);
    QTcpSocket *socket = c->socket;
    socket->disconnect(this);
    for (auto &s : c->streams)
        s.timer->stop();
    socket->abort();
    socket->deleteLater();
    // The Connection may be on the call stack (onReadyRead): free it from the event loop.
    QTimer::singleShot(0, this, [this, c] {
        m_connections.erase(std::remove_if(m_connections.begin(), m_connections.end(),
                                           [c](const auto &p) { return p.get() == c; }),
                            m_connections.end());
    });
}

} // namespace hm::net
