#pragma once

#include "hm/core/landmark_profiles.h"
#include "hm/core/result.h"

#include <QObject>
#include <QString>

#include <memory>
#include <string>
#include <vector>

class QUndoStack;

namespace hm::widgets {

/// The landmark profiles being edited (the shape of ColourTableDocument): owns the core's
/// LandmarkProfiles and a QUndoStack of whole-profile snapshots, knows its file and whether it
/// differs from it. Every edit is checked by LandmarkProfiles::fromParts, i.e. by the reader, so
/// the document never holds profiles the file format would refuse.
class ProfilesDocument : public QObject
{
    Q_OBJECT
public:
    explicit ProfilesDocument(hm::LandmarkProfiles profiles, QString file_path = {},
                              QObject *parent = nullptr);
    ~ProfilesDocument() override;

    /// Reads a profiles file; the error is the reader's (file, line, element, what).
    static hm::Result<std::unique_ptr<ProfilesDocument>> open(const QString &path);

    const hm::LandmarkProfiles &profiles() const { return m_profiles; }
    QUndoStack *undoStack() const { return m_undo; }
    QString filePath() const { return m_path; }
    /// A name for titles and dialogs: the file's name, or "untitled".
    QString displayName() const;
    /// Edited since it was opened or last saved (the undo stack is not at its clean index).
    bool isModified() const;

    /// Replaces the profiles with edited values as one undo step named text. Invalid values are
    /// refused with the reader's message (its line is one of the document as it would be saved)
    /// and change nothing; values equal to the current ones are accepted without an undo step.
    hm::Status applyEdit(const QString &text, std::vector<hm::LandmarkProfile> profiles,
                         std::string field_class, std::vector<std::string> ground_classes);
    /// The same, keeping the field and ground classes.
    hm::Status applyEdit(const QString &text, std::vector<hm::LandmarkProfile> profiles);

    /// Writes the profiles atomically (the previous file stays intact on failure) and marks them
    /// clean; profiles().source() is then the file, its line numbers the file's.
    hm::Status save(const QString &path);
    /// Writes a copy (the recovery file) without changing the path or the clean state.
    hm::Status saveCopy(const QString &path) const;

signals:
    /// After every change of the profiles: an edit applied, undone or redone.
    void profilesChanged();
    void modifiedChanged(bool modified);
    void filePathChanged(const QString &path);

private:
    friend class ProfilesUndoCommand;
    void setProfiles(const hm::LandmarkProfiles &profiles);

    hm::LandmarkProfiles m_profiles;
    QUndoStack *m_undo = nullptr;
    QString m_path;
};

} // namespace hm::widgets
