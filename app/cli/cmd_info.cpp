// hmanager-cli info DIR [--json]: summarise and validate an image set.
#include "cli_common.h"

#include "hm/core/imageset.h"
#include "hm/core/units.h"

#include <QJsonArray>

#include <cstdio>

namespace hmcli {

QJsonObject summaryJson(const hm::ImageSet &set, const hm::ImageSetSummary &s)
{
    QJsonObject o;
    o["dir"] = qstr(set.dir);
    o["field"] = qstr(set.field_preset);
    o["robot"] = qstr(set.robot_id);
    o["frames"] = int(s.frames);
    QJsonObject cams;
    for (const auto &[cam, purposes] : s.per_camera_purpose) {
        QJsonObject p;
        for (const auto &[purpose, n] : purposes)
            p[qstr(purpose)] = n;
        cams[qstr(cam)] = p;
    }
    o["cameras"] = cams;
    o["pitch_min_deg"] = hm::radToDeg(s.min_pitch_rad);
    o["pitch_max_deg"] = hm::radToDeg(s.max_pitch_rad);
    o["yaw_min_deg"] = hm::radToDeg(s.min_yaw_rad);
    o["yaw_max_deg"] = hm::radToDeg(s.max_yaw_rad);
    QJsonObject sizes;
    for (const auto &[size, n] : s.sizes)
        sizes[qstr(size)] = n;
    o["sizes"] = sizes;
    QJsonObject formats;
    for (const auto &[f, n] : s.formats)
        formats[qstr(f)] = n;
    o["formats"] = formats;
    o["has_truth"] = s.has_truth;
    QJsonArray problems;
    for (const auto &p : s.problems)
        problems.append(qstr(p));
    o["problems"] = problems;
    o["valid"] = s.problems.empty();
    return o;
}

void printSummaryText(const hm::ImageSet &set, const hm::ImageSetSummary &s)
{
    std::printf("image set %s\n", set.dir.c_str());
    std::printf("  field %s, robot %s, %zu frames%s\n", set.field_preset.c_str(),
                set.robot_id.c_str(), s.frames, s.has_truth ? ", simulated (truth.xml beside it)" : "");
    for (const auto &[cam, purposes] : s.per_camera_purpose) {
        std::printf("  %-6s camera:", cam.c_str());
        for (const auto &[purpose, n] : purposes)
            std::printf(" %d %s", n, purpose.c_str());
        std::printf("\n");
    }
    std::printf("  head pitch %.2f .. %.2f deg, yaw %.2f .. %.2f deg\n", hm::radToDeg(s.min_pitch_rad),
                hm::radToDeg(s.max_pitch_rad), hm::radToDeg(s.min_yaw_rad), hm::radToDeg(s.max_yaw_rad));
    std::printf("  sizes:");
    for (const auto &[size, n] : s.sizes)
        std::printf(" %s (%d)", size.c_str(), n);
    std::printf("; formats:");
    for (const auto &[f, n] : s.formats)
        std::printf(" %s (%d)", f.c_str(), n);
    std::printf("\n");
    if (s.problems.empty()) {
        std::printf("  valid: every frame loads and matches the manifest\n");
    } else {
        std::printf("  INVALID: %zu problem(s)\n", s.problems.size());
        for (const auto &p : s.problems)
            std::printf("    %s\n", p.c_str());
    }
}

int runInfo(const QStringList &args)
{
    QCommandLineParser parser;
    parser.addPositionalArgument("DIR", "Image set folder (holding manifest.xml).");
    const QCommandLineOption json("json", "Print the summary as one JSON object.");
    const QCommandLineOption quick("no-decode", "Check the manifest only; do not decode frames.");
    parser.addOptions({json, quick});
    int exit = kOk;
    if (!parseCommand(parser, args, "info", "Summarise an image set and validate every frame.", exit))
        return exit;
    const QStringList pos = parser.positionalArguments();
    if (pos.size() != 1)
        return usage("info", "expected exactly one image set folder");

    auto set = hm::ImageSet::read(str(pos.at(0)));
    if (!set)
        return fail("info", qstr(set.message()));
    const hm::ImageSetSummary s = hm::summarize(*set, !parser.isSet(quick));
    if (parser.isSet(json))
        printJson(summaryJson(*set, s));
    else
        printSummaryText(*set, s);
    if (!s.problems.empty()) {
        std::fprintf(stderr, "hmanager-cli info: %zu frame(s) invalid, first: %s\n",
                     s.problems.size(), s.problems.front().c_str());
        return kFailed;
    }
    return kOk;
}

} // namespace hmcli
