#include "hm/widgets/profile_editor.h"

#include "hm/widgets/profiles_document.h"

#include <QComboBox>
#include <QFormLayout>
#include <QGroupBox>
#include <QHBoxLayout>
#include <QHeaderView>
#include <QLabel>
#include <QLineEdit>
#include <QListWidget>
#include <QMenu>
#include <QPushButton>
#include <QRegularExpression>
#include <QSignalBlocker>
#include <QTableWidget>
#include <QToolButton>
#include <QVBoxLayout>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <map>
#include <set>
#include <sstream>

namespace hm::widgets {

namespace {

const hm::LandmarkKind kKinds[] = {hm::LandmarkKind::GoalPost, hm::LandmarkKind::Ball,
                                   hm::LandmarkKind::FieldBorder, hm::LandmarkKind::LCorner};

QString qs(const std::string &text)
{
    return QString::fromStdString(text);
}

/// Shortest text that reads back to the same double (what the file holds), locale-independent.
QString formatNumber(double value)
{
    char buffer[64];
    const auto result = std::to_chars(buffer, buffer + sizeof buffer, value);
    return QString::fromLatin1(buffer, static_cast<int>(result.ptr - buffer));
}

/// Empty text is an open bound (or an unknown size); otherwise the whole text must be a number,
/// read as the file reader reads it. The error is in the reader's words.
hm::Result<std::optional<double>> parseNumber(const QString &text, const char *attribute)
{
    const std::string s = text.trimmed().toStdString();
    if (s.empty())
        return std::optional<double>();
    double value = 0.0;
    const auto result = std::from_chars(s.data(), s.data() + s.size(), value);
    if (result.ec != std::errc() || result.ptr != s.data() + s.size() || !std::isfinite(value))
        return hm::makeError(std::string("attribute '") + attribute + "' is not a finite number: '" +
                             s + "'");
    return std::optional<double>(value);
}

std::vector<std::string> splitWords(const QString &text)
{
    std::vector<std::string> out;
    for (const QString &word : text.split(QRegularExpression(QStringLiteral("\\s+")), Qt::SkipEmptyParts))
        out.push_back(word.toStdString());
    return out;
}

QString joinWords(const std::vector<std::string> &words)
{
    QStringList list;
    for (const std::string &w : words)
        list << qs(w);
    return list.join(QLatin1Char(' '));
}

/// "px: width of the post across its principal axis (needs the camera view)".
QString quantityToolTip(const hm::LandmarkQuantity &q)
{
    const QString unit = *q.unit ? QString::fromLatin1(q.unit) : ProfileEditor::tr("ratio or count");
    QString tip = QStringLiteral("%1 [%2]: %3").arg(QLatin1String(q.name), unit, QString::fromUtf8(q.meaning));
    if (q.needs_view)
        tip += ProfileEditor::tr(" (needs the camera view: skipped in frames without head angles)");
    return tip;
}

QString kindTitle(hm::LandmarkKind kind)
{
    switch (kind) {
    case hm::LandmarkKind::GoalPost:
        return ProfileEditor::tr("Goal post");
    case hm::LandmarkKind::Ball:
        return ProfileEditor::tr("Ball");
    case hm::LandmarkKind::FieldBorder:
        return ProfileEditor::tr("Field border");
    case hm::LandmarkKind::LCorner:
        break;
    }
    return ProfileEditor::tr("L-corner");
}

} // namespace

ProfileEditor::ProfileEditor(QWidget *parent) : QWidget(parent)
{
    buildUi();
    refresh();
    showCandidateCounts();
}

ProfileEditor::~ProfileEditor() = default;

void ProfileEditor::buildUi()
{
    auto *layout = new QVBoxLayout(this);

    m_form = new QWidget(this);
    auto *form_layout = new QVBoxLayout(m_form);
    form_layout->setContentsMargins(0, 0, 0, 0);

    auto *classes_form = new QFormLayout;
    m_field_class = new QLineEdit(m_form);
    m_field_class->setObjectName(QStringLiteral("fieldClassEdit"));
    m_field_class->setToolTip(tr("The colour class of the carpet (field_around quantities)"));
    m_ground_classes = new QLineEdit(m_form);
    m_ground_classes->setObjectName(QStringLiteral("groundClassesEdit"));
    m_ground_classes->setToolTip(
        tr("What the ground is made of, space-separated (ground_below); empty: the field class"));
    classes_form->addRow(tr("Field class:"), m_field_class);
    classes_form->addRow(tr("Ground classes:"), m_ground_classes);
    form_layout->addLayout(classes_form);

    auto *chooser = new QHBoxLayout;
    m_landmark_combo = new QComboBox(m_form);
    m_landmark_combo->setObjectName(QStringLiteral("landmarkCombo"));
    m_add_landmark = new QToolButton(m_form);
    m_add_landmark->setObjectName(QStringLiteral("addLandmarkButton"));
    m_add_landmark->setText(tr("Add"));
    m_add_landmark->setToolTip(tr("Add a landmark of a kind"));
    m_add_landmark->setPopupMode(QToolButton::InstantPopup);
    auto *kinds = new QMenu(m_add_landmark);
    for (hm::LandmarkKind kind : kKinds) {
        QAction *action = kinds->addAction(kindTitle(kind));
        action->setData(qs(hm::toString(kind)));
        connect(action, &QAction::triggered, this, [this, kind] { addLandmark(kind); });
    }
    m_add_landmark->setMenu(kinds);
    m_remove_landmark = new QPushButton(tr("Remove"), m_form);
    m_remove_landmark->setObjectName(QStringLiteral("removeLandmarkButton"));
    m_remove_landmark->setToolTip(tr("Remove the landmark shown"));
    chooser->addWidget(new QLabel(tr("Landmark:"), m_form));
    chooser->addWidget(m_landmark_combo, 1);
    chooser->addWidget(m_add_landmark);
    chooser->addWidget(m_remove_landmark);
    form_layout->addLayout(chooser);

    auto *landmark_form = new QFormLayout;
    m_name = new QLineEdit(m_form);
    m_name->setObjectName(QStringLiteral("nameEdit"));
    m_kind = new QLabel(m_form);
    m_kind->setObjectName(QStringLiteral("kindLabel"));
    m_classes = new QLineEdit(m_form);
    m_classes->setObjectName(QStringLiteral("classesEdit"));
    m_classes->setToolTip(tr("Colour classes of the landmark's pixels, space-separated (one blob of any of them)"));
    m_size = new QLineEdit(m_form);
    m_size->setObjectName(QStringLiteral("sizeEdit"));
    m_size->setPlaceholderText(tr("unknown"));
    m_size->setToolTip(tr("Physical width (post or ball diameter) in mm, for size_ratio; empty: unknown"));
    m_height = new QLineEdit(m_form);
    m_height->setObjectName(QStringLiteral("heightEdit"));
    m_height->setPlaceholderText(tr("unknown"));
    m_height->setToolTip(tr("Physical height (a goal post up to the crossbar) in mm, for aspect_share; empty: unknown"));
    landmark_form->addRow(tr("Name:"), m_name);
    landmark_form->addRow(tr("Kind:"), m_kind);
    landmark_form->addRow(tr("Classes:"), m_classes);
    landmark_form->addRow(tr("Size (mm):"), m_size);
    landmark_form->addRow(tr("Height (mm):"), m_height);
    form_layout->addLayout(landmark_form);

    m_limits = new QTableWidget(0, 3, m_form);
    m_limits->setObjectName(QStringLiteral("limitsTable"));
    m_limits->setHorizontalHeaderLabels({tr("Quantity"), tr("Min"), tr("Max")});
    m_limits->horizontalHeader()->setSectionResizeMode(QuantityColumn, QHeaderView::Stretch);
    m_limits->verticalHeader()->setVisible(false);
    m_limits->setSelectionBehavior(QAbstractItemView::SelectRows);
    m_limits->setSelectionMode(QAbstractItemView::SingleSelection);
    m_limits->setToolTip(tr("An empty min or max is an open bound"));
    m_limits->setMinimumHeight(6 * m_limits->verticalHeader()->defaultSectionSize());
    form_layout->addWidget(m_limits, 1);

    auto *limit_buttons = new QHBoxLayout;
    m_add_limit = new QPushButton(tr("Add limit"), m_form);
    m_add_limit->setObjectName(QStringLiteral("addLimitButton"));
    m_remove_limit = new QPushButton(tr("Remove limit"), m_form);
    m_remove_limit->setObjectName(QStringLiteral("removeLimitButton"));
    limit_buttons->addWidget(m_add_limit);
    limit_buttons->addWidget(m_remove_limit);
    limit_buttons->addStretch(1);
    form_layout->addLayout(limit_buttons);
    layout->addWidget(m_form, 3); // the limits get most of the height

    m_error = new QLabel(this);
    m_error->setObjectName(QStringLiteral("profileErrorLabel"));
    m_error->setWordWrap(true);
    m_error->setTextInteractionFlags(Qt::TextSelectableByMouse);
    m_error->setTextFormat(Qt::PlainText); // the reader's messages hold <element> names
    QPalette palette = m_error->palette();
    palette.setColor(QPalette::WindowText, QColor(0xc0, 0x00, 0x00));
    m_error->setPalette(palette);
    m_error->setVisible(false);
    layout->addWidget(m_error);

    auto *view = new QGroupBox(tr("Candidates in view"), this);
    auto *view_layout = new QVBoxLayout(view);
    m_counts = new QLabel(view);
    m_counts->setObjectName(QStringLiteral("candidateCounts"));
    m_counts->setWordWrap(true);
    m_counts->setTextFormat(Qt::PlainText);
    m_counts->setTextInteractionFlags(Qt::TextSelectableByMouse);
    m_rejected = new QListWidget(view);
    m_rejected->setObjectName(QStringLiteral("rejectedCandidates"));
    m_rejected->setMinimumHeight(3 * m_rejected->fontMetrics().height());
    view_layout->addWidget(m_counts);
    view_layout->addWidget(m_rejected, 1);
    layout->addWidget(view, 1);

    connect(m_landmark_combo, qOverload<int>(&QComboBox::currentIndexChanged), this,
            [this](int index) {
                if (!m_updating && index >= 0)
                    setCurrentLandmark(index);
            });
    connect(m_remove_landmark, &QPushButton::clicked, this, [this] { removeCurrentLandmark(); });
    connect(m_add_limit, &QPushButton::clicked, this, [this] { addLimitRow(); });
    connect(m_remove_limit, &QPushButton::clicked, this, [this] { removeCurrentLimit(); });
    connect(m_limits, &QTableWidget::itemChanged, this, &ProfileEditor::onLimitItemChanged);

    // A line edit commits when editing finishes (Return or focus lost), only if the user typed:
    // Qt emits editingFinished for both, and a second, unchanged commit must not clear the error.
    auto on_finished = [this](QLineEdit *edit, auto make_text) {
        connect(edit, &QLineEdit::editingFinished, this, [this, edit, make_text] {
            if (m_updating || !m_doc || !edit->isModified())
                return;
            edit->setModified(false);
            if (edit == m_field_class || edit == m_ground_classes) {
                const auto &all = m_doc->profiles();
                commit(make_text(), all.profiles(), m_field_class->text().trimmed().toStdString(),
                       splitWords(m_ground_classes->text()));
                refresh(); // refused: back to the document's values
            } else {
                commitForm(make_text());
            }
        });
    };
    on_finished(m_field_class, [] { return tr("Change the field class"); });
    on_finished(m_ground_classes, [] { return tr("Change the ground classes"); });
    on_finished(m_name, [this] { return tr("Rename landmark %1").arg(currentName()); });
    on_finished(m_classes, [this] { return tr("Change the classes of %1").arg(currentName()); });
    on_finished(m_size, [this] { return tr("Change size_mm of %1").arg(currentName()); });
    on_finished(m_height, [this] { return tr("Change height_mm of %1").arg(currentName()); });
}

void ProfileEditor::setDocument(ProfilesDocument *doc)
{
    if (doc == m_doc)
        return;
    if (m_doc)
        disconnect(m_doc, nullptr, this, nullptr);
    m_doc = doc;
    m_current = 0;
    m_drafts.clear();
    m_error->clear();
    m_error->setVisible(false);
    if (m_doc) {
        connect(m_doc, &ProfilesDocument::profilesChanged, this, [this] {
            // Any change (an edit, undo, redo) makes the last refusal history.
            m_error->clear();
            m_error->setVisible(false);
            refresh();
        });
        connect(m_doc, &QObject::destroyed, this, [this] {
            m_doc = nullptr;
            m_drafts.clear();
            refresh();
        });
    }
    refresh();
}

void ProfileEditor::setCurrentLandmark(int index)
{
    if (!m_doc || index < 0 || index >= static_cast<int>(m_doc->profiles().profiles().size()))
        return;
    if (index != m_current)
        m_drafts.clear(); // rows without a bound belong to the landmark they were added to
    m_current = index;
    refresh();
}

QString ProfileEditor::errorText() const
{
    return m_error->text();
}

QString ProfileEditor::currentName() const
{
    if (!m_doc)
        return {};
    return qs(m_doc->profiles().profiles()[static_cast<std::size_t>(m_current)].name);
}

// ---- form from the document ---------------------------------------------------------------------

void ProfileEditor::refresh()
{
    const bool was_updating = m_updating;
    m_updating = true;
    const QSignalBlocker block_table(m_limits);
    const QSignalBlocker block_combo(m_landmark_combo);

    m_form->setEnabled(m_doc != nullptr);
    if (!m_doc) {
        for (QLineEdit *e : {m_field_class, m_ground_classes, m_name, m_classes, m_size, m_height})
            e->clear();
        m_kind->clear();
        m_landmark_combo->clear();
        m_limits->setRowCount(0);
        m_updating = was_updating;
        showCandidateCounts();
        return;
    }

    const hm::LandmarkProfiles &all = m_doc->profiles();
    const auto &profiles = all.profiles();
    m_current = std::clamp(m_current, 0, static_cast<int>(profiles.size()) - 1);

    m_field_class->setText(qs(all.fieldClass()));
    m_ground_classes->setText(joinWords(all.groundClasses()));

    m_landmark_combo->clear();
    for (const hm::LandmarkProfile &p : profiles)
        m_landmark_combo->addItem(QStringLiteral("%1 (%2)").arg(qs(p.name), qs(hm::toString(p.kind))));
    m_landmark_combo->setCurrentIndex(m_current);
    m_remove_landmark->setEnabled(profiles.size() > 1);

    const hm::LandmarkProfile &p = profiles[static_cast<std::size_t>(m_current)];
    m_name->setText(qs(p.name));
    m_kind->setText(qs(hm::toString(p.kind)));
    m_classes->setText(joinWords(p.classes));
    m_size->setText(p.size_mm != 0.0 ? formatNumber(p.size_mm) : QString());
    m_height->setText(p.height_mm != 0.0 ? formatNumber(p.height_mm) : QString());

    // Drafts whose quantity the landmark bounds by now are done.
    m_drafts.erase(std::remove_if(m_drafts.begin(), m_drafts.end(),
                                  [&p](const std::string &q) { return p.limit(q) != nullptr; }),
                   m_drafts.end());
    // Rows are updated in place (never recreated while the table is emitting itemChanged).
    const int rows = static_cast<int>(p.limits.size() + m_drafts.size());
    m_limits->setRowCount(rows);
    for (std::size_t i = 0; i < p.limits.size(); ++i)
        fillLimitRow(static_cast<int>(i), p.kind, p.limits[i].quantity, p.limits[i].min, p.limits[i].max);
    for (std::size_t i = 0; i < m_drafts.size(); ++i)
        fillLimitRow(static_cast<int>(p.limits.size() + i), p.kind, m_drafts[i], std::nullopt, std::nullopt);

    std::set<std::string> bounded;
    for (int row = 0; row < rows; ++row)
        bounded.insert(m_limits->item(row, QuantityColumn)->text().toStdString());
    m_add_limit->setEnabled(bounded.size() < hm::landmarkQuantities(p.kind).size());
    m_remove_limit->setEnabled(rows > 0);

    m_updating = was_updating;
    showCandidateCounts();
}

void ProfileEditor::fillLimitRow(int row, hm::LandmarkKind kind, const std::string &quantity,
                                 const std::optional<double> &min, const std::optional<double> &max)
{
    const hm::LandmarkQuantity *q = hm::findLandmarkQuantity(kind, quantity);
    const QString tip = q ? quantityToolTip(*q) : qs(quantity);
    for (int column : {QuantityColumn, MinColumn, MaxColumn}) {
        if (!m_limits->item(row, column))
            m_limits->setItem(row, column, new QTableWidgetItem);
        QTableWidgetItem *item = m_limits->item(row, column);
        if (column == QuantityColumn) {
            // The name under the combo: what tests and copy read.
            item->setFlags(Qt::ItemIsSelectable | Qt::ItemIsEnabled);
            item->setText(qs(quantity));
        } else {
            const std::optional<double> &bound = column == MinColumn ? min : max;
            item->setText(bound ? formatNumber(*bound) : QString());
            item->setFlags(Qt::ItemIsSelectable | Qt::ItemIsEnabled | Qt::ItemIsEditable);
        }
        item->setToolTip(column == QuantityColumn
                             ? tip
                             : tip + tr("\nEmpty: no %1.").arg(column == MinColumn ? tr("minimum") : tr("maximum")));
    }

    auto *combo = qobject_cast<QComboBox *>(m_limits->cellWidget(row, QuantityColumn));
    if (!combo) {
        combo = new QComboBox;
        combo->setFrame(false);
        m_limits->setCellWidget(row, QuantityColumn, combo);
        connect(combo, qOverload<int>(&QComboBox::currentIndexChanged), this,
                [this, combo](int) { onQuantityChosen(combo); });
    }
    const QSignalBlocker block(combo);
    const QString kind_name = qs(hm::toString(kind));
    if (combo->property("kind").toString() != kind_name) {
        combo->clear();
        for (const hm::LandmarkQuantity &each : hm::landmarkQuantities(kind)) {
            combo->addItem(QLatin1String(each.name));
            combo->setItemData(combo->count() - 1, quantityToolTip(each), Qt::ToolTipRole);
        }
        combo->setProperty("kind", kind_name);
    }
    combo->setCurrentIndex(combo->findText(qs(quantity)));
    combo->setToolTip(tip);
}

// ---- edits --------------------------------------------------------------------------------------

hm::Result<hm::LandmarkProfile> ProfileEditor::formProfile(std::vector<std::string> *remaining_drafts) const
{
    hm::LandmarkProfile p = m_doc->profiles().profiles()[static_cast<std::size_t>(m_current)];
    const std::string where = " [landmark '" + p.name + "'";
    p.name = m_name->text().trimmed().toStdString();
    p.classes = splitWords(m_classes->text());
    auto size = parseNumber(m_size->text(), "size_mm");
    if (!size)
        return hm::makeError("<landmark name='" + p.name + "'> " + size.message());
    p.size_mm = size->value_or(0.0);
    auto height = parseNumber(m_height->text(), "height_mm");
    if (!height)
        return hm::makeError("<landmark name='" + p.name + "'> " + height.message());
    p.height_mm = height->value_or(0.0);

    const std::size_t limits = p.limits.size();
    p.limits.clear();
    for (int row = 0; row < m_limits->rowCount(); ++row) {
        hm::LandmarkLimit limit;
        const auto *combo = qobject_cast<const QComboBox *>(m_limits->cellWidget(row, QuantityColumn));
        limit.quantity = (combo ? combo->currentText() : m_limits->item(row, QuantityColumn)->text()).toStdString();
        const QString min_text = m_limits->item(row, MinColumn)->text();
        const QString max_text = m_limits->item(row, MaxColumn)->text();
        const bool draft = static_cast<std::size_t>(row) >= limits;
        if (draft && min_text.trimmed().isEmpty() && max_text.trimmed().isEmpty()) {
            if (remaining_drafts)
                remaining_drafts->push_back(limit.quantity); // no bound yet: not a limit yet
            continue;
        }
        auto min = parseNumber(min_text, "min");
        if (!min)
            return hm::makeError("<limit> " + min.message() + where + ", limit '" + limit.quantity + "']");
        auto max = parseNumber(max_text, "max");
        if (!max)
            return hm::makeError("<limit> " + max.message() + where + ", limit '" + limit.quantity + "']");
        limit.min = *min;
        limit.max = *max;
        p.limits.push_back(limit);
    }
    return p;
}

void ProfileEditor::commitForm(const QString &text)
{
    if (!m_doc)
        return;
    std::vector<std::string> remaining;
    auto edited = formProfile(&remaining);
    if (!edited) {
        showError(qs(edited.message()));
        refresh();
        return;
    }
    std::vector<hm::LandmarkProfile> profiles = m_doc->profiles().profiles();
    profiles[static_cast<std::size_t>(m_current)] = std::move(*edited);
    const std::vector<std::string> drafts = m_drafts;
    m_drafts = remaining; // what the refresh after an accepted edit shows
    const auto &all = m_doc->profiles();
    if (!commit(text, std::move(profiles), all.fieldClass(), all.groundClasses()))
        m_drafts = drafts; // refused: the rows without a bound stay, the typed bound goes
    refresh();
}

bool ProfileEditor::commit(const QString &text, std::vector<hm::LandmarkProfile> profiles,
                           std::string field_class, std::vector<std::string> ground_classes)
{
    m_error->clear();
    m_error->setVisible(false);
    const hm::Status status =
        m_doc->applyEdit(text, std::move(profiles), std::move(field_class), std::move(ground_classes));
    if (!status)
        showError(qs(status.message()));
    return status.ok();
}

void ProfileEditor::showError(const QString &message)
{
    m_error->setText(message);
    m_error->setVisible(true);
}

void ProfileEditor::onLimitItemChanged(QTableWidgetItem *item)
{
    if (m_updating || !m_doc || !item || item->column() == QuantityColumn)
        return;
    const QString quantity = m_limits->item(item->row(), QuantityColumn)->text();
    commitForm(tr("Change %1 %2 of %3")
                   .arg(quantity, item->column() == MinColumn ? tr("min") : tr("max"), currentName()));
}

int ProfileEditor::rowOfCombo(const QComboBox *combo) const
{
    for (int row = 0; row < m_limits->rowCount(); ++row)
        if (m_limits->cellWidget(row, QuantityColumn) == combo)
            return row;
    return -1;
}

void ProfileEditor::onQuantityChosen(QComboBox *combo)
{
    const int row = rowOfCombo(combo);
    if (m_updating || !m_doc || row < 0)
        return;
    const auto &p = m_doc->profiles().profiles()[static_cast<std::size_t>(m_current)];
    const std::size_t limits = p.limits.size();
    if (static_cast<std::size_t>(row) >= limits) {
        const std::size_t draft = static_cast<std::size_t>(row) - limits;
        const bool has_bound = !m_limits->item(row, MinColumn)->text().trimmed().isEmpty() ||
                               !m_limits->item(row, MaxColumn)->text().trimmed().isEmpty();
        if (!has_bound) {
            // Not a limit yet: only the row changes.
            if (draft < m_drafts.size())
                m_drafts[draft] = combo->currentText().toStdString();
            refresh();
            return;
        }
    }
    commitForm(tr("Bound %1 instead of %2 in %3")
                   .arg(combo->currentText(), m_limits->item(row, QuantityColumn)->text(), currentName()));
}

void ProfileEditor::addLimitRow()
{
    if (!m_doc)
        return;
    const auto &p = m_doc->profiles().profiles()[static_cast<std::size_t>(m_current)];
    std::set<std::string> bounded(m_drafts.begin(), m_drafts.end());
    for (const hm::LandmarkLimit &l : p.limits)
        bounded.insert(l.quantity);
    for (const hm::LandmarkQuantity &q : hm::landmarkQuantities(p.kind)) {
        if (bounded.count(q.name))
            continue;
        m_drafts.push_back(q.name);
        refresh();
        const int row = m_limits->rowCount() - 1;
        m_limits->setCurrentCell(row, MinColumn);
        m_limits->scrollToItem(m_limits->item(row, MinColumn));
        return;
    }
}

void ProfileEditor::removeCurrentLimit()
{
    if (!m_doc)
        return;
    const int row = m_limits->currentRow();
    if (row < 0)
        return;
    hm::LandmarkProfile p = m_doc->profiles().profiles()[static_cast<std::size_t>(m_current)];
    if (static_cast<std::size_t>(row) >= p.limits.size()) {
        const std::size_t draft = static_cast<std::size_t>(row) - p.limits.size();
        if (draft < m_drafts.size())
            m_drafts.erase(m_drafts.begin() + static_cast<std::ptrdiff_t>(draft));
        refresh();
        return;
    }
    const QString quantity = qs(p.limits[static_cast<std::size_t>(row)].quantity);
    p.limits.erase(p.limits.begin() + row);
    std::vector<hm::LandmarkProfile> profiles = m_doc->profiles().profiles();
    profiles[static_cast<std::size_t>(m_current)] = std::move(p);
    const QString text = tr("Remove limit %1 from %2").arg(quantity, currentName());
    const auto &all = m_doc->profiles();
    commit(text, std::move(profiles), all.fieldClass(), all.groundClasses());
    refresh();
}

void ProfileEditor::addLandmark(hm::LandmarkKind kind)
{
    if (!m_doc)
        return;
    const hm::LandmarkProfiles &all = m_doc->profiles();
    std::vector<hm::LandmarkProfile> profiles = all.profiles();
    std::set<std::string> names;
    for (const hm::LandmarkProfile &p : profiles)
        names.insert(p.name);
    hm::LandmarkProfile added;
    added.kind = kind;
    added.name = hm::toString(kind);
    for (int n = 2; names.count(added.name); ++n)
        added.name = hm::toString(kind) + "-" + std::to_string(n);
    // Classes: as the kind's first landmark has them, else what such a landmark usually is.
    for (const hm::LandmarkProfile &p : profiles)
        if (p.kind == kind && added.classes.empty())
            added.classes = p.classes;
    if (added.classes.empty())
        added.classes = {kind == hm::LandmarkKind::FieldBorder ? all.fieldClass()
                         : kind == hm::LandmarkKind::GoalPost  ? std::string("goal")
                                                               : std::string("line")};
    profiles.push_back(added);
    const int previous = m_current;
    const std::vector<std::string> drafts = m_drafts;
    m_current = static_cast<int>(profiles.size()) - 1;
    m_drafts.clear();
    if (!commit(tr("Add landmark %1").arg(qs(added.name)), std::move(profiles), all.fieldClass(),
                all.groundClasses())) {
        m_current = previous;
        m_drafts = drafts;
    }
    refresh();
}

void ProfileEditor::removeCurrentLandmark()
{
    if (!m_doc)
        return;
    std::vector<hm::LandmarkProfile> profiles = m_doc->profiles().profiles();
    const QString name = currentName();
    profiles.erase(profiles.begin() + m_current);
    const int previous = m_current;
    const std::vector<std::string> drafts = m_drafts;
    m_current = std::max(0, m_current - 1);
    m_drafts.clear();
    const auto &all = m_doc->profiles();
    if (!commit(tr("Remove landmark %1").arg(name), std::move(profiles), all.fieldClass(),
                all.groundClasses())) {
        m_current = previous;
        m_drafts = drafts;
    }
    refresh();
}

// ---- candidates in view -------------------------------------------------------------------------

void ProfileEditor::showLandmarks(const hm::Landmarks &landmarks)
{
    m_landmarks = landmarks;
    showCandidateCounts();
}

void ProfileEditor::clearLandmarks()
{
    m_landmarks.reset();
    showCandidateCounts();
}

void ProfileEditor::showCandidateCounts()
{
    m_rejected->clear();
    if (!m_landmarks) {
        m_counts->setText(tr("No frame in view"));
        return;
    }
    struct Count {
        int accepted = 0;
        int rejected = 0;
        std::map<std::string, int> by_quantity;
    };
    // The document's profiles first, in their order (a profile without candidates says 0), then
    // any other profile the candidates name (profiles being edited since the frame was analysed).
    std::vector<std::string> order;
    std::map<std::string, Count> counts;
    if (m_doc)
        for (const hm::LandmarkProfile &p : m_doc->profiles().profiles())
            if (counts.emplace(p.name, Count{}).second)
                order.push_back(p.name);
    for (const hm::LandmarkCandidate &c : m_landmarks->candidates) {
        if (counts.emplace(c.profile, Count{}).second)
            order.push_back(c.profile);
        Count &count = counts[c.profile];
        if (c.accepted) {
            ++count.accepted;
            continue;
        }
        ++count.rejected;
        ++count.by_quantity[c.failed.empty() ? std::string("other") : c.failed.front().quantity];
        auto *item = new QListWidgetItem(QStringLiteral("%1 at (%2, %3): %4")
                                             .arg(qs(c.profile))
                                             .arg(c.pixel.x(), 0, 'f', 0)
                                             .arg(c.pixel.y(), 0, 'f', 0)
                                             .arg(qs(c.reason)));
        QStringList details;
        for (const hm::LandmarkCheck &check : c.failed)
            details << qs(check.describe());
        for (const std::string &u : c.unchecked)
            details << tr("unchecked: %1").arg(qs(u));
        item->setToolTip(details.join(QLatin1Char('\n')));
        m_rejected->addItem(item);
    }

    QStringList lines;
    for (const std::string &name : order) {
        const Count &count = counts[name];
        QString line = tr("%1: %2 accepted, %3 rejected").arg(qs(name)).arg(count.accepted).arg(count.rejected);
        if (!count.by_quantity.empty()) {
            // The limits that rejected most first; ties by name, so the text is stable.
            std::vector<std::pair<std::string, int>> by(count.by_quantity.begin(), count.by_quantity.end());
            std::stable_sort(by.begin(), by.end(),
                             [](const auto &a, const auto &b) { return a.second > b.second; });
            QStringList parts;
            for (const auto &[quantity, n] : by)
                parts << QStringLiteral("%1 %2").arg(qs(quantity)).arg(n);
            line += QStringLiteral(" (%1)").arg(parts.join(QStringLiteral(", ")));
        }
        lines << line;
    }
    m_counts->setText(lines.isEmpty() ? tr("No candidates") : lines.join(QLatin1Char('\n')));
}

} // namespace hm::widgets
