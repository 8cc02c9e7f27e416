#include "hm/net/ssh_deploy.h"

#include <QDateTime>
#include <QDir>
#include <QRandomGenerator>

#include <libssh/libssh.h>
#include <libssh/sftp.h>

#include <fcntl.h>
#include <sys/socket.h>

#include <algorithm>

namespace hm::net {

namespace {

constexpr int kChunkBytes = 32 * 1024;
constexpr qint64 kMaxCommandOutput = 1024 * 1024;
const QString kBackupInfix = QStringLiteral(".bak-");

Error err(const QString &message) { return makeError(message.toStdString()); }

} // namespace

QString shellQuote(const QString &s)
{
    QString out = s;
    out.replace(QLatin1Char('\''), QStringLiteral("'\\''"));
    return QLatin1Char('\'') + out + QLatin1Char('\'');
}

QString backupTimestamp()
{
    return QDateTime::currentDateTimeUtc().toString(QStringLiteral("yyyyMMdd'T'HHmmss.zzz'Z'"));
}

Status RemoteConfigPath::validate() const
{
    if (name.isEmpty() || name.contains(QLatin1Char('/')) || name.startsWith(QLatin1Char('.')) ||
        name.contains(kBackupInfix))
        return err(QStringLiteral("remote file name '%1' must be a plain name, not starting with '.'"
                                  " nor containing '/' or '%2'").arg(name, kBackupInfix));
    for (const QString &s : {dir, name})
        for (QChar c : s)
            if (c == QChar(0) || c == QLatin1Char('\n') || c == QLatin1Char('\r'))
                return err(QStringLiteral("remote path '%1' contains a control character").arg(file()));
    if (dir.isEmpty())
        return err(QStringLiteral("remote folder is empty (use '.' for the login folder)"));
    return {};
}

struct SshSession::Impl {
    ssh_session session = nullptr;
    sftp_session sftp = nullptr;
    bool connected = false;

