// hmanager-cli evaluate DIR --config CONFIG.xml [--json]: the paper's Fig. 7 distance table.
#include "cli_common.h"

#include "hm/core/distance_eval.h"
#include "hm/core/field_model.h"
#include "hm/core/imageset.h"

#include <QJsonArray>

#include <cstdio>

namespace hmcli {

int runEvaluate(const QStringList &args)
{
    QCommandLineParser parser;
    parser.addPositionalArgument("DIR", "Image set whose frames carry a measured placement.");
    const QCommandLineOption configOpt("config", "Configuration to evaluate.", "CONFIG.xml");
    const QCommandLineOption jsonOpt("json", "Print the table as one JSON object.");
    parser.addOptions({configOpt, jsonOpt});
    int exit = kOk;
    if (!parseCommand(parser, args, "evaluate",
                      "Ground distance errors raw and adjusted, by distance and image position.", exit))
        return exit;
    if (parser.positionalArguments().size() != 1)
        return usage("evaluate", "expected exactly one image set folder");
    if (!parser.isSet(configOpt))
        return usage("evaluate", "--config CONFIG.xml is required");
    auto set = hm::ImageSet::read(str(parser.positionalArguments().first()));
    if (!set)
        return fail("evaluate", qstr(set.message()));
    auto config = hm::RobotConfig::read(str(parser.value(configOpt)));
    if (!config)
        return fail("evaluate", qstr(config.message()));
    auto field = hm::FieldModel::preset(set->field_preset);
    if (!field)
        return fail("evaluate", qstr(field.message()));
    auto ev = hm::evaluateDistances(*set, *field, *config);
    if (!ev)
        return fail("evaluate", qstr(ev.message()));

    if (parser.isSet(jsonOpt)) {
        QJsonObject o;
        o["samples"] = int(ev->samples.size());
        o["frames"] = ev->frames;
        o["raw_mean_pct"] = ev->raw_mean_pct;
        o["raw_max_pct"] = ev->raw_max_pct;
        o["adjusted_mean_pct"] = ev->adjusted_mean_pct;
        o["adjusted_max_pct"] = ev->adjusted_max_pct;
        QJsonArray bins;
        for (const hm::DistanceBin &b : ev->bins) {
            QJsonObject bo;
            bo["distance_mm"] = b.distance_mm;
            bo["position"] = qstr(hm::toString(b.position));
            bo["samples"] = b.samples;
            bo["raw_mean_pct"] = b.raw_mean_pct;
            bo["raw_max_pct"] = b.raw_max_pct;
            bo["adjusted_mean_pct"] = b.adjusted_mean_pct;
            bo["adjusted_max_pct"] = b.adjusted_max_pct;
            bins.append(bo);
        }
        o["bins"] = bins;
        QJsonArray warnings;
        for (const std::string &w : ev->warnings)
            warnings.append(qstr(w));
        o["warnings"] = warnings;
        printJson(o);
        return kOk;
    }
    std::printf("distance error on %s (%zu samples, %d frames)\n", set->dir.c_str(), ev->samples.size(),
                ev->frames);
    std::printf("%8s  %-7s %7s  %15s  %15s\n", "distance", "image", "samples", "raw mean/max %",
                "adjusted mean/max %");
    for (const hm::DistanceBin &b : ev->bins)
        std::printf("%6.0f mm  %-7s %7d  %7.2f/%7.2f  %7.2f/%7.2f\n", b.distance_mm,
                    hm::toString(b.position).c_str(), b.samples, b.raw_mean_pct, b.raw_max_pct,
                    b.adjusted_mean_pct, b.adjusted_max_pct);
    std::printf("overall: raw mean %.2f %% (max %.2f %%), adjusted mean %.2f %% (max %.2f %%)\n",
                ev->raw_mean_pct, ev->raw_max_pct, ev->adjusted_mean_pct, ev->adjusted_max_pct);
    for (const std::string &w : ev->warnings)
        std::printf("warning: %s\n", w.c_str());
    return kOk;
}

} // namespace hmcli
