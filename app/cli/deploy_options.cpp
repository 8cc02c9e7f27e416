#include "deploy_options.h"

namespace hmcli {

void DeployOptions::addTo(QCommandLineParser &parser) const
{
    parser.addOptions({robot, sshPort, user, identity, knownHosts, acceptNew, remoteDir, remoteName});
}

bool DeployOptions::read(const QCommandLineParser &parser, hm::net::SshTarget &target,
                         hm::net::RemoteConfigPath &path, QString &error) const
{
    if (!parser.isSet(robot) || parser.value(robot).isEmpty()) {
        error = QStringLiteral("--robot HOST is required");
        return false;
    }
    target.host = parser.value(robot);
    bool ok = false;
    target.port = parser.value(sshPort).toInt(&ok);
    if (!ok || target.port < 1 || target.port > 65535) {
        error = QStringLiteral("--ssh-port %1 is not a port number").arg(parser.value(sshPort));
        return false;
    }
    target.user = parser.value(user);
    target.identity_file = parser.value(identity);
    target.known_hosts_file = parser.value(knownHosts);
    target.accept_new_host_key = parser.isSet(acceptNew);
    path.dir = parser.value(remoteDir);
    path.name = parser.value(remoteName);
    if (auto valid = path.validate(); !valid) {
        error = QString::fromStdString(valid.message());
        return false;
    }
    return true;
}

std::unique_ptr<hm::net::SshSession> connectToRobot(const hm::net::SshTarget &target, QString &error)
{
    auto session = std::make_unique<hm::net::SshSession>(target);
    auto connected = session->connect();
    if (!connected) {
        error = QString::fromStdString(connected.message());
        if (session->hostKey().verdict == hm::net::HostKeyCheck::Verdict::Unknown)
            error += QStringLiteral(" To accept it, run again with --accept-new-host-key.");
        return nullptr;
    }
    if (session->hostKey().verdict == hm::net::HostKeyCheck::Verdict::AcceptedNew)
        std::fprintf(stderr, "hmanager-cli: added the host key %s %s of %s to known_hosts\n",
                     qPrintable(session->hostKey().key_type), qPrintable(session->hostKey().fingerprint),
                     qPrintable(target.host));
    return session;
}

} // namespace hmcli
