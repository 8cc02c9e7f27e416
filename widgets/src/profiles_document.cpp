#include "hm/widgets/profiles_document.h"

#include "hm/core/atomic_file.h"

#include <QFileInfo>
#include <QUndoCommand>
#include <QUndoStack>

namespace hm::widgets {

/// One edit: the profiles before and after it, whole (a few kilobytes), so undo restores them
/// exactly whatever the edit was.
class ProfilesUndoCommand : public QUndoCommand
{
public:
    ProfilesUndoCommand(ProfilesDocument *doc, const QString &text, hm::LandmarkProfiles before,
                        hm::LandmarkProfiles after)
        : QUndoCommand(text), m_doc(doc), m_before(std::move(before)), m_after(std::move(after))
    {
    }
    void redo() override { m_doc->setProfiles(m_after); }
    void undo() override { m_doc->setProfiles(m_before); }

private:
    ProfilesDocument *m_doc;
    hm::LandmarkProfiles m_before;
    hm::LandmarkProfiles m_after;
};

ProfilesDocument::ProfilesDocument(hm::LandmarkProfiles profiles, QString file_path, QObject *parent)
    : QObject(parent), m_profiles(std::move(profiles)), m_undo(new QUndoStack(this)),
      m_path(std::move(file_path))
{
    connect(m_undo, &QUndoStack::cleanChanged, this, [this](bool clean) { emit modifiedChanged(!clean); });
}

ProfilesDocument::~ProfilesDocument()
{
    // The commands point at the document: they go before it does.
    m_undo->clear();
}

hm::Result<std::unique_ptr<ProfilesDocument>> ProfilesDocument::open(const QString &path)
{
    auto profiles = hm::LandmarkProfiles::load(path.toStdString());
    if (!profiles)
        return profiles.error();
    return std::make_unique<ProfilesDocument>(std::move(*profiles), path);
}

QString ProfilesDocument::displayName() const
{
    return m_path.isEmpty() ? tr("untitled") : QFileInfo(m_path).fileName();
}

bool ProfilesDocument::isModified() const
{
    return !m_undo->isClean();
}

hm::Status ProfilesDocument::applyEdit(const QString &text, std::vector<hm::LandmarkProfile> profiles,
                                       std::string field_class, std::vector<std::string> ground_classes)
{
    // The source names what the line numbers count: the document as it would be saved.
    const std::string source = tr("%1 (edited)").arg(displayName()).toStdString();
    auto edited = hm::LandmarkProfiles::fromParts(std::move(field_class), std::move(ground_classes),
                                                  std::move(profiles), source);
    if (!edited)
        return edited.error();
    if (edited->toXml() == m_profiles.toXml())
        return hm::Status::success(); // nothing changed: no empty undo step
    m_undo->push(new ProfilesUndoCommand(this, text, m_profiles, std::move(*edited)));
    return hm::Status::success();
}

hm::Status ProfilesDocument::applyEdit(const QString &text, std::vector<hm::LandmarkProfile> profiles)
{
    return applyEdit(text, std::move(profiles), m_profiles.fieldClass(), m_profiles.groundClasses());
}

hm::Status ProfilesDocument::save(const QString &path)
{
    const std::string xml = m_profiles.toXml();
    hm::Status s = hm::writeFileAtomically(path.toStdString(), xml);
    if (!s)
        return s;
    // The same values, now read from the file: later messages (checkClasses) name it and its lines.
    if (auto saved = hm::LandmarkProfiles::parse(xml, path.toStdString()))
        m_profiles = std::move(*saved);
    m_undo->setClean();
    if (path != m_path) {
        m_path = path;
        emit filePathChanged(m_path);
    }
    return s;
}

hm::Status ProfilesDocument::saveCopy(const QString &path) const
{
    return hm::writeFileAtomically(path.toStdString(), m_profiles.toXml());
}

void ProfilesDocument::setProfiles(const hm::LandmarkProfiles &profiles)
{
    m_profiles = profiles;
    emit profilesChanged();
}

} // namespace hm::widgets
