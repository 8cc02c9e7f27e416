// hmanager-cli fit KIND ...: dispatches to the fit of that kind.
#include "cli_common.h"

#include <cstdio>

namespace hmcli {

int runFitExtrinsic(const QStringList &args);
int runFitIntrinsic(const QStringList &args);

int runFit(const QStringList &args)
{
    const QString kinds = "extrinsic, intrinsic";
    if (args.size() < 2 || args.at(1) == "--help" || args.at(1) == "-h") {
        std::fprintf(args.size() < 2 ? stderr : stdout,
                     "Usage: hmanager-cli fit KIND [options]\n\nKinds:\n"
                     "  extrinsic  pitch profile, placement and top/bottom offset from image sets\n"
                     "  intrinsic  lens distortion per camera from radial sweeps of an L corner\n"
                     "\n'hmanager-cli fit KIND --help' describes a kind's options.\n");
        return args.size() < 2 ? kUsage : kOk;
    }
    const QString kind = args.at(1);
    QStringList rest = args;
    rest.removeAt(1);
    if (kind == "extrinsic")
        return runFitExtrinsic(rest);
    if (kind == "intrinsic")
        return runFitIntrinsic(rest);
    return usage("fit", "unknown kind '" + kind + "' (" + kinds + ")");
}

} // namespace hmcli
