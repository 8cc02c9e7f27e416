#include "hm/net/config_watcher.h"

#ifdef HM_HAVE_ROBOT_CONFIG
#include "hm/core/robot_config.h"
#endif

#include <QCryptographicHash>
#include <QDir>
#include <QFile>
#include <QFileInfo>

namespace hm::net {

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
    QFile f(file);
    QString error;
    QByteArray bytes;
    if (!f.exists()) {
        error = QStringLiteral("%1 does not exist").arg(file);
    } else if (f.size() > kMaxConfigBytes) {
        error = QStringLiteral("%1 is %2 bytes, more than the limit of %3")
                    .arg(file).arg(f.size()).arg(kMaxConfigBytes);
    } else if (!f.open(QIODevice::ReadOnly)) {
        error = QStringLiteral("cannot read %1: %2").arg(file, f.errorString());
    } else {
        bytes = f.read(kMaxConfigBytes + 1);
    }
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
