// hmanager-cli simulate: render the image set a simulated robot produces for a capture plan.
#include "cli_common.h"

#include "hm/core/field_model.h"
#include "hm/core/imageset.h"
#include "hm/core/sim_truth.h"
#include "hm/core/simulation.h"

#include <cstdio>

namespace hmcli {

QJsonObject summaryJson(const hm::ImageSet &set, const hm::ImageSetSummary &s);
void printSummaryText(const hm::ImageSet &set, const hm::ImageSetSummary &s);

namespace {

bool parseUInt64(const QString &text, std::uint64_t &out)
{
    bool ok = false;
    out = text.toULongLong(&ok);
    return ok;
}

QString planNames()
{
    QStringList names;
    for (hm::Plan p : hm::allPlans())
        names << qstr(hm::toString(p));
    return names.join(", ");
}

} // namespace

int runSimulate(const QStringList &args)
{
    QCommandLineParser parser;
    const QCommandLineOption truthOpt("truth", "Truth file to render from (see docs/simulation.md).",
                                      "FILE");
    const QCommandLineOption randomOpt("random-truth",
                                       "Draw a plausible random truth from SEED instead; it is "
                                       "written as truth.xml in the set.",
                                       "SEED");
    const QCommandLineOption fieldOpt("field", "Field preset for --random-truth (default spl2012).",
                                      "PRESET", "spl2012");
    const QCommandLineOption planOpt("plan", "Capture plan: " + planNames() + ".", "PLAN");
    const QCommandLineOption outOpt("out", "Folder to write the image set into.", "DIR");
    const QCommandLineOption seedOpt("seed", "Seed of the sensor noise (default 1).", "N", "1");
    const QCommandLineOption formatOpt("format", "Frame format: png, jpeg or yuyv (default png).",
                                       "FORMAT", "png");
    const QCommandLineOption placementOpt(
        "placement",
        "Put the robot down here instead of the truth's nominal placement, with the truth's "
        "put-down error: X_MM,Y_MM,HEADING_DEG or a mark of the field. The radial-sweep plan then "
        "turns it to face the nearest L corner, and takes the option up to four times: a sweep "
        "from each spot in turn, all in the one set (as calibrate --radial-placement records "
        "them).",
        "X,Y,HEADING|NAME");
    const QCommandLineOption overwriteOpt("overwrite", "Replace an existing image set in DIR.");
    const QCommandLineOption jsonOpt("json", "Print the written set's summary as JSON.");
    const QCommandLineOption quietOpt("quiet", "No progress output.");
    parser.addOptions({truthOpt, randomOpt, fieldOpt, planOpt, outOpt, seedOpt, formatOpt,
                       placementOpt, overwriteOpt, jsonOpt, quietOpt});
    int exit = kOk;
    if (!parseCommand(parser, args, "simulate",
                      "Render the image set a robot with the given truth produces for a plan.", exit))
        return exit;
    if (!parser.positionalArguments().isEmpty())
        return usage("simulate", "unexpected argument '" + parser.positionalArguments().first() + "'");
    if (parser.isSet(truthOpt) == parser.isSet(randomOpt))
        return usage("simulate", "give exactly one of --truth FILE and --random-truth SEED");
    if (!parser.isSet(planOpt))
        return usage("simulate", "--plan is required (" + planNames() + ")");
    if (!parser.isSet(outOpt))
        return usage("simulate", "--out DIR is required");
    const auto plan = hm::planFromString(str(parser.value(planOpt)));
    if (!plan)
        return usage("simulate", "unknown plan '" + parser.value(planOpt) + "' (" + planNames() + ")");
    const auto format = hm::imageFormatFromString(str(parser.value(formatOpt)));
    if (!format)
        return usage("simulate", "unknown format '" + parser.value(formatOpt) + "' (png, jpeg, yuyv)");
    hm::SimulateOptions options;
    if (!parseUInt64(parser.value(seedOpt), options.seed))
        return usage("simulate", "--seed needs a non-negative integer, got '" + parser.value(seedOpt) + "'");
    options.format = *format;
    options.overwrite = parser.isSet(overwriteOpt);

    hm::SimTruth truth;
    if (parser.isSet(truthOpt)) {
        auto t = hm::readTruth(str(parser.value(truthOpt)));
        if (!t)
            return fail("simulate", qstr(t.message()));
        truth = *t;
    } else {
        std::uint64_t truthSeed = 0;
        if (!parseUInt64(parser.value(randomOpt), truthSeed))
            return usage("simulate", "--random-truth needs a non-negative integer, got '" +
                                         parser.value(randomOpt) + "'");
        auto field = hm::FieldModel::preset(str(parser.value(fieldOpt)));
        if (!field)
            return fail("simulate", qstr(field.message()));
        truth = hm::SimTruth::random(truthSeed, *field);
    }
    const QStringList placements = parser.values(placementOpt);
    if (placements.size() > 1 && *plan != hm::Plan::RadialSweep)
        return usage("simulate", "--placement is given " + QString::number(placements.size()) +
                                     " times; only the radial-sweep plan takes several spots");
    if (placements.size() > kMaxRadialSweepSpots)
        return usage("simulate", "--placement is given " + QString::number(placements.size()) +
                                     " times; at most " + QString::number(kMaxRadialSweepSpots));
    if (!placements.isEmpty()) {
        auto field = hm::FieldModel::preset(truth.field_preset);
        if (!field)
            return fail("simulate", qstr(field.message()));
        for (const QString &text : placements) {
            QString error;
            const auto at = parsePlacement(text, *field, "--placement", error);
            if (!at)
                return usage("simulate", error);
            if (!field->onCarpet({at->x_mm, at->y_mm}))
                return usage("simulate", "--placement " + text + " is off the carpet of field '" +
                                             qstr(field->name()) + "'");
            options.put_downs.push_back(*at);
        }
    }

    Progress progress("rendering " + qstr(hm::toString(*plan)), parser.isSet(quietOpt));
    options.progress = [&progress](int done, int total) { progress.update(done, total); };
    auto set = hm::simulateImageSet(truth, *plan, str(parser.value(outOpt)), options);
    progress.finish();
    if (!set)
        return fail("simulate", qstr(set.message()));

    const hm::ImageSetSummary summary = hm::summarize(*set, false);
    if (parser.isSet(jsonOpt))
        printJson(summaryJson(*set, summary));
    else
        printSummaryText(*set, summary);
    return kOk;
}

} // namespace hmcli
