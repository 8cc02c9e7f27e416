// hmanager-cli push CONFIG.xml --robot HOST ...: validate a configuration and install it on the
// robot atomically, keeping the previous one as a timestamped backup.
#include "cli_common.h"
#include "deploy_options.h"

#include "hm/core/robot_config.h"

#include <QFile>

#include <cstdio>

namespace hmcli {

int runPush(const QStringList &args)
{
    const QString cmd = QStringLiteral("push");
    QCommandLineParser parser;
    DeployOptions deploy;
    deploy.addTo(parser);
    const QCommandLineOption reloadOpt("reload-command", "Command run on the robot after the file "
                                                         "is in place.", "CMD");
    const QCommandLineOption jsonOpt("json", "Print the result as JSON.");
    parser.addOptions({reloadOpt, jsonOpt});
    parser.addPositionalArgument("CONFIG.xml", "Robot configuration to install.");
    int exit = kOk;
    if (!parseCommand(parser, args, cmd, "Install a robot configuration on a robot over SSH.", exit))
        return exit;
    if (parser.positionalArguments().size() != 1)
        return usage(cmd, "give exactly one CONFIG.xml");
    hm::net::SshTarget target;
    hm::net::RemoteConfigPath path;
    QString error;
    if (!deploy.read(parser, target, path, error))
        return usage(cmd, error);

    // What is pushed is what the robot will run on: refuse anything the reader refuses.
    const QString file = parser.positionalArguments().first();
    auto config = hm::RobotConfig::read(str(file));
    if (!config)
        return fail(cmd, qstr(config.message()));
    QFile f(file);
    if (!f.open(QIODevice::ReadOnly))
        return fail(cmd, QStringLiteral("cannot read %1: %2").arg(file, f.errorString()));
    const QByteArray bytes = f.readAll();

    auto session = connectToRobot(target, error);
    if (!session)
        return fail(cmd, error);
    hm::net::PushOptions options;
    options.reload_command = parser.value(reloadOpt);
    Progress progress(QStringLiteral("uploading"), parser.isSet(jsonOpt));
    options.progress = [&progress](qint64 done, qint64 total) {
        progress.update(int(done / 1024), int(total / 1024));
        return true;
    };
    auto report = session->push(bytes, path, options);
    progress.finish();
    if (!report)
        return fail(cmd, qstr(report.message()));
    const QString digest = qstr(hm::sha256Hex(bytes.toStdString()));
    if (parser.isSet(jsonOpt)) {
        QJsonObject o;
        o["robot"] = target.host;
        o["file"] = path.file();
        o["bytes"] = double(report->bytes);
        o["sha256"] = digest;
        o["backup"] = report->backup;
        o["robot_id"] = qstr(config->robot_id);
        printJson(o);
    } else {
        std::printf("pushed %s (%lld bytes, sha256 %s) to %s:%s\n", qPrintable(file),
                    static_cast<long long>(report->bytes), qPrintable(digest), qPrintable(target.host),
                    qPrintable(path.file()));
        std::printf("previous configuration kept as %s\n",
                    report->backup.isEmpty() ? "(none: there was no previous file)" : qPrintable(report->backup));
    }
    return kOk;
}

} // namespace hmcli
