#pragma once

#include "hm/core/result.h"

#include <QByteArray>
#include <QString>
#include <QStringList>

#include <functional>
#include <memory>

namespace hm::net {

/// Where and as whom to connect. There is deliberately no password field: authentication is by
/// key file or ssh-agent only, and nothing secret is ever stored by hmanager.
struct SshTarget {
    QString host;
    int port = 22;
    QString user;            ///< empty: the local user name
    QString identity_file;   ///< private key; empty: ssh-agent, then ~/.ssh/id_* (unencrypted)
    QString known_hosts_file; ///< empty: ~/.ssh/known_hosts
    bool accept_new_host_key = false; ///< add an unknown host key to known_hosts (never a changed one)
    int timeout_s = 15;
};

/// What the host key check found (set by SshSession::connect, also when it fails).
struct HostKeyCheck {
    enum class Verdict { NotChecked, Known, AcceptedNew, Unknown, Changed, Error };
    Verdict verdict = Verdict::NotChecked;
    QString fingerprint; ///< "SHA256:..." of the server's key, as `ssh-keygen -l` prints it
    QString key_type;    ///< "ssh-ed25519", ...
};

/// The configuration on the robot: DIR/NAME, with backups DIR/NAME.bak-<UTC time>.
struct RemoteConfigPath {
    QString dir = QStringLiteral("hmanager"); ///< relative paths are relative to the login home
    QString name = QStringLiteral("config.xml");

    QString file() const { return dir + QLatin1Char('/') + name; }
    /// Refuses names that would escape the folder or clash with backups and temporaries.
    Status validate() const;
};

struct PushOptions {
    /// Run after the file is in place (for example "systemctl --user reload hmanager-config");
    /// empty: none.
    QString reload_command;
    /// Called after each chunk with (bytes sent, total); returning false cancels the upload.
    std::function<bool(qint64, qint64)> progress;
};

struct PushReport {
    QString backup;        ///< name of the backup of the previous file; empty if there was none
    qint64 bytes = 0;
    QString reload_output; ///< what the reload command printed
};

/// One SSH connection to a robot for deployment (libssh, synchronous; run it off the GUI thread).
///
/// Push is atomic on the robot: the bytes go by SFTP to a temporary file beside the target,
/// which is fsync'ed (fsync@openssh.com), checked for size, then renamed over the target by
/// `mv -f` on an exec channel (libssh 0.10's sftp_rename refuses an existing target and cannot
/// use posix-rename@openssh.com). The previous file is first hard-linked to a timestamped
/// backup, so it is never copied nor left half-written. An upload cut off at any point leaves the
/// previous file untouched (at worst a temporary .NAME.upload-* stays behind, removed by the
/// next push).
class SshSession
{
public:
    static constexpr qint64 kMaxPullBytes = 16 * 1024 * 1024;

    explicit SshSession(SshTarget target);
    ~SshSession();
    SshSession(const SshSession &) = delete;
    SshSession &operator=(const SshSession &) = delete;

    /// Connects, verifies the host key against known_hosts and authenticates.
    Status connect();
    const HostKeyCheck &hostKey() const { return m_hostKey; }
    bool isConnected() const;

    Result<PushReport> push(const QByteArray &bytes, const RemoteConfigPath &path,
                            const PushOptions &options = {});
    Result<QByteArray> pull(const RemoteConfigPath &path);
    /// Any file (a backup, for instance), at most kMaxPullBytes.
    Result<QByteArray> pullFile(const QString &remote_path);
    /// Backup file names, oldest first.
    Result<QStringList> listBackups(const RemoteConfigPath &path);
    /// Puts a backup back in place (the newest when `backup` is empty), atomically as push does.
    /// The file it replaces is kept as NAME.replaced-<UTC time> (not a backup: rolling back twice
    /// restores the same backup, it does not toggle). Returns the backup restored.
    Result<QString> rollback(const RemoteConfigPath &path, const QString &backup = {},
                             const QString &reload_command = {});
    /// Runs a command through the user's shell; its stdout, or an error with its stderr and exit
    /// status.
    Result<QString> run(const QString &command);

    /// Tests only: shuts the TCP connection down under libssh's feet, as a network cut does.
    void cutConnectionForTest();

private:
    struct Impl;
    SshTarget m_target;
    HostKeyCheck m_hostKey;
    std::unique_ptr<Impl> m_impl;
};

/// Single-quotes a string for a POSIX shell.
QString shellQuote(const QString &s);
/// "20260314T101500.123Z": UTC, sortable, no characters a file system or shell minds.
QString backupTimestamp();

} // namespace hm::net
