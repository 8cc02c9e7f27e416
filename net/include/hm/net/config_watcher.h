#pragma once

#include "hm/net/messages.h"

#include <QFileSystemWatcher>
#include <QObject>
#include <QString>
#include <QTimer>

namespace hm::net {

/// The robot-side configuration module of the simulated robot: loads DIR/NAME (the hmanager
/// robot configuration XML) and reloads it whenever it changes, as the module on a Nao would.
///
/// Changes are noticed by QFileSystemWatcher on the file and its folder (a push replaces the file
/// by rename, which a watch on the file alone misses) and, because inotify is not available
/// everywhere (network and overlay file systems), by polling as well. A reload happens only when
/// the bytes' digest changed. A file that cannot be read or parsed keeps the previous
/// configuration in use and reports why in status().error — a robot keeps playing on the
/// configuration it has.
class ConfigWatcher : public QObject
{
    Q_OBJECT
public:
    static constexpr qint64 kMaxConfigBytes = 16 * 1024 * 1024;

    ConfigWatcher(QString dir, QString name, QObject *parent = nullptr);

    const ConfigStatus &status() const { return m_status; }
    QString path() const;
    /// Poll interval of the fallback; 0 disables polling.
    void setPollIntervalMs(int interval_ms);
    /// Reads the file now (also called by the watchers and the poll timer).
    void check();

signals:
    /// The status changed: a new configuration was loaded or a reload failed.
    void statusChanged(const hm::net::ConfigStatus &status);

private:
    void rewatch();

    QString m_dir;
    QString m_name;
    QFileSystemWatcher m_watcher;
    QTimer m_poll;
    ConfigStatus m_status;
    QString m_lastSeenDigest; ///< of the bytes last looked at, loadable or not
};

} // namespace hm::net
