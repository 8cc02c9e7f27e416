#include "hm/core/lut_commands.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <unordered_set>

namespace hm {

namespace {

// Calls f(index) for every cell whose centre lies within radius_levels of c, and always for the
// cell holding c itself (a click with radius 0 assigns exactly the clicked colour's cell).
template <typename F>
void forCellsNear(const ColourLut &lut, const Yuv &c, double radius_levels, F &&f)
{
    const int s = lut.shift();
    const int n = lut.cellsPerAxis();
    const double size = lut.cellSizeLevels();
    const int cy = c.y >> s, cu = c.u >> s, cv = c.v >> s;
    const int reach = int(std::ceil(std::max(0.0, radius_levels) / size));
    const double r2 = radius_levels * radius_levels;
    for (int y = std::max(0, cy - reach); y <= std::min(n - 1, cy + reach); ++y)
        for (int u = std::max(0, cu - reach); u <= std::min(n - 1, cu + reach); ++u)
            for (int v = std::max(0, cv - reach); v <= std::min(n - 1, cv + reach); ++v) {
                const bool own = y == cy && u == cu && v == cv;
                if (!own) {
                    // Distance from the clicked colour to the cell's centre, in levels.
                    const double dy = (y + 0.5) * size - (c.y + 0.5);
                    const double du = (u + 0.5) * size - (c.u + 0.5);
                    const double dv = (v + 0.5) * size - (c.v + 0.5);
                    if (dy * dy + du * du + dv * dv > r2)
                        continue;
                }
                f(lut.cellIndexOfCell(y, u, v));
            }
}

// A colour under light `gain` times as bright: its RGB (BT.601 full range, as yuyv.h) scaled and
// clipped at 255, back in YUV as a frame's pixels are (yuvFromBgr).
Yuv underLight(const Yuv &c, double gain)
{
    const double y = c.y, u = c.u - 128.0, v = c.v - 128.0;
    const auto lit = [gain](double x) { return int(std::lround(std::clamp(gain * std::clamp(x, 0.0, 255.0), 0.0, 255.0))); };
    return yuvFromBgr(lit(y + 1.772 * u), lit(y - 0.344136 * u - 0.714136 * v), lit(y + 1.402 * v));
}

// Calls f(index) for every cell near c (forCellsNear) and, with a light range, near c as it looks
// under every light in the range: the path in YUV is sampled at most half a cell (or half the
// radius, if smaller) apart.
template <typename F>
void forCellsNearUnderLight(const ColourLut &lut, const Yuv &c, double radius_levels,
                            const LightRange &light, F &&f)
{
    forCellsNear(lut, c, radius_levels, f);
    // Beyond a gain of 16 every colour but black is clipped white: a larger (or infinite) gain
    // adds nothing but samples.
    constexpr double kMaxGain = 16.0;
    const double lo = std::min(light.min_gain, light.max_gain);
    const double hi = std::min(std::max(light.min_gain, light.max_gain), kMaxGain);
    if (!(hi > lo) || !(lo >= 0.0))
        return;
    // Y, U and V change by at most 255 levels per unit of gain for a colour in range.
    const double step = 0.5 * std::max(1.0, std::min(double(lut.cellSizeLevels()), std::max(radius_levels, 1.0)));
    const int n = std::max(1, int(std::ceil((hi - lo) * 255.0 / step)));
    for (int k = 0; k <= n; ++k)
        forCellsNear(lut, underLight(c, lo + (hi - lo) * k / n), radius_levels, f);
}

std::string className(const ColourLut &lut, ClassId id)
{
    return id < lut.classes().size() ? lut.classes().at(id).name : "#" + std::to_string(int(id));
}

std::string radiusText(double radius_levels)
{
    char buf[32];
    std::snprintf(buf, sizeof buf, " (r=%g)", radius_levels);
    return radius_levels > 0 ? buf : "";
}

} // namespace

void LutCommand::redo()
{
    if (!m_computed) {
        m_changes = computeChanges(*m_lut);
        m_computed = true;
    }
    for (const CellChange &c : m_changes)
        m_lut->setCell(c.index, c.after);
}

void LutCommand::undo()
{
    // Reverse order: a command may list a cell once only, but undo must not depend on that.
    for (auto it = m_changes.rbegin(); it != m_changes.rend(); ++it)
        m_lut->setCell(it->index, it->before);
}

AssignColoursCommand::AssignColoursCommand(ColourLut &lut, std::vector<Yuv> colours, ClassId cls,
                                           double radius_levels, AssignPolicy policy, LightRange light)
    : LutCommand(lut), m_colours(std::move(colours)), m_class(cls),
      m_radius_levels(radius_levels), m_policy(policy), m_light(light)
{
}

std::string AssignColoursCommand::text() const
{
    std::string light;
    if (m_light.min_gain != 1.0 || m_light.max_gain != 1.0) {
        char buf[64];
        std::snprintf(buf, sizeof buf, " (light x%g-%g)", m_light.min_gain, m_light.max_gain);
        light = buf;
    }
    return "assign " + className(lut(), m_class) +
           (m_colours.size() == 1 ? "" : " from " + std::to_string(m_colours.size()) + " colours") +
           radiusText(m_radius_levels) + light;
}

std::vector<LutCommand::CellChange> AssignColoursCommand::computeChanges(const ColourLut &lut) const
{
    std::vector<CellChange> out;
    if (m_class >= lut.classes().size())
        return out; // an id the table does not have changes nothing
    std::vector<char> seen(lut.cellCount(), 0);
    for (const Yuv &c : m_colours)
        forCellsNearUnderLight(lut, c, m_radius_levels, m_light, [&](std::size_t i) {
            if (seen[i])
                return;
            seen[i] = 1;
            const ClassId before = lut.cell(i);
            if (before == m_class)
                return;
            if (m_policy == AssignPolicy::KeepAssigned && before != kUnknownClass)
                return;
            out.push_back({std::uint32_t(i), before, m_class});
        });
    return out;
}

EraseColoursCommand::EraseColoursCommand(ColourLut &lut, std::vector<Yuv> colours,
                                         double radius_levels, std::optional<ClassId> only)
    : LutCommand(lut), m_colours(std::move(colours)), m_radius_levels(radius_levels), m_only(only)
{
}

std::string EraseColoursCommand::text() const
{
    return "erase" + (m_only ? " " + className(lut(), *m_only) : std::string()) +
           radiusText(m_radius_levels);
}

std::vector<LutCommand::CellChange> EraseColoursCommand::computeChanges(const ColourLut &lut) const
{
    std::vector<CellChange> out;
    std::vector<char> seen(lut.cellCount(), 0);
    for (const Yuv &c : m_colours)
        forCellsNear(lut, c, m_radius_levels, [&](std::size_t i) {
            if (seen[i])
                return;
            seen[i] = 1;
            const ClassId before = lut.cell(i);
            if (before == kUnknownClass || (m_only && before != *m_only))
                return;
            out.push_back({std::uint32_t(i), before, kUnknownClass});
        });
    return out;
}

ClearClassCommand::ClearClassCommand(ColourLut &lut, ClassId cls) : LutCommand(lut), m_class(cls) {}

std::string ClearClassCommand::text() const
{
    return "clear " + className(lut(), m_class);
}

std::vector<LutCommand::CellChange> ClearClassCommand::computeChanges(const ColourLut &lut) const
{
    std::vector<CellChange> out;
    if (m_class == kUnknownClass)
        return out;
    for (std::size_t i = 0; i < lut.cellCount(); ++i)
        if (lut.cell(i) == m_class)
            out.push_back({std::uint32_t(i), m_class, kUnknownClass});
    return out;
}

MergeTablesCommand::MergeTablesCommand(ColourLut &lut, std::vector<ClassId> other_in_ours,
                                       MergePolicy policy, std::string other_name)
    : LutCommand(lut), m_other_cells(std::move(other_in_ours)), m_policy(policy),
      m_other_name(std::move(other_name))
{
}

Result<std::unique_ptr<MergeTablesCommand>>
MergeTablesCommand::create(ColourLut &lut, const ColourLut &other, MergePolicy policy)
{
    std::vector<ClassId> map(std::size_t(other.classes().size()), kUnknownClass);
    for (int i = 1; i < other.classes().size(); ++i) {
        const std::string &name = other.classes().at(ClassId(i)).name;
        auto ours = lut.classes().find(name);
        if (!ours)
            return makeError("cannot merge: the other table's class '" + name +
                             "' is not in this table's class list");
        map[std::size_t(i)] = *ours;
    }
    std::vector<ClassId> resampled(lut.cellCount());
    for (std::size_t i = 0; i < lut.cellCount(); ++i)
        resampled[i] = map[other.classify(lut.cellCentre(i))];
    std::string name = std::to_string(other.bits()) + "-bit table";
    return std::unique_ptr<MergeTablesCommand>(
        new MergeTablesCommand(lut, std::move(resampled), policy, std::move(name)));
}

std::string MergeTablesCommand::text() const
{
    return "merge " + m_other_name +
           (m_policy == MergePolicy::FillUnknown ? " (fill unknown)" : " (other wins)");
}

std::vector<LutCommand::CellChange> MergeTablesCommand::computeChanges(const ColourLut &lut) const
{
    std::vector<CellChange> out;
    for (std::size_t i = 0; i < lut.cellCount(); ++i) {
        const ClassId theirs = m_other_cells[i];
        const ClassId ours = lut.cell(i);
        if (theirs == kUnknownClass || theirs == ours)
            continue;
        if (m_policy == MergePolicy::FillUnknown && ours != kUnknownClass)
            continue;
        out.push_back({std::uint32_t(i), ours, theirs});
    }
    return out;
}

Result<std::vector<Yuv>> yuvSamples(const cv::Mat &frame, const cv::Mat &mask)
{
    if (frame.empty() || (frame.type() != CV_8UC2 && frame.type() != CV_8UC3))
        return makeError("region samples need a YUYV (CV_8UC2) or BGR (CV_8UC3) frame");
    if (frame.type() == CV_8UC2 && frame.cols % 2 != 0)
        return makeError("a YUYV frame must have an even width");
    if (!mask.empty() && (mask.type() != CV_8UC1 || mask.size() != frame.size()))
        return makeError("the region mask must be CV_8UC1 of the frame's size");
    std::unordered_set<std::uint32_t> seen;
    std::vector<Yuv> out;
    auto add = [&](Yuv c) {
        const std::uint32_t key = std::uint32_t(c.y) << 16 | std::uint32_t(c.u) << 8 | c.v;
        if (seen.insert(key).second)
            out.push_back(c);
    };
    for (int v = 0; v < frame.rows; ++v) {
        const std::uint8_t *p = frame.ptr<std::uint8_t>(v);
        const std::uint8_t *m = mask.empty() ? nullptr : mask.ptr<std::uint8_t>(v);
        for (int u = 0; u < frame.cols; ++u) {
            if (m && !m[u])
                continue;
            if (frame.type() == CV_8UC2) {
                const std::uint8_t *pair = p + 4 * (u / 2);
                add(Yuv{p[2 * u], pair[1], pair[3]});
            } else {
                add(yuvFromBgr(p[3 * u], p[3 * u + 1], p[3 * u + 2]));
            }
        }
    }
    return out;
}

void LutUndoStack::push(std::unique_ptr<LutCommand> command)
{
    m_commands.resize(m_index);
    command->redo();
    m_commands.push_back(std::move(command));
    m_index = m_commands.size();
}

void LutUndoStack::undo()
{
    if (canUndo())
        m_commands[--m_index]->undo();
}

void LutUndoStack::redo()
{
    if (canRedo())
        m_commands[m_index++]->redo();
}

} // namespace hm
