// hmanager-cli lut seed|info|merge: the colour lookup table from the command line.
#include "cli_common.h"

#include "hm/core/imageset.h"
#include "hm/core/lut.h"
#include "hm/core/lut_commands.h"
#include "hm/core/lut_seed.h"

#include <QJsonArray>

#include <cstdio>

namespace hmcli {

namespace {

QJsonObject lutJson(const QString &path, const hm::ColourLut &lut)
{
    QJsonObject o;
    o["file"] = path;
    o["format_version"] = hm::ColourLut::kFormatVersion;
    o["bits"] = lut.bits();
    o["cells"] = double(lut.cellCount());
    o["encoded_bytes"] = double(lut.encode().size());
    const auto counts = lut.cellsPerClass();
    QJsonArray classes;
    for (int i = 0; i < lut.classes().size(); ++i) {
        const hm::ColourClass &c = lut.classes().at(hm::ClassId(i));
        QJsonObject k;
        k["id"] = i;
        k["name"] = qstr(c.name);
        k["display"] = QString::asprintf("#%02x%02x%02x", c.display_r, c.display_g, c.display_b);
        k["cells"] = double(counts[std::size_t(i)]);
        classes.append(k);
    }
    o["classes"] = classes;
    return o;
}

int runSeed(const QStringList &args)
{
    QCommandLineParser parser;
    parser.addPositionalArgument("seed", "");
    parser.addPositionalArgument("DIR", "Image set folder (manifest.xml with head angles).");
    const QCommandLineOption out("out", "Table to write.", "TABLE");
    const QCommandLineOption bits("bits", "Bits per channel, 6 (default) or 7.", "N", "6");
    const QCommandLineOption classes_opt("classes", "Class file (default: resources/colour-classes.xml).",
                                         "FILE");
    parser.addOptions({out, bits, classes_opt});
    int exit = kOk;
    if (!parseCommand(parser, args, "lut seed",
                      "Seed a colour table from an image set: carpet below the horizon, bright "
                      "unsaturated paint.", exit))
        return exit;
    const QStringList pos = parser.positionalArguments();
    if (pos.size() != 2)
        return usage("lut seed", "expected one image set folder");
    if (!parser.isSet(out))
        return usage("lut seed", "--out TABLE is required");
    bool ok = false;
    const int n_bits = parser.value(bits).toInt(&ok);
    if (!ok || (n_bits != 6 && n_bits != 7))
        return usage("lut seed", "--bits must be 6 or 7");
    auto classes = parser.isSet(classes_opt) ? hm::ColourClasses::load(str(parser.value(classes_opt)))
                                             : hm::ColourClasses::standard();
    if (!classes)
        return fail("lut seed", qstr(classes.message()));
    auto set = hm::ImageSet::read(str(pos.at(1)));
    if (!set)
        return fail("lut seed", qstr(set.message()));
    hm::SeedOptions options;
    options.bits = n_bits;
    hm::SeedReport report;
    auto lut = hm::seedLutFromSet(*set, *classes, options, &report);
    if (!lut)
        return fail("lut seed", qstr(lut.message()));
    if (hm::Status s = lut->save(str(parser.value(out))); !s)
        return fail("lut seed", qstr(s.message()));
    std::printf("seeded %s from %zu frames (%zu ground samples): field median YUV %d %d %d, "
                "line median Y %d; %zu field cells, %zu line cells\n",
                qPrintable(parser.value(out)), report.frames, report.ground_samples,
                report.field_median.y, report.field_median.u, report.field_median.v,
                report.line_median.y, report.field_cells, report.line_cells);
    for (const std::string &note : report.notes)
        std::printf("  note: %s\n", note.c_str());
    return kOk;
}

int runInfoTable(const QStringList &args)
{
    QCommandLineParser parser;
    parser.addPositionalArgument("info", "");
    parser.addPositionalArgument("TABLE", "Colour table file.");
    const QCommandLineOption json("json", "Print one JSON object.");
    parser.addOption(json);
    int exit = kOk;
    if (!parseCommand(parser, args, "lut info", "Describe a colour table.", exit))
        return exit;
    const QStringList pos = parser.positionalArguments();
    if (pos.size() != 2)
        return usage("lut info", "expected one table file");
    auto lut = hm::ColourLut::load(str(pos.at(1)));
    if (!lut)
        return fail("lut info", qstr(lut.message()));
    const QJsonObject o = lutJson(pos.at(1), *lut);
    if (parser.isSet(json)) {
        printJson(o);
        return kOk;
    }
    std::printf("colour table %s: format %d, %d bits per channel, %zu cells, %zu bytes on disk\n",
                qPrintable(pos.at(1)), hm::ColourLut::kFormatVersion, lut->bits(), lut->cellCount(),
                lut->encode().size());
    const auto counts = lut->cellsPerClass();
    for (int i = 0; i < lut->classes().size(); ++i) {
        const hm::ColourClass &c = lut->classes().at(hm::ClassId(i));
        std::printf("  %2d %-12s #%02x%02x%02x %8zu cells\n", i, c.name.c_str(), c.display_r,
                    c.display_g, c.display_b, counts[std::size_t(i)]);
    }
    return kOk;
}

int runMerge(const QStringList &args)
{
    QCommandLineParser parser;
    parser.addPositionalArgument("merge", "");
    parser.addPositionalArgument("A", "Base table.");
    parser.addPositionalArgument("B", "Table merged into A.");
    const QCommandLineOption out("out", "Merged table to write.", "C");
    const QCommandLineOption wins("b-wins", "B's classes overwrite A's (default: B only fills "
                                            "cells A leaves unknown).");
    parser.addOptions({out, wins});
    int exit = kOk;
    if (!parseCommand(parser, args, "lut merge", "Merge two colour tables.", exit))
        return exit;
    const QStringList pos = parser.positionalArguments();
    if (pos.size() != 3)
        return usage("lut merge", "expected two table files");
    if (!parser.isSet(out))
        return usage("lut merge", "--out C is required");
    auto a = hm::ColourLut::load(str(pos.at(1)));
    if (!a)
        return fail("lut merge", qstr(a.message()));
    auto b = hm::ColourLut::load(str(pos.at(2)));
    if (!b)
        return fail("lut merge", qstr(b.message()));
    auto merge = hm::MergeTablesCommand::create(
        *a, *b, parser.isSet(wins) ? hm::MergePolicy::OtherWins : hm::MergePolicy::FillUnknown);
    if (!merge)
        return fail("lut merge", qstr(merge.message()));
    (*merge)->redo();
    if (hm::Status s = a->save(str(parser.value(out))); !s)
        return fail("lut merge", qstr(s.message()));
    std::printf("merged %s into %s: %zu cells changed, written to %s\n", qPrintable(pos.at(2)),
                qPrintable(pos.at(1)), (*merge)->changedCells(), qPrintable(parser.value(out)));
    return kOk;
}

} // namespace

int runLut(const QStringList &args)
{
    const QString sub = args.value(1);
    if (sub == "seed")
        return runSeed(args);
    if (sub == "info")
        return runInfoTable(args);
    if (sub == "merge")
        return runMerge(args);
    if (sub == "--help" || sub == "-h") {
        std::printf("Usage: hmanager-cli lut seed DIR --out TABLE [--bits 6|7]\n"
                    "       hmanager-cli lut info TABLE [--json]\n"
                    "       hmanager-cli lut merge A B --out C [--b-wins]\n");
        return kOk;
    }
    return usage("lut", sub.isEmpty() ? "expected seed, info or merge"
                                      : "unknown sub-command '" + sub + "'");
}

} // namespace hmcli
