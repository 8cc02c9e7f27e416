// ProfileEditor over a ProfilesDocument: edits in the form change the document as one undo step
// each, undo restores the exact profiles, a refused edit shows the reader's message and changes
// nothing, save writes what the reader reads back, and the candidate counts of a frame.

#include "hm/core/field_model.h"
#include "hm/core/landmark_profiles.h"
#include "hm/core/landmarks.h"
#include "hm/widgets/profile_editor.h"
#include "hm/widgets/profiles_document.h"

#include <QComboBox>
#include <QDir>
#include <QFileInfo>
#include <QLabel>
#include <QLineEdit>
#include <QListWidget>
#include <QPushButton>
#include <QSignalSpy>
#include <QTableWidget>
#include <QTemporaryDir>
#include <QTest>
#include <QUndoStack>

#include <cctype>
#include <memory>

using hm::widgets::ProfileEditor;
using hm::widgets::ProfilesDocument;

namespace {

QString standardPath()
{
    return QString::fromStdString(hm::resourceDir() + "/landmark-profiles.xml");
}

std::unique_ptr<ProfilesDocument> openStandard()
{
    auto doc = ProfilesDocument::open(standardPath());
    if (!doc)
        qFatal("profiles: %s", doc.message().c_str());
    return std::move(*doc);
}

int profileIndex(const ProfilesDocument &doc, const std::string &name)
{
    const auto &profiles = doc.profiles().profiles();
    for (std::size_t i = 0; i < profiles.size(); ++i)
        if (profiles[i].name == name)
            return static_cast<int>(i);
    return -1;
}

int limitRow(QTableWidget *table, const QString &quantity)
{
    for (int row = 0; row < table->rowCount(); ++row)
        if (table->item(row, ProfileEditor::QuantityColumn)->text() == quantity)
            return row;
    return -1;
}

const hm::LandmarkLimit *limitOf(const ProfilesDocument &doc, const std::string &profile,
                                 const std::string &quantity)
{
    const int i = profileIndex(doc, profile);
    return i < 0 ? nullptr : doc.profiles().profiles()[static_cast<std::size_t>(i)].limit(quantity);
}

/// The message without its "SOURCE:LINE: " prefix.
std::string withoutLocation(const std::string &message, const std::string &source)
{
    std::size_t i = source.size() + 1;
    while (i < message.size() && std::isdigit(static_cast<unsigned char>(message[i])))
        ++i;
    return message.substr(i + 2);
}

hm::LandmarkCandidate candidate(const std::string &profile, hm::LandmarkKind kind,
                                const std::string &failed_quantity = {})
{
    hm::LandmarkCandidate c;
    c.profile = profile;
    c.kind = kind;
    c.accepted = failed_quantity.empty();
    if (c.accepted) {
        c.reason = "accepted";
    } else {
        hm::LandmarkCheck check;
        check.quantity = failed_quantity;
        check.measured = 0.25;
        check.min = 1.5;
        c.failed.push_back(check);
        c.reason = check.describe();
    }
    c.pixel = Eigen::Vector2d(100, 200);
    return c;
}

} // namespace

class TestProfileEditor : public QObject
{
    Q_OBJECT

private:
    std::unique_ptr<ProfilesDocument> m_doc;
    std::unique_ptr<ProfileEditor> m_editor;
    QTableWidget *m_table = nullptr;
    QLabel *m_error = nullptr;

    void showLandmark(const std::string &name)
    {
        const int index = profileIndex(*m_doc, name);
        QVERIFY(index >= 0);
        auto *combo = m_editor->findChild<QComboBox *>(QStringLiteral("landmarkCombo"));
        QVERIFY(combo);
        combo->setCurrentIndex(index); // as a user chooses it
        QCOMPARE(m_editor->currentLandmark(), index);
        QCOMPARE(m_editor->findChild<QLineEdit *>(QStringLiteral("nameEdit"))->text(),
                 QString::fromStdString(name));
    }

    void typeInto(const char *object_name, const QString &text)
    {
        auto *edit = m_editor->findChild<QLineEdit *>(QLatin1String(object_name));
        QVERIFY(edit);
        edit->selectAll();
        QTest::keyClick(edit, Qt::Key_Backspace);
        QTest::keyClicks(edit, text);
        QTest::keyClick(edit, Qt::Key_Return);
    }

private slots:
    void init()
    {
        m_doc = openStandard();
        m_editor = std::make_unique<ProfileEditor>();
        m_editor->setDocument(m_doc.get());
        m_editor->resize(500, 800);
        m_editor->show();
        m_table = m_editor->findChild<QTableWidget *>(QStringLiteral("limitsTable"));
        m_error = m_editor->findChild<QLabel *>(QStringLiteral("profileErrorLabel"));
        QVERIFY(m_table);
        QVERIFY(m_error);
        QVERIFY(m_editor->findChild<QLabel *>(QStringLiteral("candidateCounts")));
    }

