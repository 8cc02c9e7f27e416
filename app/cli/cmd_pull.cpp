// hmanager-cli pull --robot HOST --out FILE: fetch the configuration a robot runs on.
#include "cli_common.h"
#include "deploy_options.h"

#include "hm/core/robot_config.h"

#include <QSaveFile>

#include <cstdio>

namespace hmcli {

int runPull(const QStringList &args)
{
    const QString cmd = QStringLiteral("pull");
    QCommandLineParser parser;
    DeployOptions deploy;
    deploy.addTo(parser);
    const QCommandLineOption outOpt("out", "Where to write it ('-': standard output).", "FILE");
    const QCommandLineOption backupOpt("backup", "Fetch this backup instead of the current file.", "NAME");
    parser.addOptions({outOpt, backupOpt});
    int exit = kOk;
    if (!parseCommand(parser, args, cmd, "Fetch a robot's configuration over SSH.", exit))
        return exit;
    if (!parser.isSet(outOpt))
        return usage(cmd, "--out FILE is required");
    hm::net::SshTarget target;
    hm::net::RemoteConfigPath path;
    QString error;
    if (!deploy.read(parser, target, path, error))
        return usage(cmd, error);
    auto session = connectToRobot(target, error);
    if (!session)
        return fail(cmd, error);
    QString remote = path.file();
    if (parser.isSet(backupOpt)) {
        auto backups = session->listBackups(path);
        if (!backups)
            return fail(cmd, qstr(backups.message()));
        if (!backups->contains(parser.value(backupOpt)))
            return fail(cmd, QStringLiteral("no backup %1 (there are: %2)")
                                 .arg(parser.value(backupOpt), backups->join(", ")));
        remote = path.dir + "/" + parser.value(backupOpt);
    }
    auto bytes = session->pullFile(remote);
    if (!bytes)
        return fail(cmd, qstr(bytes.message()));
    const QString out = parser.value(outOpt);
    if (out == "-") {
        std::fwrite(bytes->constData(), 1, std::size_t(bytes->size()), stdout);
    } else {
        QSaveFile f(out);
        if (!f.open(QIODevice::WriteOnly) || f.write(*bytes) != bytes->size() || !f.commit())
            return fail(cmd, QStringLiteral("cannot write %1: %2").arg(out, f.errorString()));
        std::printf("pulled %s:%s (%lld bytes, sha256 %s) into %s\n", qPrintable(target.host),
                    qPrintable(remote),
                    static_cast<long long>(bytes->size()), hm::sha256Hex(bytes->toStdString()).c_str(),
                    qPrintable(out));
    }
    // Not fatal: an old or foreign file is still worth having, but say so.
    auto parsed = hm::RobotConfig::parse(bytes->toStdString(), str(remote));
    if (!parsed)
        std::fprintf(stderr, "hmanager-cli pull: warning: %s\n", parsed.message().c_str());
    return kOk;
}

} // namespace hmcli
