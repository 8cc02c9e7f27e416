#include "hm/widgets/calibration_wizard.h"

#include "hm/widgets/field_view.h"
#include "hm/widgets/mat_image.h"

#include "hm/core/config_compare.h"
#include "hm/core/distance_eval.h"
#include "hm/core/intrinsic_plot.h"
#include "hm/core/profile_plot.h"
#include "hm/core/sweep_advice.h"
#include "hm/core/units.h"

#include <QComboBox>
#include <QDateTime>
#include <QDir>
#include <QDoubleSpinBox>
#include <QElapsedTimer>
#include <QEventLoop>
#include <QFile>
#include <QFileDialog>
#include <QFormLayout>
#include <QGridLayout>
#include <QGroupBox>
#include <QHBoxLayout>
#include <QHeaderView>
#include <QLabel>
#include <QLineEdit>
#include <QListWidget>
#include <QMessageBox>
#include <QPlainTextEdit>
#include <QProgressBar>
#include <QPushButton>
#include <QScrollArea>
#include <QSpinBox>
#include <QStandardPaths>
#include <QTabWidget>
#include <QTableWidget>
#include <QThread>
#include <QVBoxLayout>

#include <algorithm>
#include <cmath>

namespace hm::widgets {

namespace {

QString qs(const std::string &s)
{
    return QString::fromStdString(s);
}

QString placementText(const hm::Placement &p)
{
    // Headings in (-180, 180], whole degrees, without a "-0".
    double heading_deg = std::round(hm::radToDeg(std::remainder(p.heading_rad, 2 * M_PI)));
    if (heading_deg == 0.0 || heading_deg == -180.0)
        heading_deg = std::abs(heading_deg);
    return QString("(%1, %2, %3°)").arg(p.x_mm, 0, 'f', 0).arg(p.y_mm, 0, 'f', 0).arg(heading_deg, 0, 'f', 0);
}

/// "X,Y,HEADING; X,Y,HEADING" (mm, mm, degrees) as --radial-placement takes each.
std::optional<std::vector<hm::net::CalibrationRequest::Spot>> parseSpots(const QString &text, QString &error)
{
    std::vector<hm::net::CalibrationRequest::Spot> out;
    for (const QString &part : text.split(';', Qt::SkipEmptyParts)) {
        const QStringList v = part.trimmed().split(',');
        bool ok[3] = {false, false, false};
        if (v.size() == 3) {
            const double x = v[0].toDouble(&ok[0]), y = v[1].toDouble(&ok[1]), h = v[2].toDouble(&ok[2]);
            if (ok[0] && ok[1] && ok[2]) {
                out.push_back({part.trimmed().toStdString(), hm::Placement{x, y, hm::degToRad(h)}});
                continue;
            }
        }
        error = QObject::tr("radial sweep spot '%1' is not X_MM,Y_MM,HEADING_DEG").arg(part.trimmed());
        return std::nullopt;
    }
    if (out.size() > 4) {
        error = QObject::tr("at most four radial sweep spots");
        return std::nullopt;
    }
    return out;
}

/// A plot (BGR) in a scroll area, with the picture kept for export.
QWidget *plotWidget(const cv::Mat &bgr, const QString &name)
{
    auto *label = new QLabel;
    label->setObjectName(name);
    label->setPixmap(QPixmap::fromImage(toQImage(bgr)));
    label->setAlignment(Qt::AlignCenter);
    auto *scroll = new QScrollArea;
    scroll->setWidget(label);
    scroll->setWidgetResizable(true);
    return scroll;
}

} // namespace

CalibrationWizard::CalibrationWizard(QWidget *parent) : QWizard(parent), m_runner(new CalibrationRunner(this))
{
    setWindowTitle(tr("Calibrate a robot"));
    setWizardStyle(QWizard::ClassicStyle);
    setOption(QWizard::NoBackButtonOnLastPage, false);
    m_ask = [this](const QString &title, const QString &text) {
        return QMessageBox::question(this, title, text, QMessageBox::Yes | QMessageBox::Cancel) == QMessageBox::Yes;
    };
    setPage(SetupPage, buildSetup());
    setPage(RunPage, buildRun());
    setPage(ResultsPage, buildResults());
    setPage(PushPage, buildPush());
    setFieldPreset("spl2012");
    resize(1100, 820);

    m_runner->setHandPlacer([this](const hm::Placement &at, const QString &label) {
        return m_ask(tr("Put the robot down"),
                     tr("Put the robot down at %1 (field frame: x towards the opponent goal, heading from +x) for the "
                        "%2, then press Yes.")
                         .arg(placementText(at), label));
    });
    connect(m_runner, &CalibrationRunner::note, this, &CalibrationWizard::log);
    connect(m_runner, &CalibrationRunner::progress, this, [this](const QString &label, int done, int total) {
        if (m_step_label->text() != label) {
            m_step_label->setText(label);
            m_step_started_ms = QDateTime::currentMSecsSinceEpoch();
        }
        m_progress->setRange(0, total);
        m_progress->setValue(done);
        const double elapsed_s = (QDateTime::currentMSecsSinceEpoch() - m_step_started_ms) / 1000.0;
        if (done > 0 && done < total && elapsed_s > 1.0)
            m_time_left->setText(tr("about %1 s left in this step").arg(int(elapsed_s * (total - done) / done + 0.5)));
        else
            m_time_left->clear();
    });
    connect(m_runner, &CalibrationRunner::stepFinished, this, [this](const QString &label) { log(tr("%1: done").arg(label)); });
    connect(m_runner, &CalibrationRunner::frameCaptured, this, [this](hm::CameraId camera, const QImage &image) {
        QLabel *l = m_live[camera == hm::CameraId::Top ? 0 : 1];
        l->setPixmap(QPixmap::fromImage(image.scaled(l->width(), l->height(), Qt::KeepAspectRatio, Qt::SmoothTransformation)));
    });
    connect(m_runner, &CalibrationRunner::finished, this, [this](CalibrationOutcomePtr outcome, const QString &error) {
        m_cancel->setEnabled(false);
        m_error = error;
        m_run_done = error.isEmpty();
        if (m_run_done) {
            m_outcome = std::move(outcome);
            log(tr("The fits are done: Next shows them."));
            showOutcome();
            emit page(RunPage)->completeChanged();
            emit runFinished(true);
        } else {
            failRun(error == "cancelled" ? tr("Cancelled. The frames taken so far are a valid image set in %1; no "
                                              "configuration was written.")
                                               .arg(qs(outcome ? outcome->set_dir : std::string()))
                                         : tr("The calibration stopped: %1").arg(error),
                    error);
        }
    });
}

CalibrationWizard::~CalibrationWizard() = default;

// ---- setup ----------------------------------------------------------------------------------------

QWizardPage *CalibrationWizard::buildSetup()
{
    auto *page = new QWizardPage;
    page->setTitle(tr("Where the robot stands"));
    page->setSubTitle(tr("Put the robot down at a station: click on the field or pick an advised one. The "
                         "pitch sweep, the offset and the radial sweeps are taken from there and from the spots below."));
    auto *grid = new QGridLayout(page);

    auto *source = new QGroupBox(tr("Frames from"));
    auto *sf = new QFormLayout(source);
    m_source = new QComboBox;
    m_source->setObjectName("wizardSource");
    m_source->addItems({tr("the robot, over the robot protocol"), tr("saved image sets (re-fit, nothing captured)")});
    sf->addRow(tr("Source"), m_source);
    m_host = new QLineEdit("127.0.0.1");
    m_host->setObjectName("wizardHost");
    m_port = new QSpinBox;
    m_port->setObjectName("wizardPort");
    m_port->setRange(1, 65535);
    m_port->setValue(5710);
    auto *hp = new QHBoxLayout;
    hp->addWidget(m_host, 1);
    hp->addWidget(m_port);
    sf->addRow(tr("Robot"), hp);
    m_set_in = new QLineEdit;
    m_set_in->setPlaceholderText(tr("image set folder with pitch-sweep, offset and radial-sweep frames"));
    m_extra_in = new QLineEdit;
    m_extra_in->setPlaceholderText(tr("optional: a second pitch-sweep station's set"));
    sf->addRow(tr("Saved set"), m_set_in);
    sf->addRow(tr("Extra sweep set"), m_extra_in);
    auto sourceChanged = [this] {
        const bool sets = fromSets();
        m_host->setEnabled(!sets);
        m_port->setEnabled(!sets);
        m_set_in->setEnabled(sets);
        m_extra_in->setEnabled(sets);
    };
    connect(m_source, QOverload<int>::of(&QComboBox::currentIndexChanged), this, sourceChanged);
    sourceChanged();
    grid->addWidget(source, 0, 0, 1, 2);

    m_field_view = new FieldView;
    m_field_view->setObjectName("wizardField");
    connect(m_field_view, &FieldView::fieldClicked, this, [this](double x, double y) {
        m_x->setValue(x);
        m_y->setValue(y);
    });
    grid->addWidget(m_field_view, 1, 0);

    auto *right = new QVBoxLayout;
    m_field_preset = new QComboBox;
    m_field_preset->addItems({"spl2012", "spl2020"});
    connect(m_field_preset, &QComboBox::currentTextChanged, this, &CalibrationWizard::setFieldPreset);
    auto *form = new QFormLayout;
    form->addRow(tr("Field"), m_field_preset);
    auto spin = [](double lo, double hi, const QString &suffix, double step) {
        auto *s = new QDoubleSpinBox;
        s->setRange(lo, hi);
        s->setDecimals(0);
        s->setSuffix(suffix);
        s->setSingleStep(step);
        return s;
    };
    m_x = spin(-6000, 6000, tr(" mm"), 50);
    m_y = spin(-4500, 4500, tr(" mm"), 50);
    m_heading = spin(-180, 180, tr("°"), 5);
    m_x->setValue(-500);
    m_x->setObjectName("stationX");
    m_heading->setObjectName("stationHeading");
    for (QDoubleSpinBox *s : {m_x, m_y, m_heading})
        connect(s, QOverload<double>::of(&QDoubleSpinBox::valueChanged), this, &CalibrationWizard::refreshMarkers);
    form->addRow(tr("Station x"), m_x);
    form->addRow(tr("Station y"), m_y);
    form->addRow(tr("Heading"), m_heading);
    m_radial = new QLineEdit("-1340,40,135");
    m_radial->setObjectName("radialSpots");
    m_radial->setToolTip(tr("Where the robot is put down for each radial sweep of an L corner, X,Y,HEADING; "
                            "separated by ';'. Two spots fit the lens better than one, four best. Empty: one "
                            "sweep from the station, when a corner is in reach."));
    connect(m_radial, &QLineEdit::textChanged, this, &CalibrationWizard::refreshMarkers);
    form->addRow(tr("Radial sweeps"), m_radial);
    m_step = new QDoubleSpinBox;
    m_step->setRange(0.25, 5);
    m_step->setValue(0.5); // calibrate's default
    m_step->setSingleStep(0.25);
    m_step->setSuffix(tr("°"));
    m_step->setToolTip(tr("Pitch step of the sweep: coarser is faster, with fewer profile points"));
    form->addRow(tr("Pitch step"), m_step);
    m_existing = new QLineEdit;
    m_existing->setPlaceholderText(tr("optional: the robot's current configuration"));
    form->addRow(tr("Current config"), m_existing);
    m_set_out = new QLineEdit(QStandardPaths::writableLocation(QStandardPaths::AppDataLocation) + "/sets/calibration-" +
                              QDateTime::currentDateTimeUtc().toString("yyyyMMdd-HHmmss"));
    m_set_out->setObjectName("setOut");
    form->addRow(tr("Record into"), m_set_out);
    right->addLayout(form);
    right->addWidget(new QLabel(tr("Advised stations (a field mark ahead for the offset first; predicted standard errors):")));
    m_advice = new QListWidget;
    m_advice->setObjectName("adviceList");
    connect(m_advice, &QListWidget::currentRowChanged, this, [this](int row) {
        if (row < 0)
            return;
        const QVariantList v = m_advice->item(row)->data(Qt::UserRole).toList();
        m_x->setValue(v[0].toDouble());
        m_y->setValue(v[1].toDouble());
        m_heading->setValue(v[2].toDouble());
    });
    right->addWidget(m_advice, 1);
    grid->addLayout(right, 1, 1);
    grid->setColumnStretch(0, 3);
    grid->setColumnStretch(1, 2);
    return page;
}

bool CalibrationWizard::fromSets() const
{
    return m_source->currentIndex() == 1;
}

std::optional<hm::Placement> CalibrationWizard::station() const
{
    return hm::Placement{m_x->value(), m_y->value(), hm::degToRad(m_heading->value())};
}

void CalibrationWizard::setFieldPreset(const QString &preset)
{
    auto field = hm::FieldModel::preset(preset.toStdString());
    if (!field) {
        m_error = qs(field.message());
        return;
    }
    m_field = std::move(*field);
    if (m_field_preset->currentText() != preset)
        m_field_preset->setCurrentText(preset);
    m_field_view->setField(&*m_field);
    refreshAdvice();
    refreshMarkers();
}

void CalibrationWizard::refreshAdvice()
{
    m_advice->clear();
    const auto advice = hm::adviseSweepPlacements(*m_field, hm::HeadGeometry::naoNominal(), hm::naoV6NominalIntrinsics(), 5);
    int n = 0;
    std::vector<QString> seen; // one entry per spot: +-180 degrees is the same heading
    for (const hm::SweepAdvice &a : advice) {
        const QString where = placementText(a.placement);
        if (std::find(seen.begin(), seen.end(), where) != seen.end())
            continue;
        seen.push_back(where);
        const hm::SweepAccuracy &p = a.predicted;
        QString text = tr("%1. %2 — %3 crossings%4").arg(++n).arg(placementText(a.placement)).arg(a.crossings)
                           .arg(a.offset_mark ? tr(", a mark ahead for the offset") : QString());
        if (p.ok)
            text += tr("\n    rays ±%1° bottom, ±%2° top, offset ±%3°, placement ±%4 mm")
                        .arg(hm::radToDeg(p.bottom_ray_std_rad), 0, 'f', 3)
                        .arg(hm::radToDeg(p.top_ray_std_rad), 0, 'f', 3)
                        .arg(hm::radToDeg(p.offset_std_rad), 0, 'f', 3)
                        .arg(std::max(p.x_std_mm, p.y_std_mm), 0, 'f', 1);
        auto *item = new QListWidgetItem(text);
        item->setData(Qt::UserRole, QVariantList{a.placement.x_mm, a.placement.y_mm, hm::radToDeg(a.placement.heading_rad)});
        m_advice->addItem(item);
    }
}

void CalibrationWizard::refreshMarkers()
{
    std::vector<FieldView::Marker> markers;
    for (int i = 0; i < m_advice->count(); ++i) {
        const QVariantList v = m_advice->item(i)->data(Qt::UserRole).toList();
        markers.push_back({{v[0].toDouble(), v[1].toDouble(), hm::degToRad(v[2].toDouble())},
                           QString::number(i + 1), QColor(120, 120, 255), false});
    }
    QString error;
    if (auto spots = parseSpots(m_radial->text(), error)) {
        int i = 0;
        for (const auto &s : *spots)
            markers.push_back({s.placement, tr("radial %1").arg(++i), QColor(255, 160, 0), false});
    }
    markers.push_back({*station(), tr("station"), QColor(255, 60, 60), true});
    m_field_view->setMarkers(std::move(markers));
}

void CalibrationWizard::setRobot(const QString &host, quint16 port)
{
    m_source->setCurrentIndex(0);
    m_host->setText(host);
    m_port->setValue(port);
    m_ssh_host->setText(host); // the same robot's SSH server, for the push
}

void CalibrationWizard::reject()
{
    // Closing the wizard stops a capture (the frames so far stay a valid set).
    if (m_runner->isRunning())
        m_runner->cancel();
    QWizard::reject();
}

void CalibrationWizard::setSavedSets(const QString &set_dir, const QString &extra_dir)
{
    m_source->setCurrentIndex(1);
    m_set_in->setText(set_dir);
    m_extra_in->setText(extra_dir);
}

void CalibrationWizard::setStation(const hm::Placement &p)
{
    m_x->setValue(p.x_mm);
    m_y->setValue(p.y_mm);
    m_heading->setValue(hm::radToDeg(p.heading_rad));
}

void CalibrationWizard::setRadialSpots(const QString &text)
{
    m_radial->setText(text);
}

void CalibrationWizard::setPitchStepDeg(double step_deg)
{
    m_step->setValue(step_deg);
}

void CalibrationWizard::setSetDir(const QString &dir)
{
    m_set_out->setText(dir);
}

// ---- run --------------------------------------------------------------------------------------------

namespace {

/// The run page: complete once the fits are done.
class RunWizardPage : public QWizardPage
{
public:
    explicit RunWizardPage(std::function<bool()> done, std::function<void()> start)
        : m_done(std::move(done)), m_start(std::move(start))
    {
    }
    bool isComplete() const override { return m_done(); }
    void initializePage() override { m_start(); }

private:
    std::function<bool()> m_done;
    std::function<void()> m_start;
};

} // namespace

QWizardPage *CalibrationWizard::buildRun()
{
    auto *page = new RunWizardPage([this] { return m_run_done; }, [this] { startRun(); });
    page->setTitle(tr("Capture and fit"));
    page->setSubTitle(tr("The head sweeps, the offset is centred in both cameras, the robot is put down for each "
                         "radial sweep; then the lens, profile, placement and offset are fitted."));
    auto *layout = new QVBoxLayout(page);
    auto *row = new QHBoxLayout;
    m_step_label = new QLabel;
    m_step_label->setObjectName("runStep");
    m_progress = new QProgressBar;
    m_progress->setObjectName("runProgress");
    m_time_left = new QLabel;
    m_cancel = new QPushButton(tr("Cancel the capture"));
    m_cancel->setObjectName("runCancel");
    connect(m_cancel, &QPushButton::clicked, this, [this] {
        m_runner->cancel();
        log(tr("Cancelling at the next shot…"));
    });
    row->addWidget(m_step_label);
    row->addWidget(m_progress, 1);
    row->addWidget(m_time_left);
    row->addWidget(m_cancel);
    layout->addLayout(row);
    m_run_error = new QLabel;
    m_run_error->setObjectName("runError");
    m_run_error->setWordWrap(true);
    m_run_error->setStyleSheet("QLabel { background: #b00020; color: white; padding: 6px; }");
    m_run_error->hide();
    layout->addWidget(m_run_error);
    auto *views = new QHBoxLayout;
    for (int i = 0; i < 2; ++i) {
        m_live[i] = new QLabel(i == 0 ? tr("top camera") : tr("bottom camera"));
        m_live[i]->setMinimumSize(320, 240);
        m_live[i]->setAlignment(Qt::AlignCenter);
        m_live[i]->setStyleSheet("QLabel { background: #333; color: #ccc; }");
        views->addWidget(m_live[i], 1);
    }
    layout->addLayout(views, 2);
    m_notes = new QPlainTextEdit;
    m_notes->setObjectName("runNotes");
    m_notes->setReadOnly(true);
    layout->addWidget(m_notes, 1);
    return page;
}

void CalibrationWizard::log(const QString &line)
{
    m_notes->appendPlainText(line);
}

void CalibrationWizard::failRun(const QString &shown, const QString &error)
{
    m_cancel->setEnabled(false);
    m_run_done = false;
    m_error = error.isEmpty() ? shown : error;
    m_run_error->setText(shown);
    m_run_error->show();
    emit page(RunPage)->completeChanged();
    emit runFinished(false);
}

void CalibrationWizard::startRun()
{
    if (m_runner->isRunning())
        return;
    m_run_done = false;
    m_outcome.reset();
    m_error.clear();
    m_run_error->hide();
    m_notes->clear();
    m_cancel->setEnabled(true);
    std::optional<hm::RobotConfig> existing;
    if (!m_existing->text().isEmpty()) {
        auto c = hm::RobotConfig::read(m_existing->text().toStdString());
        if (!c) {
            failRun(qs(c.message()));
            return;
        }
        existing = *c;
    }
    if (fromSets()) {
        log(tr("Fitting the frames of %1").arg(m_set_in->text()));
        m_runner->startFromSets(m_set_in->text(), m_extra_in->text(), existing);
        return;
    }
    QString error;
    auto spots = parseSpots(m_radial->text(), error);
    if (!spots) {
        failRun(error);
        return;
    }
    hm::net::CalibrationRequest request;
    request.field_preset = m_field_preset->currentText().toStdString();
    request.station = {hm::placementArgument(*station()), *station()};
    request.radial_spots = *spots;
    request.pitch_step_rad = hm::degToRad(m_step->value());
    request.existing = existing;
    // A folder that already holds a set (an earlier run of this wizard) gets a fresh name.
    if (QFile::exists(m_set_out->text() + "/manifest.xml"))
        m_set_out->setText(m_set_out->text().section("-run", 0, 0) + "-run" +
                           QDateTime::currentDateTimeUtc().toString("HHmmss"));
    request.set_dir = m_set_out->text().toStdString();
    request.tool_version = HM_VERSION;
    QDir().mkpath(QFileInfo(m_set_out->text()).absolutePath());
    m_runner->startLive(m_host->text(), quint16(m_port->value()), request);
}

// ---- results ----------------------------------------------------------------------------------------

QWizardPage *CalibrationWizard::buildResults()
{
    auto *page = new QWizardPage;
    page->setTitle(tr("What the fits found"));
    page->setSubTitle(tr("The pitch profile per camera (the paper's Fig. 4), the lens (Fig. 5), the offset, every "
                         "warning in words, and the distance errors on a validation set (Fig. 7)."));
    auto *layout = new QVBoxLayout(page);
    m_summary = new QLabel;
    m_summary->setObjectName("resultSummary");
    m_summary->setWordWrap(true);
    m_summary->setTextInteractionFlags(Qt::TextSelectableByMouse);
    layout->addWidget(m_summary);
    m_tabs = new QTabWidget;
    m_tabs->setObjectName("resultTabs");
    layout->addWidget(m_tabs, 1);
    auto *buttons = new QHBoxLayout;
    auto *exportButton = new QPushButton(tr("Export the plots as PNG…"));
    connect(exportButton, &QPushButton::clicked, this, [this] {
        const QString dir = QFileDialog::getExistingDirectory(this, tr("Export the plots to"));
        if (dir.isEmpty())
            return;
        for (QLabel *l : m_tabs->findChildren<QLabel *>())
            if (!l->objectName().isEmpty() && !l->pixmap(Qt::ReturnByValue).isNull())
                l->pixmap(Qt::ReturnByValue).save(dir + "/" + l->objectName() + ".png");
    });
    auto *validate = new QPushButton(tr("Evaluate on a validation set…"));
    connect(validate, &QPushButton::clicked, this, [this] {
        const QString dir = QFileDialog::getExistingDirectory(this, tr("A validation set (frames with a measured placement)"));
        if (!dir.isEmpty())
            (void)evaluate(dir);
    });
    buttons->addWidget(exportButton);
    buttons->addWidget(validate);
    buttons->addStretch(1);
    layout->addLayout(buttons);
    return page;
}

void CalibrationWizard::showOutcome()
{
    while (m_tabs->count() > 0) {
        QWidget *w = m_tabs->widget(0);
        m_tabs->removeTab(0);
        w->deleteLater();
    }
    const hm::net::CalibrationOutcome &o = *m_outcome;
    const hm::ExtrinsicFit &fit = o.extrinsic.fit;
    QStringList lines;
    for (hm::CameraId c : {hm::CameraId::Bottom, hm::CameraId::Top}) {
        const auto &profile = c == hm::CameraId::Top ? fit.top : fit.bottom;
        if (!profile)
            continue;
        lines << tr("%1 camera: %2 profile of degree %3 (chosen by cross-validation), %4 points, %5 outliers, RMS %6 mm")
                     .arg(qs(hm::toString(c)), qs(hm::toString(profile->form)))
                     .arg(profile->degree)
                     .arg(profile->points)
                     .arg(profile->outliers)
                     .arg(profile->rms_residual_mm, 0, 'f', 1);
    }
    if (!fit.placements.empty())
        lines << tr("placement refined to %1, camera height offset %2 ± %3 mm")
                     .arg(placementText(fit.placements[0]))
                     .arg(fit.height_offset_mm, 0, 'f', 1)
                     .arg(fit.height_offset_std_mm, 0, 'f', 1);
    if (o.extrinsic.config.offset) {
        const hm::CameraOffset &off = *o.extrinsic.config.offset;
        if (off.samples > 0)
            lines << tr("top/bottom offset: pitch %1 ± %2°, yaw %3 ± %4° from %5 samples")
                         .arg(hm::radToDeg(off.pitch_rad), 0, 'f', 3)
                         .arg(hm::radToDeg(off.pitch_std_rad), 0, 'f', 3)
                         .arg(hm::radToDeg(off.yaw_rad), 0, 'f', 3)
                         .arg(hm::radToDeg(off.yaw_std_rad), 0, 'f', 3)
                         .arg(off.samples);
        else // no offset frames: the pitch difference of the two fitted profiles, no yaw
            lines << tr("top/bottom offset from the two profiles alone (no offset frames): pitch %1 ± %2°, yaw not measured")
                         .arg(hm::radToDeg(off.pitch_rad), 0, 'f', 3)
                         .arg(hm::radToDeg(off.pitch_std_rad), 0, 'f', 3);
    }
    lines << tr("lens: %1%2").arg(qs(o.intrinsic_status), o.intrinsic_reason.empty() ? QString() : " — " + qs(o.intrinsic_reason));
    m_summary->setText(lines.join("\n"));

    for (hm::CameraId c : {hm::CameraId::Bottom, hm::CameraId::Top})
        if ((c == hm::CameraId::Top ? fit.top : fit.bottom))
            m_tabs->addTab(plotWidget(hm::plotPitchProfile(fit, c, 820, 820), "pitch-profile-" + qs(hm::toString(c))),
                           tr("Pitch profile: %1").arg(qs(hm::toString(c))));
    if (o.intrinsic) {
        for (const hm::CameraIntrinsicResult &r : o.intrinsic->cameras) {
            const hm::CameraCalibration &cam = o.intrinsic->config.camera(r.camera);
            if (!cam.lens)
                continue;
            const hm::CameraModel model(cam.lens->intrinsics, cam.lens->distortion);
            const QString name = qs(hm::toString(r.camera));
            m_tabs->addTab(plotWidget(hm::plotDistortionField(model, name.toStdString() + " camera: " +
                                                                         hm::toString(cam.lens->distortion.model)),
                                      "distortion-" + name),
                           tr("Lens: %1").arg(name));
            m_tabs->addTab(plotWidget(hm::plotRadialResiduals(r.choice.chosen), "residuals-" + name),
                           tr("Residuals by radius: %1").arg(name));
        }
    }
    auto *warnings = new QPlainTextEdit;
    warnings->setObjectName("resultWarnings");
    warnings->setReadOnly(true);
    QStringList w;
    for (const std::string &s : o.extrinsic.warnings)
        w << "• " + qs(s);
    warnings->setPlainText(w.isEmpty() ? tr("No warnings.") : w.join("\n"));
    m_tabs->addTab(warnings, tr("Warnings (%1)").arg(o.extrinsic.warnings.size()));

    auto *validation = new QWidget;
    auto *vl = new QVBoxLayout(validation);
    m_fig7_summary = new QLabel(tr("Evaluate on a validation set (frames with a measured placement) to see the "
                                   "distance errors, raw against adjusted."));
    m_fig7_summary->setObjectName("fig7Summary");
    m_fig7_summary->setWordWrap(true);
    m_fig7 = new QTableWidget;
    m_fig7->setObjectName("fig7Table");
    vl->addWidget(m_fig7_summary);
    vl->addWidget(m_fig7, 1);
    m_tabs->addTab(validation, tr("Validation"));
    if (m_config_out && m_config_out->text().isEmpty())
        m_config_out->setText(qs(o.set_dir) + "-config.xml");
}

hm::Status CalibrationWizard::evaluate(const QString &validation_dir)
{
    if (!m_outcome)
        return hm::makeError("no calibration yet");
    auto set = hm::ImageSet::read(validation_dir.toStdString());
    if (!set) {
        m_fig7_summary->setText(tr("The validation set did not open: %1").arg(qs(set.message())));
        return hm::makeError(set.message());
    }
    auto field = hm::FieldModel::preset(set->field_preset.empty() ? m_field_preset->currentText().toStdString()
                                                                  : set->field_preset);
    if (!field)
        return hm::makeError(field.message());
    auto eval = hm::evaluateDistances(*set, *field, m_outcome->extrinsic.config);
    if (!eval) {
        m_fig7_summary->setText(tr("The evaluation failed: %1").arg(qs(eval.message())));
        return hm::makeError(eval.message());
    }
    m_fig7->setColumnCount(7);
    m_fig7->setHorizontalHeaderLabels({tr("distance"), tr("image part"), tr("samples"), tr("raw mean %"), tr("raw max %"),
                                       tr("adjusted mean %"), tr("adjusted max %")});
    m_fig7->setRowCount(int(eval->bins.size()));
    for (int r = 0; r < int(eval->bins.size()); ++r) {
        const hm::DistanceBin &b = eval->bins[std::size_t(r)];
        const QStringList cells = {QString("%1 m").arg(b.distance_mm / 1000.0, 0, 'f', 1), qs(hm::toString(b.position)),
                                   QString::number(b.samples), QString::number(b.raw_mean_pct, 'f', 2),
                                   QString::number(b.raw_max_pct, 'f', 2), QString::number(b.adjusted_mean_pct, 'f', 2),
                                   QString::number(b.adjusted_max_pct, 'f', 2)};
        for (int c = 0; c < cells.size(); ++c)
            m_fig7->setItem(r, c, new QTableWidgetItem(cells[c]));
    }
    m_fig7->resizeColumnsToContents();
    m_fig7_summary->setText(tr("%1 frames: raw %2 % mean, %3 % max; adjusted %4 % mean, %5 % max")
                                .arg(eval->frames)
                                .arg(eval->raw_mean_pct, 0, 'f', 2)
                                .arg(eval->raw_max_pct, 0, 'f', 2)
                                .arg(eval->adjusted_mean_pct, 0, 'f', 2)
                                .arg(eval->adjusted_max_pct, 0, 'f', 2));
    return hm::Status::success();
}

// ---- push -------------------------------------------------------------------------------------------

QWizardPage *CalibrationWizard::buildPush()
{
    auto *page = new QWizardPage;
    page->setTitle(tr("Write and push the configuration"));
    page->setSubTitle(tr("The configuration is written atomically, compared with the one on the robot, and "
                         "pushed over SSH: the previous file is kept as a backup, and rollback puts it back."));
    auto *layout = new QVBoxLayout(page);
    auto *form = new QFormLayout;
    m_config_out = new QLineEdit;
    m_config_out->setObjectName("configOut");
    auto *save = new QPushButton(tr("Write the configuration"));
    connect(save, &QPushButton::clicked, this, [this] { (void)saveConfig(m_config_out->text()); });
    auto *row = new QHBoxLayout;
    row->addWidget(m_config_out, 1);
    row->addWidget(save);
    form->addRow(tr("Configuration"), row);
    m_ssh_host = new QLineEdit("127.0.0.1");
    m_ssh_port = new QSpinBox;
    m_ssh_port->setRange(1, 65535);
    m_ssh_port->setValue(22);
    auto *hp = new QHBoxLayout;
    hp->addWidget(m_ssh_host, 1);
    hp->addWidget(m_ssh_port);
    form->addRow(tr("Robot (SSH)"), hp);
    m_ssh_user = new QLineEdit("nao"); // as hmanager-cli push
    m_ssh_user->setToolTip(tr("The login name on the robot"));
    form->addRow(tr("User"), m_ssh_user);
    m_ssh_key = new QLineEdit;
    m_ssh_key->setPlaceholderText(tr("key file; empty: ssh-agent, then ~/.ssh/id_*"));
    form->addRow(tr("Key"), m_ssh_key);
    m_known_hosts = new QLineEdit;
    m_known_hosts->setPlaceholderText(tr("~/.ssh/known_hosts"));
    form->addRow(tr("Known hosts"), m_known_hosts);
    m_remote_dir = new QLineEdit("hmanager");
    form->addRow(tr("Folder on the robot"), m_remote_dir);
    layout->addLayout(form);
    auto *buttons = new QHBoxLayout;
    auto *compare = new QPushButton(tr("Compare with the robot's"));
    auto *pushButton = new QPushButton(tr("Push"));
    pushButton->setObjectName("pushButton");
    auto *rollbackButton = new QPushButton(tr("Roll back"));
    connect(compare, &QPushButton::clicked, this, [this] { (void)pullAndCompare(); });
    connect(pushButton, &QPushButton::clicked, this, [this] { (void)push(); });
    connect(rollbackButton, &QPushButton::clicked, this, [this] { (void)rollback(); });
    buttons->addWidget(compare);
    buttons->addWidget(pushButton);
    buttons->addWidget(rollbackButton);
    buttons->addStretch(1);
    layout->addLayout(buttons);
    m_diff = new QTableWidget;
    m_diff->setObjectName("configDiff");
    layout->addWidget(m_diff, 2);
    auto *bottom = new QHBoxLayout;
    m_push_log = new QPlainTextEdit;
    m_push_log->setReadOnly(true);
    m_push_log->setObjectName("pushLog");
    m_backups = new QListWidget;
    m_backups->setObjectName("backupList");
    bottom->addWidget(m_push_log, 2);
    bottom->addWidget(m_backups, 1);
    layout->addLayout(bottom, 1);
    return page;
}

void CalibrationWizard::setSshTarget(const hm::net::SshTarget &target, const hm::net::RemoteConfigPath &path)
{
    m_ssh_host->setText(target.host);
    m_ssh_port->setValue(target.port);
    m_ssh_user->setText(target.user);
    m_ssh_key->setText(target.identity_file);
    m_known_hosts->setText(target.known_hosts_file);
    m_remote_dir->setText(path.dir);
    m_remote_name = path.name;
}

hm::Status CalibrationWizard::saveConfig(const QString &path)
{
    if (!m_outcome)
        return hm::makeError("no calibration yet");
    hm::Status s = m_outcome->extrinsic.config.write(path.toStdString());
    m_push_log->appendPlainText(s ? tr("wrote %1").arg(path)
                                  : tr("not written (the previous file is unchanged): %1").arg(qs(s.message())));
    return s;
}

hm::Result<std::unique_ptr<hm::net::SshSession>> CalibrationWizard::openSsh()
{
    // Runs on the SSH worker thread: the fields were read before it started, questions go to
    // the UI thread and wait for the answer there.
    hm::net::SshTarget target = m_ssh_target;
    target.accept_new_host_key = m_accept_new_key;
    auto session = std::make_unique<hm::net::SshSession>(target);
    hm::Status s = session->connect();
    if (!s && session->hostKey().verdict == hm::net::HostKeyCheck::Verdict::Unknown) {
        // An unknown key: its fingerprint is shown and the user decides. A changed key is refused
        // by connect() with its explanation and never offered.
        bool accept = false;
        QMetaObject::invokeMethod(
            this,
            [&] { accept = m_ask(tr("Unknown host key"), tr("%1\n\nAccept this key and add it to the known hosts?").arg(qs(s.message()))); },
            Qt::BlockingQueuedConnection);
        if (!accept)
            return hm::makeError(s.message());
        m_accept_new_key = true;
        target.accept_new_host_key = true;
        session = std::make_unique<hm::net::SshSession>(target);
        s = session->connect();
    }
    if (!s)
        return hm::makeError(s.message());
    return session;
}

template <typename F>
void CalibrationWizard::runSsh(const QString &what, F &&job)
{
    // SSH is synchronous (libssh): it runs on a thread of its own while the window goes on; the
    // push page waits, disabled, with the step in its log.
    m_ssh_target.host = m_ssh_host->text();
    m_ssh_target.port = m_ssh_port->value();
    m_ssh_target.user = m_ssh_user->text();
    m_ssh_target.identity_file = m_ssh_key->text();
    m_ssh_target.known_hosts_file = m_known_hosts->text();
    m_ssh_path = hm::net::RemoteConfigPath{m_remote_dir->text(), m_remote_name};
    m_push_log->appendPlainText(what + "…");
    QWidget *pageWidget = page(PushPage);
    pageWidget->setEnabled(false);
    QEventLoop loop;
    QThread *thread = QThread::create(std::forward<F>(job));
    connect(thread, &QThread::finished, &loop, &QEventLoop::quit);
    thread->start();
    loop.exec();
    thread->wait();
    delete thread;
    // An accepted key is in known_hosts now: the next unknown key is asked about again.
    m_accept_new_key = false;
    pageWidget->setEnabled(true);
}

hm::Status CalibrationWizard::pullAndCompare()
{
    if (!m_outcome)
        return hm::makeError("no calibration yet");
    std::optional<hm::Result<hm::RobotConfig>> old;
    runSsh(tr("reading the robot's configuration"), [this, &old] {
        auto ssh = openSsh();
        if (!ssh) {
            old = hm::Result<hm::RobotConfig>(ssh.error());
            return;
        }
        auto bytes = (*ssh)->pull(m_ssh_path);
        if (!bytes) {
            old = hm::Result<hm::RobotConfig>(hm::makeError("nothing to compare with: " + bytes.message()));
            return;
        }
        old = hm::RobotConfig::parse(bytes->toStdString(), m_ssh_path.file().toStdString());
    });
    if (!*old) {
        m_push_log->appendPlainText(qs(old->message()));
        return hm::makeError(old->message());
    }
    const hm::ConfigComparison cmp = hm::compareConfigs(**old, m_outcome->extrinsic.config);
    m_diff->setColumnCount(5);
    m_diff->setHorizontalHeaderLabels({tr("value"), tr("on the robot"), tr("new"), tr("change"), tr("in std. errors")});
    m_diff->setRowCount(int(cmp.values.size()));
    for (int r = 0; r < int(cmp.values.size()); ++r) {
        const hm::ValueChange &v = cmp.values[std::size_t(r)];
        const auto z = v.zScore();
        const QStringList cells = {qs(v.name) + (v.unit.empty() ? QString() : " (" + qs(v.unit) + ")"),
                                   QString::number(v.old_value, 'g', 6), QString::number(v.new_value, 'g', 6),
                                   QString::number(v.delta(), 'g', 4), z ? QString::number(*z, 'f', 1) : tr("—")};
        for (int c = 0; c < cells.size(); ++c)
            m_diff->setItem(r, c, new QTableWidgetItem(cells[c]));
    }
    m_diff->resizeColumnsToContents();
    m_push_log->appendPlainText(tr("compared with %1: %2 values, %3 moved beyond 3 standard errors")
                                    .arg(m_ssh_path.file())
                                    .arg(cmp.values.size())
                                    .arg(cmp.moved().size()));
    return hm::Status::success();
}

hm::Status CalibrationWizard::push()
{
    if (!m_outcome)
        return hm::makeError("no calibration yet");
    hm::Status valid = m_outcome->extrinsic.config.validate();
    if (!valid)
        return valid;
    const QByteArray bytes = QByteArray::fromStdString(m_outcome->extrinsic.config.toXml());
    std::optional<hm::Result<hm::net::PushReport>> report;
    QStringList backups;
    runSsh(tr("pushing the configuration"), [this, &report, &backups, &bytes] {
        auto ssh = openSsh();
        if (!ssh) {
            report = hm::Result<hm::net::PushReport>(ssh.error());
            return;
        }
        report = (*ssh)->push(bytes, m_ssh_path);
        if (*report)
            if (auto listed = (*ssh)->listBackups(m_ssh_path))
                backups = *listed;
    });
    if (!*report) {
        m_push_log->appendPlainText(tr("not pushed (the robot's file is unchanged): %1").arg(qs(report->message())));
        return hm::makeError(report->message());
    }
    m_push_log->appendPlainText(tr("pushed %1 bytes (sha256 %2) to %3; previous kept as %4")
                                    .arg((*report)->bytes)
                                    .arg(qs(hm::sha256Hex(bytes.toStdString())))
                                    .arg(m_ssh_path.file())
                                    .arg((*report)->backup.isEmpty() ? tr("(none)") : (*report)->backup));
    m_backups->clear();
    m_backups->addItems(backups);
    return hm::Status::success();
}

hm::Status CalibrationWizard::rollback()
{
    const QString chosen = m_backups->currentItem() ? m_backups->currentItem()->text() : QString();
    std::optional<hm::Result<QString>> restored;
    runSsh(tr("rolling back"), [this, &restored, chosen] {
        auto ssh = openSsh();
        if (!ssh) {
            restored = hm::Result<QString>(ssh.error());
            return;
        }
        restored = (*ssh)->rollback(m_ssh_path, chosen);
    });
    if (!*restored) {
        m_push_log->appendPlainText(tr("rollback failed: %1").arg(qs(restored->message())));
        return hm::makeError(restored->message());
    }
    m_push_log->appendPlainText(tr("rolled back to %1").arg(**restored));
    return hm::Status::success();
}

QString CalibrationWizard::pushLog() const
{
    return m_push_log->toPlainText();
}

} // namespace hm::widgets
