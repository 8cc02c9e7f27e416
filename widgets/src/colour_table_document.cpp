#include "hm/widgets/colour_table_document.h"

#include <QFileInfo>
#include <QUndoCommand>
#include <QUndoStack>

namespace hm::widgets {

/// A QUndoCommand forwarding to a core LutCommand: the core command remembers the cells it
/// changed and their old classes, so undo restores the table bit for bit.
class LutUndoCommand : public QUndoCommand
{
public:
    LutUndoCommand(ColourTableDocument *doc, std::unique_ptr<hm::LutCommand> command)
        : QUndoCommand(QString::fromStdString(command->text())), m_doc(doc), m_command(std::move(command))
    {
    }
    void redo() override
    {
        m_command->redo();
        m_doc->notifyChanged();
    }
    void undo() override
    {
        m_command->undo();
        m_doc->notifyChanged();
    }

private:
    ColourTableDocument *m_doc;
    std::unique_ptr<hm::LutCommand> m_command;
};

ColourTableDocument::ColourTableDocument(hm::ColourLut lut, QString file_path, QObject *parent)
    : QObject(parent), m_lut(std::make_unique<hm::ColourLut>(std::move(lut))),
      m_undo(new QUndoStack(this)), m_path(std::move(file_path))
{
    connect(m_undo, &QUndoStack::cleanChanged, this, [this](bool clean) { emit modifiedChanged(!clean); });
}

ColourTableDocument::~ColourTableDocument()
{
    // The commands hold a pointer to the table: they go before it does.
    m_undo->clear();
}

hm::Result<std::unique_ptr<ColourTableDocument>> ColourTableDocument::open(const QString &path)
{
    auto lut = hm::ColourLut::load(path.toStdString());
    if (!lut)
        return lut.error();
    return std::make_unique<ColourTableDocument>(std::move(*lut), path);
}

QString ColourTableDocument::displayName() const
{
    return m_path.isEmpty() ? tr("untitled") : QFileInfo(m_path).fileName();
}

bool ColourTableDocument::isModified() const
{
    return !m_undo->isClean();
}

void ColourTableDocument::push(std::unique_ptr<hm::LutCommand> command)
{
    m_undo->push(new LutUndoCommand(this, std::move(command)));
}

void ColourTableDocument::beginStroke(const QString &text)
{
    if (m_stroke_open)
        return;
    m_undo->beginMacro(text);
    m_stroke_open = true;
}

void ColourTableDocument::endStroke()
{
    if (!m_stroke_open)
        return;
    m_undo->endMacro();
    m_stroke_open = false;
}

hm::Status ColourTableDocument::save(const QString &path)
{
    hm::Status s = m_lut->save(path.toStdString());
    if (!s)
        return s;
    m_undo->setClean();
    if (path != m_path) {
        m_path = path;
        emit filePathChanged(m_path);
    }
    return s;
}

hm::Status ColourTableDocument::saveCopy(const QString &path) const
{
    return m_lut->save(path.toStdString());
}

void ColourTableDocument::markRecovered()
{
    m_undo->resetClean();
    emit modifiedChanged(true);
}

} // namespace hm::widgets
