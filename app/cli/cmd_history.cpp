// hmanager-cli history DIR [--robot ID] [--json] [--plot FILE.png]
#include "cli_common.h"

#include "hm/core/config_compare.h"
#include "hm/core/config_history.h"

#include <QJsonArray>

#include <opencv2/imgcodecs.hpp>

#include <cstdio>
#include <filesystem>
#include <map>

namespace hmcli {

namespace {

/// The columns of the text table, when present: what a person scans for a bent camera.
const char *const kColumns[] = {"offset.pitch", "offset.yaw", "bottom.correction_mid",
                                "top.correction_mid", "bottom.lens.fx", "top.lens.fx"};

} // namespace

int runHistory(const QStringList &args)
{
    QCommandLineParser parser;
    parser.addPositionalArgument("DIR", "A folder holding configurations of one robot (searched "
                                        "recursively, e.g. refit outputs or pulled backups).");
    const QCommandLineOption robotOpt("robot", "The robot to follow when DIR holds several.", "ID");
    const QCommandLineOption jsonOpt("json", "Print the history as one JSON object.");
    const QCommandLineOption plotOpt("plot", "Write the values over time as PNG.", "FILE.png");
    parser.addOptions({robotOpt, jsonOpt, plotOpt});
    int exit = kOk;
    if (!parseCommand(parser, args, "history", "The calibrations of one robot over time.", exit))
        return exit;
    if (parser.positionalArguments().size() != 1)
        return usage("history", "give exactly one folder");
    const std::string dir = str(parser.positionalArguments().front());
    auto h = hm::loadConfigHistory(dir, str(parser.value(robotOpt)));
    if (!h)
        return fail("history", qstr(h.message()));

    if (parser.isSet(plotOpt)) {
        const std::string file = str(parser.value(plotOpt));
        if (!cv::imwrite(file, hm::plotConfigHistory(*h)))
            return fail("history", "cannot write " + qstr(file));
    }
    // Per entry, the headline values and whether each moved since the previous calibration by
    // more than three combined standard errors.
    std::map<std::string, hm::HeadlineValue> previous;
    QJsonArray entries;
    std::vector<std::vector<std::string>> rows;
    for (const hm::HistoryEntry &e : h->entries) {
        QJsonObject o, values;
        o["file"] = qstr(e.file);
        o["date_utc"] = qstr(e.date_utc);
        QJsonArray fits, moved;
        for (const hm::Provenance &p : e.config.provenance)
            fits.append(qstr(p.fit));
        o["fits"] = fits;
        std::map<std::string, std::string> cells;
        for (const hm::HeadlineValue &v : hm::headlineValues(e.config)) {
            QJsonObject vo;
            vo["value"] = v.value;
            vo["std"] = v.std;
            vo["unit"] = qstr(v.unit);
            values[qstr(v.name)] = vo;
            bool jumped = false;
            auto it = previous.find(v.name);
            if (it != previous.end()) {
                const hm::ValueChange change{v.name, v.unit, it->second.value, v.value,
                                             it->second.std, v.std};
                const auto z = change.zScore();
                jumped = z && *z > 3.0;
                if (jumped)
                    moved.append(qstr(v.name));
            }
            char buf[64];
            std::snprintf(buf, sizeof buf, "%.3f%s", v.value, jumped ? "*" : "");
            cells[v.name] = buf;
            previous[v.name] = v;
        }
        o["values"] = values;
        o["moved_since_previous"] = moved;
        entries.append(o);
        std::vector<std::string> row{e.date_utc.empty() ? "(undated)" : e.date_utc,
                                     std::filesystem::path(e.file).lexically_relative(dir).string()};
        for (const char *c : kColumns)
            row.push_back(cells.count(c) ? cells[c] : "-");
        rows.push_back(row);
    }
    if (parser.isSet(jsonOpt)) {
        QJsonObject out;
        out["robot"] = qstr(h->robot_id);
        out["entries"] = entries;
        QJsonArray bad;
        for (const std::string &u : h->unreadable)
            bad.append(qstr(u));
        out["unreadable"] = bad;
        if (parser.isSet(plotOpt))
            out["plot"] = parser.value(plotOpt);
        printJson(out);
        return kOk;
    }
    std::printf("robot %s: %zu calibrations (* = moved by more than 3 standard errors since the "
                "previous one)\n", h->robot_id.c_str(), h->entries.size());
    std::printf("%-21s %-34s", "date", "file");
    for (const char *c : kColumns)
        std::printf(" %22s", c);
    std::printf("\n");
    for (const auto &row : rows) {
        std::printf("%-21s %-34s", row[0].c_str(), row[1].c_str());
        for (std::size_t k = 2; k < row.size(); ++k)
            std::printf(" %22s", row[k].c_str());
        std::printf("\n");
    }
    for (const std::string &u : h->unreadable)
        std::printf("unreadable: %s\n", u.c_str());
    return kOk;
}

} // namespace hmcli
