#pragma once

#include "hm/core/lut.h"
#include "hm/core/lut_commands.h"
#include "hm/core/result.h"

#include <QObject>
#include <QString>

#include <memory>

class QUndoStack;

namespace hm::widgets {

/// The colour table being edited (Tiled's MapDocument shape): owns the core's ColourLut and the
/// QUndoStack whose commands wrap the core's Qt-free LutCommands, knows its file and whether it
/// differs from it, and tells the views when the table changed. The table keeps its address for
/// the document's life (commands are bound to it); opening another table makes a new document.
class ColourTableDocument : public QObject
{
    Q_OBJECT
public:
    explicit ColourTableDocument(hm::ColourLut lut, QString file_path = {}, QObject *parent = nullptr);
    ~ColourTableDocument() override;

    /// Reads a .hmlut file; the error names the file and what is wrong with it.
    static hm::Result<std::unique_ptr<ColourTableDocument>> open(const QString &path);

    const hm::ColourLut &lut() const { return *m_lut; }
    /// The table the core's commands bind to (hm::AssignColoursCommand(doc->commandTarget(), ...)):
    /// change it only through commands given to push(), so that every change can be undone.
    hm::ColourLut &commandTarget() { return *m_lut; }
    QUndoStack *undoStack() const { return m_undo; }
    QString filePath() const { return m_path; }
    /// A name for titles and dialogs: the file's name, or "untitled".
    QString displayName() const;
    /// Edited since it was opened or last saved (the undo stack is not at its clean index).
    bool isModified() const;

    /// Runs the command through the undo stack (one undo step, or part of the open stroke).
    void push(std::unique_ptr<hm::LutCommand> command);
    /// Groups the commands pushed until endStroke() into one undo step (a brush stroke).
    void beginStroke(const QString &text);
    void endStroke();
    bool inStroke() const { return m_stroke_open; }

    /// Writes the table atomically (the previous file stays intact on failure) and marks it clean.
    hm::Status save(const QString &path);
    /// Writes a copy (the recovery file) without changing the path or the clean state.
    hm::Status saveCopy(const QString &path) const;
    /// A table restored from a recovery copy differs from its file until saved.
    void markRecovered();

signals:
    /// After every change of cells: a command done, undone or redone.
    void tableChanged();
    void modifiedChanged(bool modified);
    void filePathChanged(const QString &path);

private:
    friend class LutUndoCommand;
    void notifyChanged() { emit tableChanged(); }

    std::unique_ptr<hm::ColourLut> m_lut;
    QUndoStack *m_undo = nullptr;
    QString m_path;
    bool m_stroke_open = false;
};

} // namespace hm::widgets