    ~Impl()
    {
        if (sftp)
            sftp_free(sftp);
        if (session) {
            if (connected)
                ssh_disconnect(session);
            ssh_free(session);
        }
    }
    QString sshError() const { return QString::fromUtf8(ssh_get_error(session)); }
    QString sftpError(const QString &what) const
    {
        return QStringLiteral("%1: %2 (sftp error %3)").arg(what, sshError()).arg(sftp_get_error(sftp));
    }
};

SshSession::SshSession(SshTarget target) : m_target(std::move(target)), m_impl(std::make_unique<Impl>()) {}

SshSession::~SshSession() = default;

bool SshSession::isConnected() const
{
    return m_impl->connected && ssh_is_connected(m_impl->session);
}

Status SshSession::connect()
{
    Impl &d = *m_impl;
    const QString where = QStringLiteral("%1:%2").arg(m_target.host).arg(m_target.port);
    d.session = ssh_new();
    if (!d.session)
        return err(QStringLiteral("cannot create an SSH session"));
    const QByteArray host = m_target.host.toUtf8();
    const unsigned int port = unsigned(m_target.port);
    const long timeout = m_target.timeout_s;
    const bool no = false;
    const QByteArray knownHosts = (m_target.known_hosts_file.isEmpty()
                                       ? QDir::homePath() + QStringLiteral("/.ssh/known_hosts")
                                       : m_target.known_hosts_file).toLocal8Bit();
    ssh_options_set(d.session, SSH_OPTIONS_HOST, host.constData());
    ssh_options_set(d.session, SSH_OPTIONS_PORT, &port);
    ssh_options_set(d.session, SSH_OPTIONS_TIMEOUT, &timeout);
    // Only what the caller says counts: no ~/.ssh/config, no system-wide known_hosts, so a test
    // or a user's explicit --known-hosts is the whole truth about which keys are trusted.
    ssh_options_set(d.session, SSH_OPTIONS_PROCESS_CONFIG, &no);
    ssh_options_set(d.session, SSH_OPTIONS_KNOWNHOSTS, knownHosts.constData());
    ssh_options_set(d.session, SSH_OPTIONS_GLOBAL_KNOWNHOSTS, "/dev/null");
    if (!m_target.user.isEmpty()) {
        const QByteArray user = m_target.user.toUtf8();
        ssh_options_set(d.session, SSH_OPTIONS_USER, user.constData());
    }
    if (ssh_connect(d.session) != SSH_OK)
        return err(QStringLiteral("cannot connect to %1: %2").arg(where, d.sshError()));
    d.connected = true;

    // Host key.
    ssh_key key = nullptr;
    if (ssh_get_server_publickey(d.session, &key) != SSH_OK)
        return err(QStringLiteral("%1 sent no host key: %2").arg(where, d.sshError()));
    unsigned char *hash = nullptr;
    size_t hashLen = 0;
    if (ssh_get_publickey_hash(key, SSH_PUBLICKEY_HASH_SHA256, &hash, &hashLen) == 0) {
        char *fp = ssh_get_fingerprint_hash(SSH_PUBLICKEY_HASH_SHA256, hash, hashLen);
        m_hostKey.fingerprint = QString::fromLatin1(fp);
        ssh_string_free_char(fp);
        ssh_clean_pubkey_hash(&hash);
    }
    m_hostKey.key_type = QString::fromLatin1(ssh_key_type_to_char(ssh_key_type(key)));
    ssh_key_free(key);
    const QString file = QString::fromLocal8Bit(knownHosts);
    switch (ssh_session_is_known_server(d.session)) {
    case SSH_KNOWN_HOSTS_OK:
        m_hostKey.verdict = HostKeyCheck::Verdict::Known;
        break;
    case SSH_KNOWN_HOSTS_CHANGED:
    case SSH_KNOWN_HOSTS_OTHER:
        m_hostKey.verdict = HostKeyCheck::Verdict::Changed;
        return err(QStringLiteral("REFUSED: the host key of %1 is not the one %2 holds for it (now %3 %4). "
                                  "Someone may be intercepting the connection. If the robot was "
                                  "reinstalled, remove its line from %2 and connect again.")
                       .arg(where, file, m_hostKey.key_type, m_hostKey.fingerprint));
    case SSH_KNOWN_HOSTS_NOT_FOUND:
    case SSH_KNOWN_HOSTS_UNKNOWN:
        if (!m_target.accept_new_host_key) {
            m_hostKey.verdict = HostKeyCheck::Verdict::Unknown;
            return err(QStringLiteral("the host key of %1 is unknown: %2 %3. Compare it with the "
                                      "robot's (ssh-keygen -lf /etc/ssh/ssh_host_*_key.pub on the "
                                      "robot) and accept it to add it to %4.")
                           .arg(where, m_hostKey.key_type, m_hostKey.fingerprint, file));
        }
        if (ssh_session_update_known_hosts(d.session) != SSH_OK) {
            m_hostKey.verdict = HostKeyCheck::Verdict::Error;
            return err(QStringLiteral("cannot add the host key of %1 to %2: %3").arg(where, file, d.sshError()));
        }
        m_hostKey.verdict = HostKeyCheck::Verdict::AcceptedNew;
        break;
    case SSH_KNOWN_HOSTS_ERROR:
        m_hostKey.verdict = HostKeyCheck::Verdict::Error;
        return err(QStringLiteral("cannot check the host key of %1 against %2: %3").arg(where, file, d.sshError()));
    }

    // Authentication: key file, or agent then default keys. Never a password.
    int rc = SSH_AUTH_DENIED;
    if (!m_target.identity_file.isEmpty()) {
        ssh_key priv = nullptr;
        const QByteArray path = m_target.identity_file.toLocal8Bit();
        if (ssh_pki_import_privkey_file(path.constData(), nullptr, nullptr, nullptr, &priv) != SSH_OK)
            return err(QStringLiteral("cannot load the private key %1 (a passphrase-protected key must be "
                                      "loaded into ssh-agent instead)").arg(m_target.identity_file));
        rc = ssh_userauth_publickey(d.session, nullptr, priv);
        ssh_key_free(priv);
    } else {
        rc = ssh_userauth_agent(d.session, nullptr);
        if (rc != SSH_AUTH_SUCCESS)
            rc = ssh_userauth_publickey_auto(d.session, nullptr, nullptr);
    }
    if (rc != SSH_AUTH_SUCCESS)
        return err(QStringLiteral("%1 refused the key%2: %3")
                       .arg(where,
                            m_target.identity_file.isEmpty() ? QStringLiteral("s of ssh-agent and ~/.ssh")
                                                              : QStringLiteral(" ") + m_target.identity_file,
                            d.sshError()));

    d.sftp = sftp_new(d.session);
    if (!d.sftp || sftp_init(d.sftp) != SSH_OK)
        return err(QStringLiteral("%1 offers no SFTP: %2").arg(where, d.sshError()));
    return {};
}

Result<QString> SshSession::run(const QString &command)
{
    Impl &d = *m_impl;
    if (!isConnected())
        return err(QStringLiteral("not connected"));
    ssh_channel channel = ssh_channel_new(d.session);
    if (!channel)
        return err(QStringLiteral("cannot open a channel: %1").arg(d.sshError()));
    auto cleanup = [channel] {
        ssh_channel_close(channel);
        ssh_channel_free(channel);
    };
    const QByteArray cmd = command.toUtf8();
    if (ssh_channel_open_session(channel) != SSH_OK || ssh_channel_request_exec(channel, cmd.constData()) != SSH_OK) {
        const QString e = d.sshError();
        cleanup();
        return err(QStringLiteral("cannot run a command on the robot: %1").arg(e));
    }
    QByteArray out, errOut;
    char buf[4096];
    for (int stream : {0, 1}) {
        QByteArray &target = stream == 0 ? out : errOut;
        for (;;) {
            const int n = ssh_channel_read(channel, buf, sizeof buf, stream);
            if (n == SSH_ERROR) {
                const QString e = d.sshError();
                cleanup();
                return err(QStringLiteral("lost the connection while running a command: %1").arg(e));
            }
            if (n <= 0)
                break;
            if (target.size() < kMaxCommandOutput)
                target.append(buf, n);
        }
    }
    ssh_channel_send_eof(channel);
    const int status = ssh_channel_get_exit_status(channel);
    cleanup();
    if (status != 0)
        return err(QStringLiteral("command exited with status %1: %2")
                       .arg(status).arg(QString::fromUtf8(errOut).trimmed()));
    return QString::fromUtf8(out);
}

Result<PushReport> SshSession::push(const QByteArray &bytes, const RemoteConfigPath &path,
                                    const PushOptions &options)
{
    Impl &d = *m_impl;
    if (auto ok = path.validate(); !ok)
        return Error{ok.message()};
    if (!isConnected() || !d.sftp)
        return err(QStringLiteral("not connected"));
    const QString dirQ = shellQuote(path.dir);
    // Folder, and the leftovers of pushes that were cut off.
    if (auto r = run(QStringLiteral("mkdir -p -- %1 && cd -- %1 && rm -f -- .%2.upload-*")
                         .arg(dirQ, shellQuote(path.name))); !r)
        return err(QStringLiteral("cannot prepare %1 on the robot: %2").arg(path.dir, QString::fromStdString(r.message())));

    const QString tmpName = QStringLiteral(".%1.upload-%2")
                                .arg(path.name)
                                .arg(QRandomGenerator::global()->generate64(), 16, 16, QLatin1Char('0'));
    const QByteArray tmpPath = (path.dir + QLatin1Char('/') + tmpName).toUtf8();
    sftp_file f = sftp_open(d.sftp, tmpPath.constData(), O_WRONLY | O_CREAT | O_EXCL, 0644);
    if (!f)
        return err(d.sftpError(QStringLiteral("cannot create %1 on the robot").arg(QString::fromUtf8(tmpPath))));
    qint64 sent = 0;
    while (sent < bytes.size()) {
        const int n = int(std::min<qint64>(kChunkBytes, bytes.size() - sent));
        const ssize_t w = sftp_write(f, bytes.constData() + sent, std::size_t(n));
        if (w != n) {
            const QString e = d.sftpError(QStringLiteral("upload to %1 failed after %2 of %3 bytes")
                                              .arg(QString::fromUtf8(tmpPath)).arg(sent).arg(bytes.size()));
            sftp_close(f);
            return err(e + QStringLiteral("; the robot's %1 is unchanged").arg(path.file()));
        }
        sent += n;
        if (options.progress && !options.progress(sent, bytes.size())) {
            sftp_close(f);
            sftp_unlink(d.sftp, tmpPath.constData());
            return err(QStringLiteral("upload cancelled; the robot's %1 is unchanged").arg(path.file()));
        }
    }
    const bool canFsync = sftp_extension_supported(d.sftp, "fsync@openssh.com", "1");
    if (canFsync && sftp_fsync(f) != SSH_OK) {
        const QString e = d.sftpError(QStringLiteral("fsync of %1 failed").arg(QString::fromUtf8(tmpPath)));
        sftp_close(f);
        return err(e);
    }
    if (sftp_close(f) != SSH_OK)
        return err(d.sftpError(QStringLiteral("closing %1 failed").arg(QString::fromUtf8(tmpPath))));
    sftp_attributes attr = sftp_stat(d.sftp, tmpPath.constData());
    if (!attr)
        return err(d.sftpError(QStringLiteral("cannot stat the uploaded %1").arg(QString::fromUtf8(tmpPath))));
    const auto size = qint64(attr->size);
    sftp_attributes_free(attr);
    if (size != bytes.size())
        return err(QStringLiteral("the uploaded %1 has %2 bytes instead of %3; the robot's %4 is unchanged")
                       .arg(QString::fromUtf8(tmpPath)).arg(size).arg(bytes.size()).arg(path.file()));

    // Backup by hard link (the old bytes stay exactly where they are), then one rename(2).
    PushReport report;
    report.bytes = bytes.size();
    const QString backup = path.name + kBackupInfix + backupTimestamp();
    const QString nameQ = shellQuote(path.name), backupQ = shellQuote(backup), tmpQ = shellQuote(tmpName);
    const QString script =
        QStringLiteral("cd -- %1 || exit 1\n"
                       "had=0\n"
                       "if [ -e %2 ]; then\n"
                       "  [ -e %3 ] && { echo 'backup %3 exists already' >&2; exit 3; }\n"
                       "  ln -- %2 %3 || cp -p -- %2 %3 || exit 4\n"
                       "  had=1\n"
                       "fi\n"
                       "mv -f -- %4 %2 || exit 5\n"
                       "%5"
                       "echo $had\n")
            .arg(dirQ, nameQ, backupQ, tmpQ,
                 canFsync ? QString() : QStringLiteral("sync\n"));
    auto moved = run(script);
    if (!moved)
        return err(QStringLiteral("could not put the upload in place (the robot's %1 is unchanged): %2")
                       .arg(path.file(), QString::fromStdString(moved.message())));
    if (moved->trimmed() == QLatin1String("1"))
        report.backup = backup;
    if (!options.reload_command.isEmpty()) {
        auto reload = run(options.reload_command);
        if (!reload)
            return err(QStringLiteral("pushed %1 (backup %2), but the reload command failed: %3")
                           .arg(path.file(), report.backup.isEmpty() ? QStringLiteral("none") : report.backup,
                                QString::fromStdString(reload.message())));
        report.reload_output = *reload;
    }
    return report;
}

Result<QByteArray> SshSession::pull(const RemoteConfigPath &path)
{
    if (auto ok = path.validate(); !ok)
        return Error{ok.message()};
    return pullFile(path.file());
}

Result<QByteArray> SshSession::pullFile(const QString &remote_path)
{
    Impl &d = *m_impl;
    if (!isConnected() || !d.sftp)
        return err(QStringLiteral("not connected"));
    const QString file = remote_path;
    const QByteArray p = file.toUtf8();
    sftp_file f = sftp_open(d.sftp, p.constData(), O_RDONLY, 0);
    if (!f)
        return err(d.sftpError(QStringLiteral("cannot open %1 on the robot").arg(file)));
    QByteArray out;
    char buf[kChunkBytes];
    for (;;) {
        const ssize_t n = sftp_read(f, buf, sizeof buf);
        if (n < 0) {
            const QString e = d.sftpError(QStringLiteral("reading %1 failed").arg(file));
            sftp_close(f);
            return err(e);
        }
        if (n == 0)
            break;
        if (out.size() + n > kMaxPullBytes) {
            sftp_close(f);
            return err(QStringLiteral("%1 is larger than %2 bytes; not a configuration").arg(file).arg(kMaxPullBytes));
        }
        out.append(buf, int(n));
    }
    sftp_close(f);
    return out;
}

Result<QStringList> SshSession::listBackups(const RemoteConfigPath &path)
{
    Impl &d = *m_impl;
    if (auto ok = path.validate(); !ok)
        return Error{ok.message()};
    if (!isConnected() || !d.sftp)
        return err(QStringLiteral("not connected"));
    const QByteArray dir = path.dir.toUtf8();
    sftp_dir dh = sftp_opendir(d.sftp, dir.constData());
    if (!dh)
        return err(d.sftpError(QStringLiteral("cannot list %1 on the robot").arg(path.dir)));
    QStringList names;
    const QString prefix = path.name + kBackupInfix;
    while (sftp_attributes a = sftp_readdir(d.sftp, dh)) {
        const QString n = QString::fromUtf8(a->name);
        if (n.startsWith(prefix) && names.size() < 100000)
            names << n;
        sftp_attributes_free(a);
    }
    sftp_closedir(dh);
    names.sort(); // the timestamp sorts lexicographically
    return names;
}

Result<QString> SshSession::rollback(const RemoteConfigPath &path, const QString &backup,
                                     const QString &reload_command)
{
    auto backups = listBackups(path);
    if (!backups)
        return backups.error();
    if (backups->isEmpty())
        return err(QStringLiteral("%1 has no backups to roll back to").arg(path.file()));
    const QString chosen = backup.isEmpty() ? backups->last() : backup;
    if (!backups->contains(chosen))
        return err(QStringLiteral("no backup named %1 in %2 (there are: %3)")
                       .arg(chosen, path.dir, backups->join(QStringLiteral(", "))));
    const QString tmp = QStringLiteral(".%1.upload-rollback-%2").arg(path.name, backupTimestamp());
    const QString replaced = path.name + QStringLiteral(".replaced-") + backupTimestamp();
    const QString script = QStringLiteral("cd -- %1 || exit 1\n"
                                          "cp -p -- %2 %3 || exit 2\n"
                                          "if [ -e %4 ]; then ln -- %4 %5 || exit 3; fi\n"
                                          "mv -f -- %3 %4 || exit 4\n"
                                          "sync\n")
                               .arg(shellQuote(path.dir), shellQuote(chosen), shellQuote(tmp),
                                    shellQuote(path.name), shellQuote(replaced));
    auto r = run(script);
    if (!r)
        return err(QStringLiteral("rollback of %1 to %2 failed (the file is unchanged): %3")
                       .arg(path.file(), chosen, QString::fromStdString(r.message())));
    if (!reload_command.isEmpty()) {
        auto reload = run(reload_command);
        if (!reload)
            return err(QStringLiteral("rolled back %1 to %2, but the reload command failed: %3")
                           .arg(path.file(), chosen, QString::fromStdString(reload.message())));
    }
    return chosen;
}

void SshSession::cutConnectionForTest()
{
    if (m_impl->session)
        ::shutdown(ssh_get_fd(m_impl->session), SHUT_RDWR);
}

} // namespace hm::net
