#include "hm/net/config_watcher.h"

#ifdef HM_HAVE_ROBOT_CONFIG
#include "hm/core/robot_config.h"
#endif

#include <QCryptographicHash>
#include <QDir>
#include <QFile>
#include <QFileInfo>

#include <cerrno>
#include <cstring>

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

namespace hm::net {

namespace {

/// Reads a regular file of at most ConfigWatcher::kMaxConfigBytes without ever blocking the
/// event loop: opened non-blocking (a FIFO would wait for a writer forever, a device never
/// end), then refused unless fstat says it is a regular file. An error text, or empty.
QString readRegularFile(const QString &file, QByteArray &bytes)
{
    const int fd = ::open(QFile::encodeName(file).constData(), O_RDONLY | O_NONBLOCK | O_CLOEXEC);
    if (fd < 0)
        return QStringLiteral("cannot read %1: %2").arg(file, QString::fromLocal8Bit(std::strerror(errno)));
    QString error;
    struct stat st {};
    if (::fstat(fd, &st) != 0) {
        error = QStringLiteral("cannot read %1: %2").arg(file, QString::fromLocal8Bit(std::strerror(errno)));
    } else if (!S_ISREG(st.st_mode)) {
        error = QStringLiteral("%1 is not a regular file").arg(file);
    } else if (st.st_size > ConfigWatcher::kMaxConfigBytes) {
        error = QStringLiteral("%1 is %2 bytes, more than the limit of %3")
                    .arg(file).arg(qint64(st.st_size)).arg(ConfigWatcher::kMaxConfigBytes);
    } else {
        // At most the limit, even if the file grows while it is read.
        bytes.resize(int(st.st_size));
        qint64 done = 0;
        while (done < bytes.size()) {
            const ssize_t n = ::read(fd, bytes.data() + done, std::size_t(bytes.size() - done));
            if (n < 0 && errno == EINTR)
                continue;
            if (n <= 0)
                break;
            done += n;
        }
        bytes.resize(int(done));
    }
    ::close(fd);
    return error;
}

} // namespace

ConfigWatcher::ConfigWatcher(QString dir, QString name, QObject *parent)
    : QObject(parent), m_dir(std::move(dir)), m_name(std::move(name))
{
    connect(&m_watcher, &QFileSystemWatcher::fileChanged, this, [this] { check(); });
    connect(&m_watcher, &QFileSystemWatcher::directoryChanged, this, [this] { check(); });
    connect(&m_poll, &QTimer::timeout, this, [this] { check(); });
    m_poll.start(500);
    check();
}

QString ConfigWatcher::path() const
{
    return QDir(m_dir).filePath(m_name);
}

void ConfigWatcher::setPollIntervalMs(int interval_ms)
{
    if (interval_ms <= 0)
        m_poll.stop();
    else
        m_poll.start(interval_ms);
}

void ConfigWatcher::rewatch()
{
    // Watches are lost when the file is replaced: add them back every time.
    if (QFileInfo::exists(m_dir) && !m_watcher.directories().contains(m_dir))
        m_watcher.addPath(m_dir);
    const QString file = path();
    if (QFileInfo::exists(file) && !m_watcher.files().contains(file))
        m_watcher.addPath(file);
}

void ConfigWatcher::check()
{
    rewatch();
    const QString file = path();
    QString error;
    QByteArray bytes;
    if (!QFileInfo::exists(file))
        error = QStringLiteral("%1 does not exist").arg(file);
    else
        error = readRegularFile(file, bytes);
    const QString digest = error.isEmpty()
        ? QString::fromLatin1(QCryptographicHash::hash(bytes, QCryptographicHash::Sha256).toHex())
        : QString();
    const QString seen = error.isEmpty() ? digest : error;
    if (seen == m_lastSeenDigest)
        return; // nothing changed since the last look
    m_lastSeenDigest = seen;

    QString robotId;
    if (error.isEmpty()) {
#ifdef HM_HAVE_ROBOT_CONFIG
        auto parsed = hm::RobotConfig::parse(bytes.toStdString(), file.toStdString());
        if (!parsed)
            error = QString::fromStdString(parsed.message());
        else
            robotId = QString::fromStdString(parsed->robot_id);
#else
        // Without the configuration module the simulator only checks that it is XML at all.
        if (!bytes.trimmed().startsWith("<"))
            error = QStringLiteral("%1: not an XML file").arg(file);
#endif
    }
    if (error.isEmpty()) {
        m_status.loaded = true;
        m_status.digest = digest;
        m_status.robot_id = robotId;
        ++m_status.generation;
        m_status.error.clear();
    } else {
        m_status.error = error; // the previous configuration, if any, stays in use
    }
    emit statusChanged(m_status);
}

} // namespace hm::net
