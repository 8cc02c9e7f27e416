// hmanager-cli rollback --robot HOST [--to BACKUP | --list]: put a previous configuration back.
#include "cli_common.h"
#include "deploy_options.h"

#include <cstdio>

namespace hmcli {

int runRollback(const QStringList &args)
{
    const QString cmd = QStringLiteral("rollback");
    QCommandLineParser parser;
    DeployOptions deploy;
    deploy.addTo(parser);
    const QCommandLineOption toOpt("to", "Backup to restore (default: the newest).", "BACKUP");
    const QCommandLineOption listOpt("list", "List the backups, oldest first, and change nothing.");
    const QCommandLineOption reloadOpt("reload-command", "Command run on the robot afterwards.", "CMD");
    parser.addOptions({toOpt, listOpt, reloadOpt});
    int exit = kOk;
    if (!parseCommand(parser, args, cmd, "Restore a backup of a robot's configuration over SSH.", exit))
        return exit;
    hm::net::SshTarget target;
    hm::net::RemoteConfigPath path;
    QString error;
    if (!deploy.read(parser, target, path, error))
        return usage(cmd, error);
    auto session = connectToRobot(target, error);
    if (!session)
        return fail(cmd, error);
    if (parser.isSet(listOpt)) {
        auto backups = session->listBackups(path);
        if (!backups)
            return fail(cmd, qstr(backups.message()));
        for (const QString &b : *backups)
            std::printf("%s\n", qPrintable(b));
        return kOk;
    }
    auto restored = session->rollback(path, parser.value(toOpt), parser.value(reloadOpt));
    if (!restored)
        return fail(cmd, qstr(restored.message()));
    std::printf("restored %s as %s:%s\n", qPrintable(*restored), qPrintable(target.host), qPrintable(path.file()));
    return kOk;
}

} // namespace hmcli
