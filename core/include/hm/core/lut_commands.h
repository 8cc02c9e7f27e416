#pragma once

#include "hm/core/lut.h"
#include "hm/core/result.h"

#include <opencv2/core/mat.hpp>

#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

namespace hm {

/// Whether an assignment may take cells that another class already holds.
enum class AssignPolicy {
    Overwrite,   ///< the new class wins everywhere in the neighbourhood
    KeepAssigned ///< only unknown cells change (refining without undoing earlier clicks)
};

/// An edit of a colour table that can be undone and redone (QUndoCommand's shape, without Qt: the
/// GUI wraps each in a QUndoCommand that forwards redo/undo). The table is bound at construction
/// and must outlive the command. The first redo() computes the cells it changes and remembers
/// their old classes, so redo after undo restores exactly the same state.
class LutCommand
{
public:
    explicit LutCommand(ColourLut &lut) : m_lut(&lut) {}
    virtual ~LutCommand() = default;
    LutCommand(const LutCommand &) = delete;
    LutCommand &operator=(const LutCommand &) = delete;

    void redo();
    void undo();
    /// What the command does, for an undo menu ("assign field (r=8)").
    virtual std::string text() const = 0;
    /// Cells the command changed (valid after the first redo).
    std::size_t changedCells() const { return m_changes.size(); }

protected:
    struct CellChange {
        std::uint32_t index;
        ClassId before;
        ClassId after;
    };
    /// The cells to change and their new class, given the table as it is before the command.
    virtual std::vector<CellChange> computeChanges(const ColourLut &lut) const = 0;
    const ColourLut &lut() const { return *m_lut; }

private:
    ColourLut *m_lut;
    std::vector<CellChange> m_changes;
    bool m_computed = false;
};

/// The light a click also covers: the clicked colour as the same surface shows it under light
/// from min_gain to max_gain times as bright (its RGB scaled by the gain and clipped at 255, as a
/// brighter or dimmer light or exposure, lighting gradients and vignetting change it). Chroma
/// grows with brightness, so a surface's colours under changing light lie along a ray in YUV,
/// not in a ball around one colour. {1, 1}: the clicked colour only.
struct LightRange {
    double min_gain = 1.0;
    double max_gain = 1.0;
};

/// Assigns colours and every cell within radius_levels of them (Euclidean in YUV levels) to a
/// class. One colour is a click on a pixel; many colours are a region (see yuvSamples). With a
/// light range, every cell within radius_levels of a colour as it looks under that light.
class AssignColoursCommand : public LutCommand
{
public:
    AssignColoursCommand(ColourLut &lut, std::vector<Yuv> colours, ClassId cls,
                         double radius_levels = 0.0, AssignPolicy policy = AssignPolicy::Overwrite,
                         LightRange light = {});
    std::string text() const override;

protected:
    std::vector<CellChange> computeChanges(const ColourLut &lut) const override;

private:
    std::vector<Yuv> m_colours;
    ClassId m_class;
    double m_radius_levels;
    AssignPolicy m_policy;
    LightRange m_light;
};

/// Sets colours and their neighbourhood back to unknown; with `only`, only cells of that class.
class EraseColoursCommand : public LutCommand
{
public:
    EraseColoursCommand(ColourLut &lut, std::vector<Yuv> colours, double radius_levels = 0.0,
                        std::optional<ClassId> only = std::nullopt);
    std::string text() const override;

protected:
    std::vector<CellChange> computeChanges(const ColourLut &lut) const override;

private:
    std::vector<Yuv> m_colours;
    double m_radius_levels;
    std::optional<ClassId> m_only;
};

/// Sets every cell of one class to unknown.
class ClearClassCommand : public LutCommand
{
public:
    ClearClassCommand(ColourLut &lut, ClassId cls);
    std::string text() const override;

protected:
    std::vector<CellChange> computeChanges(const ColourLut &lut) const override;

private:
    ClassId m_class;
};

enum class MergePolicy {
    FillUnknown, ///< the other table only fills cells this one leaves unknown
    OtherWins    ///< every cell the other table assigns takes its class
};

/// Merges another table into this one. Classes are matched by name; the tables may differ in
/// bits per channel (each cell takes the other table's class at its centre colour).
class MergeTablesCommand : public LutCommand
{
public:
    /// Fails when the other table has a class this one does not know.
    static Result<std::unique_ptr<MergeTablesCommand>> create(ColourLut &lut, const ColourLut &other,
                                                              MergePolicy policy);
    std::string text() const override;

protected:
    std::vector<CellChange> computeChanges(const ColourLut &lut) const override;

private:
    MergeTablesCommand(ColourLut &lut, std::vector<ClassId> other_in_ours, MergePolicy policy,
                       std::string other_name);

    std::vector<ClassId> m_other_cells; ///< the other table resampled to ours, ids mapped to ours
    MergePolicy m_policy;
    std::string m_other_name;
};

/// The colours of a frame's pixels inside a mask (CV_8UC1, non-zero = inside; empty = all), for
/// "assign from region". frame is YUYV (CV_8UC2) or BGR (CV_8UC3). Duplicates are removed.
Result<std::vector<Yuv>> yuvSamples(const cv::Mat &frame, const cv::Mat &mask = {});

/// A linear undo history of colour-table commands for code without Qt (the CLI, tests).
class LutUndoStack
{
public:
    /// Runs the command and puts it on top; commands above the current index are dropped.
    void push(std::unique_ptr<LutCommand> command);
    bool canUndo() const { return m_index > 0; }
    bool canRedo() const { return m_index < m_commands.size(); }
    void undo();
    void redo();
    std::size_t count() const { return m_commands.size(); }
    std::size_t index() const { return m_index; }

private:
    std::vector<std::unique_ptr<LutCommand>> m_commands;
    std::size_t m_index = 0;
};

} // namespace hm
