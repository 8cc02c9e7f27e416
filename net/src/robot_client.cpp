#include "hm/net/robot_client.h"

#include "hm/core/yuyv.h"

#include <QEventLoop>
#include <QRandomGenerator>
#include <QTcpSocket>

#include <opencv2/imgcodecs.hpp>

#include <algorithm>
#include <cmath>

namespace hm::net {

namespace {
std::size_t index(CameraId c) { return c == CameraId::Top ? 0 : 1; }
} // namespace

RobotClient::RobotClient(QObject *parent)
    : QObject(parent),
      // Ids start at a random point: head-state broadcasts reach every client of a robot, and two
      // clients counting from 1 would take each other's "settled" for their own.
      m_id(QRandomGenerator::global()->bounded(1u << 30) + 1u)
{
    m_retry.setSingleShot(true);
    connect(&m_retry, &QTimer::timeout, this, [this] { openSocket(); });
}

RobotClient::~RobotClient()
{
    if (m_socket)
        m_socket->disconnect(this);
}

std::uint32_t RobotClient::nextId()
{
    if (++m_id == 0)
        ++m_id; // 0 means "none" on the wire
    return m_id;
}

void RobotClient::setState(State state)
{
    if (m_state == state)
        return;
    m_state = state;
    emit stateChanged(state);
}

void RobotClient::connectToRobot(const QString &host, quint16 port)
{
    m_host = host;
    m_port = port;
    m_wanted = true;
    m_delay_ms = 0;
    m_retry.stop();
    openSocket();
}

void RobotClient::disconnectFromRobot()
{
    m_wanted = false;
    m_retry.stop();
    if (m_socket) {
        m_socket->disconnect(this);
        m_socket->abort();
        m_socket->deleteLater();
        m_socket = nullptr;
    }
    m_pendingImages.clear();
    m_pendingHead.reset();
    m_pendingPlace.reset();
    m_streams = {};
    setState(State::Disconnected);
}

void RobotClient::openSocket()
{
    if (m_socket) {
        m_socket->disconnect(this);
        m_socket->abort();
        m_socket->deleteLater();
    }
    m_decoder = FrameDecoder();
    m_helloSeen = false;
    m_socket = new QTcpSocket(this);
    QTcpSocket *socket = m_socket;
    connect(socket, &QTcpSocket::connected, this, [socket] {
        socket->setSocketOption(QAbstractSocket::LowDelayOption, 1);
        socket->setSocketOption(QAbstractSocket::KeepAliveOption, 1);
    });
    connect(socket, &QTcpSocket::readyRead, this, [this] { onReadyRead(); });
    connect(socket, &QTcpSocket::disconnected, this, [this] { onLost(QStringLiteral("the robot closed the connection")); });
    connect(socket, &QAbstractSocket::errorOccurred, this, [this, socket](QAbstractSocket::SocketError) {
        onLost(socket->errorString());
    });
    setState(State::Connecting);
    socket->connectToHost(m_host, m_port);
}

void RobotClient::onLost(const QString &reason)
{
    if (!m_socket)
        return;
    const bool wasConnected = m_helloSeen;
    m_socket->disconnect(this);
    m_socket->abort();
    m_socket->deleteLater();
    m_socket = nullptr;
    m_helloSeen = false;
    if (wasConnected)
        m_delay_ms = 0; // a connection that worked starts the backoff over
    emit disconnected(reason);
    if (!m_wanted) {
        setState(State::Disconnected);
        return;
    }
    m_delay_ms = m_delay_ms == 0
        ? m_backoff.initial_ms
        : std::min(m_backoff.max_ms, int(std::lround(m_delay_ms * m_backoff.factor)));
    setState(State::WaitingToReconnect);
    emit reconnectScheduled(m_delay_ms);
    m_retry.start(m_delay_ms);
}

void RobotClient::onReadyRead()
{
    QTcpSocket *socket = m_socket;
    m_decoder.feed(socket->readAll());
    while (auto frame = m_decoder.next()) {
        auto message = decodeMessage(*frame);
        if (!message) {
            onLost(QStringLiteral("protocol error: %1").arg(QString::fromStdString(message.message())));
            return;
        }
        handle(*message);
        if (m_socket != socket)
            return; // handled a message that closed or replaced the connection
    }
    if (m_decoder.failed())
        onLost(QStringLiteral("protocol error: %1").arg(m_decoder.error()));
}

void RobotClient::handle(const Message &m)
{
    if (!m_helloSeen) {
        if (auto *hello = std::get_if<Hello>(&m)) {
            m_hello = *hello;
            m_helloSeen = true;
            ++m_connections;
            m_delay_ms = 0;
            setState(State::Connected);
            replay();
            emit connected(m_hello);
        } else if (auto *error = std::get_if<ErrorMessage>(&m)) {
            onLost(QStringLiteral("the robot refused the connection: %1").arg(error->message));
        } else {
            onLost(QStringLiteral("protocol error: the robot sent %1 before hello").arg(toString(typeOf(m))));
        }
        return;
    }
    if (auto *image = std::get_if<Image>(&m)) {
        if (image->request_id != 0 && m_pendingImages.erase(image->request_id) == 0)
            return; // an answer to a request of an earlier connection, already answered
        emit imageReceived(*image);
    } else if (auto *state = std::get_if<HeadState>(&m)) {
        m_headState = *state;
        emit headStateReceived(*state);
        if (state->settled && m_pendingHead && state->command_id == m_pendingHead->command_id) {
            m_pendingHead.reset();
            emit headSettled(*state);
        }
    } else if (auto *status = std::get_if<ConfigStatus>(&m)) {
        m_configStatus = *status;
        emit configStatusReceived(*status);
    } else if (auto *placed = std::get_if<PlaceRobot>(&m)) {
        if (!m_pendingPlace || placed->request_id != m_pendingPlace->request_id)
            return; // an answer of an earlier connection, already answered
        m_pendingPlace.reset();
        emit robotPlaced(*placed);
    } else if (auto *error = std::get_if<ErrorMessage>(&m)) {
        m_pendingImages.erase(error->request_id);
        if (m_pendingHead && error->request_id == m_pendingHead->command_id)
            m_pendingHead.reset();
        if (m_pendingPlace && error->request_id == m_pendingPlace->request_id)
            m_pendingPlace.reset();
        emit robotError(*error);
    } else {
        onLost(QStringLiteral("protocol error: unexpected %1 from the robot").arg(toString(typeOf(m))));
    }
}

void RobotClient::send(const Message &m)
{
    if (m_socket && m_helloSeen)
        m_socket->write(encodeMessageBytes(m));
}

void RobotClient::replay()
{
    for (const auto &s : m_streams)
        if (s)
            send(*s);
    if (m_pendingPlace)
        send(*m_pendingPlace);
    if (m_pendingHead)
        send(*m_pendingHead);
    for (const auto &[id, req] : m_pendingImages)
        send(req);
}

std::uint32_t RobotClient::placeRobot(const Placement &nominal)
{
    PlaceRobot p{nextId(), nominal.x_mm, nominal.y_mm, nominal.heading_rad};
    m_pendingPlace = p;
    send(p);
    return p.request_id;
}

std::uint32_t RobotClient::requestImage(CameraId camera, ImageFormat format)
{
    ImageRequest r{nextId(), camera, format};
    m_pendingImages[r.request_id] = r;
    send(r);
    return r.request_id;
}

void RobotClient::startStream(CameraId camera, double rate_hz, ImageFormat format)
{
    StreamStart s{camera, format, std::clamp(rate_hz, 0.1, kMaxStreamRateHz)};
    m_streams[index(camera)] = s;
    send(s);
}

void RobotClient::stopStream(CameraId camera)
{
    m_streams[index(camera)].reset();
    send(StreamStop{camera});
}

bool RobotClient::isStreaming(CameraId camera) const
{
    return m_streams[index(camera)].has_value();
}

std::uint32_t RobotClient::commandHead(const HeadAngles &target, double max_speed_rad_s)
{
    HeadCommand c{nextId(), target, max_speed_rad_s};
    m_pendingHead = c;
    send(c);
    return c.command_id;
}

void RobotClient::requestHeadState() { send(HeadStateRequest{}); }
void RobotClient::requestConfigStatus() { send(ConfigStatusRequest{}); }

// ---------------------------------------------------------------------------------------------

namespace {

/// Runs a local event loop until finish() or the timeout.
class Waiter
{
public:
    void finish()
    {
        m_done = true;
        m_loop.quit();
    }
    bool wait(int timeout_ms)
    {
        if (!m_done) {
            QTimer::singleShot(timeout_ms, &m_loop, &QEventLoop::quit);
            m_loop.exec();
        }
        return m_done;
    }

private:
    bool m_done = false;
    QEventLoop m_loop;
};

// Waits for the reply to request `id`: `signal` carrying a value that `matches` the request, or
// the robot's error message for it. Returns the reply, or the robot's error text (empty on a
// time-out).
template <typename Reply, typename Signal, typename Match>
std::pair<std::optional<Reply>, std::string> awaitReply(RobotClient &client, Signal signal,
                                                        Match matches, std::uint32_t id,
                                                        int timeout_ms)
{
    std::optional<Reply> got;
    std::string error;
    Waiter waiter;
    auto c1 = QObject::connect(&client, signal, [&](const Reply &r) {
        if (matches(r)) {
            got = r;
            waiter.finish();
        }
    });
    auto c2 = QObject::connect(&client, &RobotClient::robotError, [&](const ErrorMessage &e) {
        if (e.request_id == id) {
            error = e.message.toStdString();
            waiter.finish();
        }
    });
    waiter.wait(timeout_ms);
    QObject::disconnect(c1);
    QObject::disconnect(c2);
    return {got, error};
}

QString where(const RobotClient &c)
{
    return QStringLiteral("%1:%2").arg(c.host()).arg(c.port());
}

} // namespace

Result<Hello> RobotLink::waitConnected(int timeout_ms)
{
    Waiter waiter;
    if (m_client.isConnected())
        waiter.finish();
    QMetaObject::Connection c = QObject::connect(&m_client, &RobotClient::connected, [&] { waiter.finish(); });
    const bool done = waiter.wait(timeout_ms);
    QObject::disconnect(c);
    if (!done)
        return makeError("no connection to the robot at " + where(m_client).toStdString() + " within " +
                         std::to_string(timeout_ms) + " ms");
    return m_client.hello();
}

Result<Image> RobotLink::captureImage(CameraId camera, ImageFormat format, int timeout_ms)
{
    const std::uint32_t id = m_client.requestImage(camera, format);
    auto [got, error] = awaitReply<Image>(
        m_client, &RobotClient::imageReceived, [id](const Image &im) { return im.request_id == id; },
        id, timeout_ms);
    if (got)
        return *got;
    if (!error.empty())
        return makeError("the robot refused an image of the " + toString(camera) + " camera: " + error);
    return makeError("no image from the " + toString(camera) + " camera within " +
                     std::to_string(timeout_ms) + " ms");
}

Result<HeadState> RobotLink::moveHead(const HeadAngles &target, int timeout_ms, double max_speed_rad_s)
{
    const std::uint32_t id = m_client.commandHead(target, max_speed_rad_s);
    auto [got, error] = awaitReply<HeadState>(
        m_client, &RobotClient::headSettled,
        [id](const HeadState &st) { return st.command_id == id; }, id, timeout_ms);
    if (got)
        return *got;
    if (!error.empty())
        return makeError("the robot refused the head command: " + error);
    return makeError("the head did not settle within " + std::to_string(timeout_ms) + " ms");
}

Result<HeadState> RobotLink::readHeadState(int timeout_ms)
{
    std::optional<HeadState> got;
    Waiter waiter;
    auto c = QObject::connect(&m_client, &RobotClient::headStateReceived, [&](const HeadState &s) {
        got = s;
        waiter.finish();
    });
    m_client.requestHeadState();
    waiter.wait(timeout_ms);
    QObject::disconnect(c);
    if (!got)
        return makeError("no head state within " + std::to_string(timeout_ms) + " ms");
    return *got;
}

Status RobotLink::placeRobot(const Placement &nominal, int timeout_ms)
{
    if (!(m_client.hello().capabilities & CapPlace))
        return makeError("robot " + where(m_client).toStdString() +
                         " cannot be put down over the link (no place capability: a real robot is "
                         "moved by hand)");
    const std::uint32_t id = m_client.placeRobot(nominal);
    auto [got, error] = awaitReply<PlaceRobot>(
        m_client, &RobotClient::robotPlaced, [id](const PlaceRobot &p) { return p.request_id == id; },
        id, timeout_ms);
    if (got)
        return {};
    if (!error.empty())
        return makeError("the robot refused to be placed: " + error);
    return makeError("the robot did not report its new placement within " +
                     std::to_string(timeout_ms) + " ms");
}

Result<ConfigStatus> RobotLink::readConfigStatus(int timeout_ms)
{
    m_client.requestConfigStatus();
    return waitForConfig([](const ConfigStatus &) { return true; }, timeout_ms);
}

Result<ConfigStatus> RobotLink::waitForConfig(const std::function<bool(const ConfigStatus &)> &accept,
                                              int timeout_ms)
{
    std::optional<ConfigStatus> got;
    Waiter waiter;
    auto c = QObject::connect(&m_client, &RobotClient::configStatusReceived, [&](const ConfigStatus &s) {
        if (accept(s)) {
            got = s;
            waiter.finish();
        }
    });
    waiter.wait(timeout_ms);
    QObject::disconnect(c);
    if (!got)
        return makeError("no matching configuration status within " + std::to_string(timeout_ms) + " ms");
    return *got;
}

Result<cv::Mat> imageToYuyv(const Image &image)
{
    if (image.format != ImageFormat::Yuyv)
        return makeError("image is " + toString(image.format).toStdString() + ", not YUYV");
    if (image.data.size() != image.width * image.height * 2)
        return makeError("YUYV image data has the wrong size");
    cv::Mat m(image.height, image.width, CV_8UC2);
    std::memcpy(m.data, image.data.constData(), std::size_t(image.data.size()));
    return m;
}

Result<cv::Mat> imageToBgr(const Image &image)
{
    if (image.format == ImageFormat::Yuyv) {
        auto yuyv = imageToYuyv(image);
        if (!yuyv)
            return yuyv.error();
        return yuyvToBgr(*yuyv);
    }
    const cv::Mat buf(1, image.data.size(), CV_8UC1, const_cast<char *>(image.data.constData()));
    cv::Mat bgr = cv::imdecode(buf, cv::IMREAD_COLOR);
    if (bgr.empty())
        return makeError("JPEG image could not be decoded");
    if (bgr.cols != image.width || bgr.rows != image.height)
        return makeError("JPEG is " + std::to_string(bgr.cols) + "x" + std::to_string(bgr.rows) +
                         ", the message says " + std::to_string(image.width) + "x" + std::to_string(image.height));
    return bgr;
}

} // namespace hm::net