    void cleanup()
    {
        m_editor.reset();
        m_doc.reset();
    }

    void editingAMinChangesTheDocumentAndUndoRestoresIt()
    {
        const std::string original = m_doc->profiles().toXml();
        showLandmark("goal-post");
        const int row = limitRow(m_table, QStringLiteral("aspect"));
        QVERIFY(row >= 0);
        QCOMPARE(m_table->item(row, ProfileEditor::MinColumn)->text(), QStringLiteral("1.5"));
        QVERIFY(!m_table->item(row, ProfileEditor::QuantityColumn)->toolTip().isEmpty());

        QSignalSpy changed(m_doc.get(), &ProfilesDocument::profilesChanged);
        QSignalSpy modified(m_doc.get(), &ProfilesDocument::modifiedChanged);
        m_table->item(row, ProfileEditor::MinColumn)->setText(QStringLiteral("2.25"));

        QCOMPARE(changed.count(), 1);
        QCOMPARE(modified.count(), 1);
        QVERIFY(m_doc->isModified());
        QCOMPARE(m_doc->undoStack()->count(), 1);
        const hm::LandmarkLimit *aspect = limitOf(*m_doc, "goal-post", "aspect");
        QVERIFY(aspect && aspect->min);
        QCOMPARE(*aspect->min, 2.25);
        QVERIFY(!aspect->max);
        QVERIFY(m_error->text().isEmpty());
        QVERIFY(m_doc->profiles().toXml() != original);

        m_doc->undoStack()->undo();
        QCOMPARE(m_doc->profiles().toXml(), original);
        QVERIFY(!m_doc->isModified());
        QCOMPARE(m_table->item(row, ProfileEditor::MinColumn)->text(), QStringLiteral("1.5"));
        m_doc->undoStack()->redo();
        QCOMPARE(m_table->item(row, ProfileEditor::MinColumn)->text(), QStringLiteral("2.25"));

        // Clearing the min leaves the limit with neither bound: the reader refuses that.
        m_table->item(row, ProfileEditor::MinColumn)->setText(QString());
        QVERIFY(m_error->text().contains(QStringLiteral("<limit> needs min, max or both")));
        QCOMPARE(m_table->item(row, ProfileEditor::MinColumn)->text(), QStringLiteral("2.25"));
        QCOMPARE(m_doc->undoStack()->count(), 1);
    }

    void anInvalidEditShowsTheReadersMessageAndChangesNothing()
    {
        const std::string original = m_doc->profiles().toXml();
        showLandmark("goal-post");
        const int row = limitRow(m_table, QStringLiteral("size_ratio"));
        QVERIFY(row >= 0);
        QCOMPARE(m_table->item(row, ProfileEditor::MaxColumn)->text(), QStringLiteral("3"));

        // What the reader says of a file with that bound.
        std::string file = original;
        const std::string bound = "quantity=\"size_ratio\" min=\"0.3\" max=\"3\"";
        QVERIFY(file.find(bound) != std::string::npos);
        file.replace(file.find(bound), bound.size(), "quantity=\"size_ratio\" min=\"100\" max=\"3\"");
        auto read = hm::LandmarkProfiles::parse(file, "p.xml");
        QVERIFY(!read);
        const QString reader = QString::fromStdString(withoutLocation(read.message(), "p.xml"));
        QCOMPARE(reader, QStringLiteral("<limit> min 100 is above max 3"));

        QSignalSpy changed(m_doc.get(), &ProfilesDocument::profilesChanged);
        m_table->item(row, ProfileEditor::MinColumn)->setText(QStringLiteral("100"));

        QVERIFY2(m_error->text().contains(reader), qPrintable(m_error->text()));
        QVERIFY(m_error->text().contains(QStringLiteral("[landmark 'goal-post', limit 'size_ratio']")));
        QVERIFY(m_error->isVisibleTo(m_editor.get()));
        QCOMPARE(m_editor->errorText(), m_error->text());
        QCOMPARE(changed.count(), 0);
        QCOMPARE(m_doc->profiles().toXml(), original);
        QVERIFY(!m_doc->isModified());
        QCOMPARE(m_doc->undoStack()->count(), 0);
        // The form is back at the document's value.
        QCOMPARE(m_table->item(row, ProfileEditor::MinColumn)->text(), QStringLiteral("0.3"));

        // A number the form cannot hold is refused in the reader's words too.
        m_table->item(row, ProfileEditor::MaxColumn)->setText(QStringLiteral("3,5"));
        QVERIFY2(m_error->text().contains(QStringLiteral("attribute 'max' is not a finite number: '3,5'")),
                 qPrintable(m_error->text()));
        QCOMPARE(m_table->item(row, ProfileEditor::MaxColumn)->text(), QStringLiteral("3"));

        // The next accepted edit clears the message.
        m_table->item(row, ProfileEditor::MaxColumn)->setText(QStringLiteral("3.5"));
        QVERIFY(m_error->text().isEmpty());
        QVERIFY(!m_error->isVisibleTo(m_editor.get()));
        QCOMPARE(*limitOf(*m_doc, "goal-post", "size_ratio")->max, 3.5);
    }

