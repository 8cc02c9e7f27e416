#pragma once
// Options shared by push, pull and rollback: where the robot is, how to authenticate, and where
// the configuration lives on it.
#include "hm/net/ssh_deploy.h"

#include <QCommandLineOption>
#include <QCommandLineParser>

#include <memory>

namespace hmcli {

struct DeployOptions {
    QCommandLineOption robot{"robot", "Robot host name or address.", "HOST"};
    QCommandLineOption sshPort{"ssh-port", "SSH port of the robot.", "N", "22"};
    QCommandLineOption user{"user", "Login name on the robot.", "U", "nao"};
    QCommandLineOption identity{"identity", "Private key file (default: ssh-agent, then ~/.ssh/id_*). "
                                            "Passwords are never used.", "KEY"};
    QCommandLineOption knownHosts{"known-hosts", "known_hosts file (default ~/.ssh/known_hosts).", "FILE"};
    QCommandLineOption acceptNew{"accept-new-host-key", "Trust and record the robot's host key if it "
                                                        "is unknown (a changed key is always refused)."};
    QCommandLineOption remoteDir{"remote-dir", "Folder of the configuration on the robot (relative "
                                               "to the login folder).", "DIR", "hmanager"};
    QCommandLineOption remoteName{"remote-name", "File name of the configuration on the robot.",
                                  "NAME", "config.xml"};

    void addTo(QCommandLineParser &parser) const;
    /// Builds the target and remote path; false with a message on bad values.
    bool read(const QCommandLineParser &parser, hm::net::SshTarget &target,
              hm::net::RemoteConfigPath &path, QString &error) const;
};

/// Connects; on an unknown host key the message tells the user how to accept it.
std::unique_ptr<hm::net::SshSession> connectToRobot(const hm::net::SshTarget &target, QString &error);

} // namespace hmcli
