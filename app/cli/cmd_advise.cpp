// hmanager-cli advise [--field F] [--placement X,Y,HEADING]... [--count N] [--json]: before a
// pitch sweep, where to put the robot and which head pitch range to sweep (docs/extrinsic.md).
#include "cli_common.h"

#include "hm/core/sweep_advice.h"
#include "hm/core/field_model.h"
#include "hm/core/units.h"

#include <QJsonArray>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <vector>

namespace hmcli {

namespace {

QJsonObject pitchRangeJson(double lo_rad, double hi_rad)
{
    QJsonObject o;
    o["min_deg"] = hm::radToDeg(lo_rad);
    o["max_deg"] = hm::radToDeg(hi_rad);
    return o;
}

QJsonObject adviceJson(const hm::SweepAdvice &a, int rank)
{
    QJsonObject o;
    o["rank"] = rank;
    o["placement"] = placementJson(a.placement);
    o["crossings"] = a.crossings;
    o["spread_mm"] = a.spread_mm;
    o["score"] = a.score;
    o["sees_lines"] = a.crossings > 0;
    o["offset_mark"] = a.offset_mark;
    if (a.bottom_reaches)
        o["bottom_pitch"] = pitchRangeJson(a.bottom_min_pitch_rad, a.bottom_max_pitch_rad);
    if (a.top_reaches)
        o["top_pitch"] = pitchRangeJson(a.top_min_pitch_rad, a.top_max_pitch_rad);
    if (a.predicted.ok) {
        const hm::SweepAccuracy &p = a.predicted;
        QJsonObject e;
        e["bottom_ray_std_deg"] = hm::radToDeg(p.bottom_ray_std_rad);
        e["top_ray_std_deg"] = hm::radToDeg(p.top_ray_std_rad);
        if (a.offset_mark)
            e["offset_std_deg"] = hm::radToDeg(p.offset_std_rad);
        e["bottom_profile_std_deg"] = hm::radToDeg(p.bottom_profile_std_rad);
        e["top_profile_std_deg"] = hm::radToDeg(p.top_profile_std_rad);
        e["bottom_roll_std_deg"] = hm::radToDeg(p.bottom_roll_std_rad);
        e["top_roll_std_deg"] = hm::radToDeg(p.top_roll_std_rad);
        e["x_std_mm"] = p.x_std_mm;
        e["y_std_mm"] = p.y_std_mm;
        e["heading_std_deg"] = hm::radToDeg(p.heading_std_rad);
        e["crossings"] = p.crossings;
        o["predicted"] = e;
    }
    return o;
}

std::string pitchRangeText(bool reaches, double lo_rad, double hi_rad)
{
    if (!reaches)
        return "out of reach";
    char buf[64];
    std::snprintf(buf, sizeof buf, "%6.1f .. %5.1f", hm::radToDeg(lo_rad), hm::radToDeg(hi_rad));
    return buf;
}

} // namespace

int runAdvise(const QStringList &args)
{
    QCommandLineParser parser;
    const QCommandLineOption fieldOpt("field", "Field preset (spl2012, spl2020) or field file "
                                               "(default spl2012).", "F", "spl2012");
    const QCommandLineOption placementOpt(
        "placement", "Score this placement instead of searching the field: x and y in mm (field "
                     "frame), heading in degrees, or a mark of the field (facing the opponent "
                     "goal). May be given several times.",
        "X,Y,HEADING|NAME");
    const QCommandLineOption countOpt("count", "How many advised placements to print when "
                                               "searching (default 5).", "N", "5");
    const QCommandLineOption jsonOpt("json", "Print the advice as one JSON object.");
    parser.addOptions({fieldOpt, placementOpt, countOpt, jsonOpt});
    int exit = kOk;
    if (!parseCommand(parser, args, "advise",
                      "Where to put the robot for a pitch sweep, and which head pitch range to "
                      "sweep: placements with a field mark ahead for the offset first, then by "
                      "line coverage, each with the standard errors predicted from the sweep's "
                      "geometry (a guide, not a promise: docs/extrinsic.md).", exit))
        return exit;
    if (!parser.positionalArguments().isEmpty())
        return usage("advise", "unexpected argument '" + parser.positionalArguments().first() + "'");

    bool count_ok = false;
    const int count = parser.value(countOpt).toInt(&count_ok);
    if (!count_ok || count < 1 || count > 1000)
        return usage("advise", "--count needs a number 1..1000, got '" + parser.value(countOpt) + "'");

    const std::string field_name = str(parser.value(fieldOpt));
    const bool is_file = std::filesystem::path(field_name).has_extension() ||
                         field_name.find('/') != std::string::npos;
    auto field = is_file ? hm::FieldModel::load(field_name) : hm::FieldModel::preset(field_name);
    if (!field)
        return fail("advise", qstr(field.message()));

    std::vector<hm::Placement> given;
    for (const QString &text : parser.values(placementOpt)) {
        QString error;
        const auto parsed = parsePlacement(text, *field, "--placement", error);
        if (!parsed)
            return usage("advise", error);
        const hm::Placement p = *parsed;
        if (!field->onCarpet({p.x_mm, p.y_mm}))
            return fail("advise", "placement '" + text + "' is off the carpet of field '" +
                                      qstr(field->name()) + "' (" +
                                      QString::number(field->lengthMm(), 'f', 0) + " x " +
                                      QString::number(field->widthMm(), 'f', 0) +
                                      " mm between the lines, " +
                                      QString::number(field->borderMm(), 'f', 0) + " mm border)");
        given.push_back(p);
    }

    const hm::HeadGeometry head = hm::HeadGeometry::naoNominal();
    const hm::Intrinsics camera = hm::naoV6NominalIntrinsics();
    std::vector<hm::SweepAdvice> advice;
    if (given.empty()) {
        advice = hm::adviseSweepPlacements(*field, head, camera, std::size_t(count));
        if (advice.empty())
            return fail("advise", "no placement on field '" + qstr(field->name()) +
                                      "' sees a field line 500-3500 mm away");
    } else {
        for (const hm::Placement &p : given)
            advice.push_back(hm::adviseSweepAt(*field, head, camera, p));
        advice = hm::rankSweepAdvice(std::move(advice));
    }

    // The first station's offset may need a second sweep to carry the bottom profile.
    const std::optional<hm::SweepAdvice> offset_sweep =
        advice.empty() ? std::nullopt : hm::adviseOffsetSweep(*field, head, camera, advice.front());

    if (parser.isSet(jsonOpt)) {
        QJsonObject o;
        o["field"] = qstr(field->name());
        o["mode"] = given.empty() ? "search" : "given";
        QJsonArray list;
        for (std::size_t i = 0; i < advice.size(); ++i)
            list.append(adviceJson(advice[i], int(i) + 1));
        o["advice"] = list;
        if (offset_sweep) {
            QJsonObject e = adviceJson(*offset_sweep, 0);
            e.remove("rank");
            e["bottom_lines_to_deg"] = hm::radToDeg(offset_sweep->predicted.bottom_lines_max_pitch_rad);
            e["for_offset_pitch_deg"] = hm::radToDeg(advice.front().predicted.offset_top_pitch_rad);
            e["first_bottom_lines_to_deg"] = hm::radToDeg(advice.front().predicted.bottom_lines_max_pitch_rad);
            o["offset_sweep"] = e;
        }
        printJson(o);
        return kOk;
    }
    std::printf("pitch-sweep advice on field '%s' (%s), best first:\n", field->name().c_str(),
                given.empty() ? "searched over marks and a 500 mm grid" : "the given placements");
    std::printf("%4s %9s %9s %8s %9s %9s %7s %19s %4s  %-16s %-16s\n", "rank", "x mm", "y mm",
                "heading", "crossings", "spread mm", "score", "predicted b/t/off", "mark",
                "bottom pitch deg", "top pitch deg");
    for (std::size_t i = 0; i < advice.size(); ++i) {
        const hm::SweepAdvice &a = advice[i];
        std::printf("%4zu %9.0f %9.0f %8.1f %9d %9.0f %7.1f ", i + 1, a.placement.x_mm,
                    a.placement.y_mm, hm::radToDeg(a.placement.heading_rad), a.crossings,
                    a.spread_mm, a.score);
        if (a.predicted.ok && a.offset_mark)
            std::printf("%5.3f/%5.3f/%5.3f  ", hm::radToDeg(a.predicted.bottom_ray_std_rad),
                        hm::radToDeg(a.predicted.top_ray_std_rad), hm::radToDeg(a.predicted.offset_std_rad));
        else if (a.predicted.ok)
            std::printf("%5.3f/%5.3f/    -  ", hm::radToDeg(a.predicted.bottom_ray_std_rad),
                        hm::radToDeg(a.predicted.top_ray_std_rad));
        else
            std::printf("%19s  ", "-");
        std::printf("%4s  ", a.offset_mark ? "yes" : "no");
        if (a.crossings > 0)
            std::printf("%-16s %-16s\n",
                        pitchRangeText(a.bottom_reaches, a.bottom_min_pitch_rad, a.bottom_max_pitch_rad).c_str(),
                        pitchRangeText(a.top_reaches, a.top_min_pitch_rad, a.top_max_pitch_rad).c_str());
        else
            std::printf("no field line 500-3500 mm ahead\n");
    }
    if (offset_sweep) {
        const hm::SweepAdvice &f = advice.front();
        std::printf("offset: from rank 1 the top camera centres the mark at %.1f deg of head pitch, "
                    "where the bottom camera sees no line (its lines end at %.1f deg; predicted "
                    "offset +-%.3f deg). Sweep from %s as well (its bottom camera sees lines to "
                    "%.1f deg) and fit both sweeps with rank 1's offset frames: hmanager-cli fit "
                    "extrinsic SWEEP1 SWEEP2 OFFSET1\n",
                    hm::radToDeg(f.predicted.offset_top_pitch_rad),
                    hm::radToDeg(f.predicted.bottom_lines_max_pitch_rad),
                    hm::radToDeg(f.predicted.offset_std_rad),
                    hm::placementArgument(offset_sweep->placement).c_str(),
                    hm::radToDeg(offset_sweep->predicted.bottom_lines_max_pitch_rad));
    }
    std::printf("predicted: the standard errors (deg) of the bottom and top cameras' rays and of "
                "the offset, from the sweep's geometry with 0.5 px of noise and a cubic profile per "
                "camera (a guide, not a promise: on rendered robots the real errors were up to 10 "
                "times these at some stations and under them at another); mark: a field mark "
                "1-3.5 m ahead for the offset\n");
    return kOk;
}

} // namespace hmcli