    void theDocumentRefusesInvalidEditsDirectly()
    {
        const std::string original = m_doc->profiles().toXml();
        auto profiles = m_doc->profiles().profiles();
        profiles.push_back(profiles.front()); // a second "field-border"
        const hm::Status s = m_doc->applyEdit(QStringLiteral("twin"), profiles);
        QVERIFY(!s);
        QVERIFY2(s.message().find("<landmark name='field-border'> is defined twice") != std::string::npos,
                 s.message().c_str());
        QCOMPARE(m_doc->profiles().toXml(), original);
        QCOMPARE(m_doc->undoStack()->count(), 0);
        // The same values are no edit.
        QVERIFY(m_doc->applyEdit(QStringLiteral("same"), m_doc->profiles().profiles()));
        QCOMPARE(m_doc->undoStack()->count(), 0);
    }

    void formFieldsLimitsAndLandmarks()
    {
        showLandmark("ball");
        QCOMPARE(m_editor->findChild<QLabel *>(QStringLiteral("kindLabel"))->text(), QStringLiteral("ball"));
        QCOMPARE(m_editor->findChild<QLineEdit *>(QStringLiteral("classesEdit"))->text(),
                 QStringLiteral("line black"));

        typeInto("classesEdit", QStringLiteral("ball  black"));
        const int ball = profileIndex(*m_doc, "ball");
        QCOMPARE(m_doc->profiles().profiles()[ball].classes, (std::vector<std::string>{"ball", "black"}));

        // Without size_mm the size_ratio limit is refused, with the reader's message.
        typeInto("sizeEdit", QString());
        QVERIFY2(m_error->text().contains(
                     QStringLiteral("bounds size_ratio but <landmark name='ball'> has no size_mm")),
                 qPrintable(m_error->text()));
        QCOMPARE(m_doc->profiles().profiles()[ball].size_mm, 100.0);
        QCOMPARE(m_editor->findChild<QLineEdit *>(QStringLiteral("sizeEdit"))->text(), QStringLiteral("100"));

        // Renaming to a name in use is refused; a new name is taken.
        typeInto("nameEdit", QStringLiteral("goal-post"));
        QVERIFY(m_error->text().contains(QStringLiteral("<landmark name='goal-post'> is defined twice")));
        typeInto("nameEdit", QStringLiteral("black-white-ball"));
        QCOMPARE(m_doc->profiles().profiles()[ball].name, std::string("black-white-ball"));
        QVERIFY(m_error->text().isEmpty());

        // A new limit row is a limit once it has a bound.
        const int count = m_doc->undoStack()->count();
        const std::size_t limits = m_doc->profiles().profiles()[ball].limits.size();
        QTest::mouseClick(m_editor->findChild<QPushButton *>(QStringLiteral("addLimitButton")), Qt::LeftButton);
        QCOMPARE(m_table->rowCount(), static_cast<int>(limits) + 1);
        QCOMPARE(m_doc->undoStack()->count(), count);
        const int row = m_table->rowCount() - 1;
        const QString quantity = m_table->item(row, ProfileEditor::QuantityColumn)->text();
        QCOMPARE(quantity, QStringLiteral("width_px")); // the first the ball does not bound
        auto *combo = qobject_cast<QComboBox *>(m_table->cellWidget(row, ProfileEditor::QuantityColumn));
        QVERIFY(combo);
        QCOMPARE(combo->count(), static_cast<int>(hm::landmarkQuantities(hm::LandmarkKind::Ball).size()));
        QVERIFY(!combo->itemData(0, Qt::ToolTipRole).toString().isEmpty());
        combo->setCurrentIndex(combo->findText(QStringLiteral("distance_mm")));
        QCOMPARE(m_doc->undoStack()->count(), count); // still a row without a bound
        m_table->item(row, ProfileEditor::MaxColumn)->setText(QStringLiteral("4000"));
        QCOMPARE(m_doc->undoStack()->count(), count + 1);
        const hm::LandmarkLimit *distance = limitOf(*m_doc, "black-white-ball", "distance_mm");
        QVERIFY(distance && distance->max && !distance->min);
        QCOMPARE(*distance->max, 4000.0);

        // Choosing a quantity another limit bounds is refused.
        combo = qobject_cast<QComboBox *>(m_table->cellWidget(row, ProfileEditor::QuantityColumn));
        combo->setCurrentIndex(combo->findText(QStringLiteral("aspect")));
        QVERIFY(m_error->text().contains(QStringLiteral("bounds quantity 'aspect' a second time")));
        QCOMPARE(combo->currentText(), QStringLiteral("distance_mm"));

        // Remove it again.
        m_table->setCurrentCell(row, ProfileEditor::MinColumn);
        QTest::mouseClick(m_editor->findChild<QPushButton *>(QStringLiteral("removeLimitButton")), Qt::LeftButton);
        QVERIFY(!limitOf(*m_doc, "black-white-ball", "distance_mm"));
        QCOMPARE(m_table->rowCount(), static_cast<int>(limits));

        // Add and remove a landmark.
        const std::size_t landmarks = m_doc->profiles().profiles().size();
        m_editor->addLandmark(hm::LandmarkKind::GoalPost);
        QCOMPARE(m_doc->profiles().profiles().size(), landmarks + 1);
        QCOMPARE(m_doc->profiles().profiles().back().name, std::string("goal-post-2"));
        QCOMPARE(m_doc->profiles().profiles().back().classes, std::vector<std::string>{"goal"});
        QCOMPARE(m_editor->currentLandmark(), static_cast<int>(landmarks));
        QCOMPARE(m_table->rowCount(), 0);
        m_editor->removeCurrentLandmark();
        QCOMPARE(m_doc->profiles().profiles().size(), landmarks);

        // The field and ground classes.
        typeInto("groundClassesEdit", QStringLiteral("field line goal"));
        QCOMPARE(m_doc->profiles().groundClasses(), (std::vector<std::string>{"field", "line", "goal"}));
        typeInto("fieldClassEdit", QString());
        QVERIFY(m_error->text().contains(QStringLiteral("has an empty attribute 'field_class'")));
        QCOMPARE(m_doc->profiles().fieldClass(), std::string("field"));

        // Undo walks every accepted edit back to the file.
        while (m_doc->undoStack()->canUndo())
            m_doc->undoStack()->undo();
        auto file = hm::LandmarkProfiles::load(standardPath().toStdString());
        QVERIFY(file);
        QCOMPARE(m_doc->profiles().toXml(), file->toXml());
        QVERIFY(!m_doc->isModified());
    }

