// hmanager-cli: the headless side of hmanager. Each command lives in its own cmd_*.cpp.
#include "cli_common.h"
#include "hm/core/allocator.h"

#include <QCoreApplication>

#include <cstdio>
#include <functional>
#include <map>

namespace hmcli {
int runSimulate(const QStringList &args);
int runInfo(const QStringList &args);
int runFit(const QStringList &args);
int runEvaluate(const QStringList &args);
int runAdvise(const QStringList &args);
int runPush(const QStringList &args);
int runPull(const QStringList &args);
int runRollback(const QStringList &args);
int runLut(const QStringList &args);
int runSegment(const QStringList &args);
int runCalibrate(const QStringList &args);
int runRefit(const QStringList &args);
int runHistory(const QStringList &args);
} // namespace hmcli

namespace {

struct Command {
    const char *summary;
    std::function<int(const QStringList &)> run;
};

const std::map<QString, Command> &commands()
{
    static const std::map<QString, Command> table = {
        {"simulate", {"render the image set a simulated robot produces for a plan", hmcli::runSimulate}},
        {"info", {"summarise and validate an image set", hmcli::runInfo}},
        {"fit", {"fit calibrations from image sets (fit extrinsic, fit intrinsic)", hmcli::runFit}},
        {"evaluate", {"the distance error table (paper Fig. 7) of a configuration", hmcli::runEvaluate}},
        {"advise", {"where to put the robot for a pitch sweep and which pitch range to sweep", hmcli::runAdvise}},
        {"push", {"install a configuration on a robot over SSH (atomic, with backup)", hmcli::runPush}},
        {"pull", {"fetch a robot's configuration over SSH", hmcli::runPull}},
        {"calibrate", {"calibrate a live robot over the network (sweeps, offset, fits)", hmcli::runCalibrate}},
        {"rollback", {"restore a backup of a robot's configuration", hmcli::runRollback}},
        {"lut", {"seed, describe and merge colour tables", hmcli::runLut}},
        {"segment", {"segment a frame with a colour table into an overlay", hmcli::runSegment}},
        {"refit", {"re-fit everything from saved image sets in batch, with reports", hmcli::runRefit}},
        {"history", {"the calibrations of one robot over time", hmcli::runHistory}},
    };
    return table;
}

void printUsage(FILE *out)
{
    std::fprintf(out, "Usage: hmanager-cli <command> [options]\n\nCommands:\n");
    for (const auto &[name, cmd] : commands())
        std::fprintf(out, "  %-10s %s\n", qPrintable(name), cmd.summary);
    std::fprintf(out, "\n'hmanager-cli <command> --help' describes a command's options.\n");
}

} // namespace

int main(int argc, char *argv[])
{
    hm::keepFreedMemoryForReuse();
    QCoreApplication app(argc, argv);
    QCoreApplication::setApplicationName("hmanager-cli");
    QCoreApplication::setApplicationVersion(HM_VERSION);
    QStringList args = QCoreApplication::arguments();
    if (args.size() < 2) {
        printUsage(stderr);
        return hmcli::kUsage;
    }
    const QString name = args.at(1);
    if (name == "--help" || name == "-h" || name == "help") {
        printUsage(stdout);
        return hmcli::kOk;
    }
    if (name == "--version") {
        std::printf("hmanager-cli %s\n", HM_VERSION);
        return hmcli::kOk;
    }
    auto it = commands().find(name);
    if (it == commands().end()) {
        std::fprintf(stderr, "hmanager-cli: unknown command '%s' (see hmanager-cli --help)\n",
                     qPrintable(name));
        return hmcli::kUsage;
    }
    args.removeAt(1); // the command's parser sees "hmanager-cli --its --options"
    return it->second.run(args);
}
