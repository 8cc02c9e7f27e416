#pragma once

#include "hm/core/landmark_profiles.h"
#include "hm/core/landmarks.h"

#include <QPointer>
#include <QString>
#include <QWidget>

#include <optional>
#include <string>
#include <vector>

class QComboBox;
class QLabel;
class QLineEdit;
class QListWidget;
class QPushButton;
class QTableWidget;
class QTableWidgetItem;
class QToolButton;

namespace hm::widgets {

class ProfilesDocument;

/// Form over a ProfilesDocument: the field and ground classes, a landmark chooser, the chosen
/// landmark's name, kind, classes, sizes and limits. Every edit goes through
/// ProfilesDocument::applyEdit; a refused one shows the reader's message in red under the form
/// and the form goes back to the document's values. Below, the candidates of the frame in view:
/// per profile how many were accepted and rejected, and by which limit.
///
/// objectNames for tests: fieldClassEdit, groundClassesEdit, landmarkCombo, addLandmarkButton,
/// removeLandmarkButton, nameEdit, kindLabel, classesEdit, sizeEdit, heightEdit, limitsTable
/// (columns quantity, min, max; the quantity is a QComboBox cell widget), addLimitButton,
/// removeLimitButton, profileErrorLabel, candidateCounts, rejectedCandidates.
class ProfileEditor : public QWidget
{
    Q_OBJECT
public:
    enum LimitColumn { QuantityColumn = 0, MinColumn = 1, MaxColumn = 2 };

    explicit ProfileEditor(QWidget *parent = nullptr);
    ~ProfileEditor() override;

    /// The document edited; may be null (an empty, disabled form). Not owned.
    void setDocument(ProfilesDocument *doc);
    ProfilesDocument *document() const { return m_doc; }

    /// Index of the landmark in the form (into profiles()), -1 without a document.
    int currentLandmark() const { return m_doc ? m_current : -1; }
    void setCurrentLandmark(int index);
    /// The message of the last refused edit; empty after an accepted one.
    QString errorText() const;

    /// Appends a landmark of that kind (named after the kind, classes of the first landmark of
    /// the kind or a default, no limits) and shows it.
    void addLandmark(hm::LandmarkKind kind);
    void removeCurrentLandmark();
    /// Adds a row for the first quantity the landmark does not bound yet; it becomes a limit once
    /// it has a min or a max (a limit needs one).
    void addLimitRow();
    void removeCurrentLimit();

public slots:
    /// The candidates of the frame in view, counted per profile (kept until the next call).
    void showLandmarks(const hm::Landmarks &landmarks);
    void clearLandmarks();

private:
    void buildUi();
    /// Form from the document (also the revert after a refused edit).
    void refresh();
    void fillLimitRow(int row, hm::LandmarkKind kind, const std::string &quantity,
                      const std::optional<double> &min, const std::optional<double> &max);
    void showCandidateCounts();

    /// The current landmark as the form shows it; an error (the reader's words) for a number
    /// the form cannot hold.
    hm::Result<hm::LandmarkProfile> formProfile(std::vector<std::string> *remaining_drafts) const;
    /// Applies the form (the current landmark replaced by formProfile()) as one edit.
    void commitForm(const QString &text);
    /// Applies profiles as one edit; false (and the message shown) when refused. The caller
    /// refreshes the form (an accepted change has refreshed it already).
    bool commit(const QString &text, std::vector<hm::LandmarkProfile> profiles,
                std::string field_class, std::vector<std::string> ground_classes);
    void showError(const QString &message);

    void onLimitItemChanged(QTableWidgetItem *item);
    void onQuantityChosen(QComboBox *combo);
    int rowOfCombo(const QComboBox *combo) const;
    QString currentName() const;

    QPointer<ProfilesDocument> m_doc;
    int m_current = 0;
    /// Limit rows added but without a bound yet (quantity names), shown after the limits.
    std::vector<std::string> m_drafts;
    bool m_updating = false;
    std::optional<hm::Landmarks> m_landmarks;

    QLineEdit *m_field_class = nullptr;
    QLineEdit *m_ground_classes = nullptr;
    QComboBox *m_landmark_combo = nullptr;
    QToolButton *m_add_landmark = nullptr;
    QPushButton *m_remove_landmark = nullptr;
    QLineEdit *m_name = nullptr;
    QLabel *m_kind = nullptr;
    QLineEdit *m_classes = nullptr;
    QLineEdit *m_size = nullptr;
    QLineEdit *m_height = nullptr;
    QTableWidget *m_limits = nullptr;
    QPushButton *m_add_limit = nullptr;
    QPushButton *m_remove_limit = nullptr;
    QLabel *m_error = nullptr;
    QLabel *m_counts = nullptr;
    QListWidget *m_rejected = nullptr;
    QWidget *m_form = nullptr;
};

} // namespace hm::widgets