    void saveWritesWhatTheReaderReadsBack()
    {
        QTemporaryDir dir;
        QVERIFY(dir.isValid());
        showLandmark("l-corner");
        const int row = limitRow(m_table, QStringLiteral("arm_bend_px"));
        QVERIFY(row >= 0);
        m_table->item(row, ProfileEditor::MaxColumn)->setText(QStringLiteral("0.30000000000000004"));
        QVERIFY(m_doc->isModified());

        const QString copy = dir.filePath(QStringLiteral("recovery.xml"));
        QVERIFY(m_doc->saveCopy(copy));
        QVERIFY(m_doc->isModified());
        QCOMPARE(m_doc->filePath(), standardPath());

        const QString path = dir.filePath(QStringLiteral("edited.xml"));
        QSignalSpy path_changed(m_doc.get(), &ProfilesDocument::filePathChanged);
        QVERIFY(m_doc->save(path));
        QVERIFY(!m_doc->isModified());
        QCOMPARE(path_changed.count(), 1);
        QCOMPARE(m_doc->filePath(), path);
        QCOMPARE(m_doc->displayName(), QStringLiteral("edited.xml"));
        QCOMPARE(m_doc->profiles().source(), path.toStdString()); // messages name the saved file
        // Nothing left beside them (the atomic write's temporary file is renamed or removed).
        QCOMPARE(QDir(dir.path()).entryList(QDir::Files),
                 (QStringList{QStringLiteral("edited.xml"), QStringLiteral("recovery.xml")}));

        for (const QString &file : {path, copy}) {
            auto back = hm::LandmarkProfiles::load(file.toStdString());
            QVERIFY2(back, back ? "" : back.message().c_str());
            QCOMPARE(back->toXml(), m_doc->profiles().toXml());
            QCOMPARE(*back->profiles()[profileIndex(*m_doc, "l-corner")].limit("arm_bend_px")->max,
                     0.1 + 0.2);
        }
        auto reopened = ProfilesDocument::open(path);
        QVERIFY(reopened);
        QCOMPARE((*reopened)->profiles().toXml(), m_doc->profiles().toXml());

        // A file the reader refuses does not open; the error is the reader's.
        auto missing = ProfilesDocument::open(dir.filePath(QStringLiteral("none.xml")));
        QVERIFY(!missing);
        QVERIFY(missing.message().find("cannot open the landmark profiles") != std::string::npos);
    }

