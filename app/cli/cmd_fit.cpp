// hmanager-cli fit KIND ...: dispatches to the fit of that kind.
#include "cli_common.h"

#include <cstdio>

namespace hmcli {

int runFitExtrinsic(const QStringList &args);

int runFit(const QStringList &args)
{
    const QString kinds = "extrinsic";
    if (args.size() < 2 || args.at(1) == "--help" || args.at(1) == "-h") {
        std::fprintf(args.size() < 2 ? stderr : stdout,
                     "Usage: hmanager-cli fit KIND [options]\n\nKinds:\n"
                     "  extrinsic  pitch profile, placement and top/bottom offset from image sets\n"
                     "\n'hmanager-cli fit KIND --help' describes a kind's options.\n");
        return args.size() < 2 ? kUsage : kOk;
    }
    const QString kind = args.at(1);
    QStringList rest = args;
    rest.removeAt(1);
    if (kind == "extrinsic")
        return runFitExtrinsic(rest);
    return usage("fit", "unknown kind '" + kind + "' (" + kinds + ")");
}

} // namespace hmcli