    void showLandmarksCountsPerProfile()
    {
        auto *counts = m_editor->findChild<QLabel *>(QStringLiteral("candidateCounts"));
        auto *rejected = m_editor->findChild<QListWidget *>(QStringLiteral("rejectedCandidates"));
        QVERIFY(rejected);

        hm::Landmarks landmarks;
        using K = hm::LandmarkKind;
        for (int i = 0; i < 2; ++i)
            landmarks.candidates.push_back(candidate("goal-post", K::GoalPost));
        landmarks.candidates.push_back(candidate("goal-post", K::GoalPost, "size_ratio"));
        for (int i = 0; i < 3; ++i)
            landmarks.candidates.push_back(candidate("goal-post", K::GoalPost, "aspect"));
        landmarks.candidates.push_back(candidate("goal-post", K::GoalPost, "size_ratio"));
        landmarks.candidates.push_back(candidate("ball", K::Ball, "fill_ratio"));
        landmarks.candidates.push_back(candidate("field-border", K::FieldBorder));
        m_editor->showLandmarks(landmarks);

        const QStringList lines = counts->text().split(QLatin1Char('\n'));
        QVERIFY2(lines.contains(QStringLiteral("goal-post: 2 accepted, 5 rejected (aspect 3, size_ratio 2)")),
                 qPrintable(counts->text()));
        QVERIFY(lines.contains(QStringLiteral("ball: 0 accepted, 1 rejected (fill_ratio 1)")));
        QVERIFY(lines.contains(QStringLiteral("field-border: 1 accepted, 0 rejected")));
        QVERIFY(lines.contains(QStringLiteral("l-corner: 0 accepted, 0 rejected")));
        QCOMPARE(lines.size(), 4);

        QCOMPARE(rejected->count(), 6);
        const std::string reason = landmarks.candidates[2].reason;
        QVERIFY(rejected->item(0)->text().startsWith(QStringLiteral("goal-post")));
        QVERIFY2(rejected->item(0)->text().contains(QString::fromStdString(reason)),
                 qPrintable(rejected->item(0)->text()));
        QVERIFY(rejected->item(5)->text().startsWith(QStringLiteral("ball")));

        // Another frame replaces the counts.
        m_editor->showLandmarks(hm::Landmarks{});
        QVERIFY(counts->text().contains(QStringLiteral("goal-post: 0 accepted, 0 rejected")));
        QCOMPARE(rejected->count(), 0);
    }

    void theDocumentCanBeReplacedOrRemoved()
    {
        showLandmark("l-corner");
        auto white = ProfilesDocument::open(
            QString::fromStdString(hm::resourceDir() + "/landmark-profiles-white-goals.xml"));
        QVERIFY(white);
        m_editor->setDocument(white->get());
        QCOMPARE(m_editor->document(), white->get());
        QCOMPARE(m_editor->currentLandmark(), 0);
        showLandmark("goal-post");
        QCOMPARE(m_editor->findChild<QLineEdit *>(QStringLiteral("classesEdit"))->text(), QStringLiteral("line"));
        // Edits go to the new document only.
        const std::string before = m_doc->profiles().toXml();
        const int row = limitRow(m_table, QStringLiteral("aspect"));
        m_table->item(row, ProfileEditor::MinColumn)->setText(QStringLiteral("2"));
        QCOMPARE(m_doc->profiles().toXml(), before);
        QCOMPARE(*limitOf(**white, "goal-post", "aspect")->min, 2.0);

        m_editor->setDocument(nullptr);
        QCOMPARE(m_editor->currentLandmark(), -1);
        QCOMPARE(m_table->rowCount(), 0);
        QVERIFY(!m_table->isEnabled());

        // A document deleted while shown leaves an empty form, not a dangling pointer.
        m_editor->setDocument(white->get());
        white->reset();
        QCOMPARE(m_editor->document(), nullptr);
        QCOMPARE(m_table->rowCount(), 0);
    }
};

QTEST_MAIN(TestProfileEditor)
#include "test_profile_editor.moc"
