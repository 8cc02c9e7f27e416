#include "hm/widgets/main_window.h"

#include "hm/core/head_aiming.h"
#include "hm/core/units.h"
#include "hm/widgets/image_view.h"
#include "hm/widgets/sim_camera_source.h"

#include <QAction>
#include <QCheckBox>
#include <QComboBox>
#include <QDockWidget>
#include <QFileDialog>
#include <QFormLayout>
#include <QHBoxLayout>
#include <QLabel>
#include <QMenuBar>
#include <QMessageBox>
#include <QPushButton>
#include <QSlider>
#include <QSpinBox>
#include <QSplitter>
#include <QStatusBar>
#include <QVBoxLayout>

namespace hm::widgets {

namespace {

// Sliders step in tenths of a degree.
constexpr int kSliderScale = 10;

} // namespace

MainWindow::MainWindow(QWidget *parent) : QMainWindow(parent), m_source(new SimCameraSource(this))
{
    setWindowTitle(tr("hmanager — simulated robot"));
    m_top_view = new ImageView(tr("Top camera"));
    m_bottom_view = new ImageView(tr("Bottom camera"));
    auto *split = new QSplitter(Qt::Horizontal);
    split->addWidget(m_top_view);
    split->addWidget(m_bottom_view);
    setCentralWidget(split);

    buildControls();

    m_status_pixel = new QLabel;
    m_status_render = new QLabel;
    statusBar()->addWidget(m_status_pixel, 1);
    statusBar()->addPermanentWidget(m_status_render);

    connect(m_source, &SimCameraSource::frameReady, this, [this](CameraId cam, const QImage &img) {
        (cam == CameraId::Top ? m_top_view : m_bottom_view)->setImage(img);
    });
    connect(m_source, &SimCameraSource::rendered, this, [this](double ms) {
        m_status_render->setText(tr("both cameras rendered in %1 ms").arg(ms, 0, 'f', 1));
    });
    for (ImageView *v : {m_top_view, m_bottom_view}) {
        const QString name = v == m_top_view ? tr("top") : tr("bottom");
        connect(v, &ImageView::pixelHovered, this, [this, name](double u, double v) {
            m_status_pixel->setText(tr("%1 camera pixel (%2, %3)").arg(name).arg(u, 0, 'f', 1).arg(v, 0, 'f', 1));
        });
    }

    auto *file = menuBar()->addMenu(tr("&File"));
    QAction *save = file->addAction(tr("&Save frames as PNG…"), this, &MainWindow::saveFrames);
    save->setShortcut(QKeySequence::Save);
    file->addSeparator();
    QAction *quit = file->addAction(tr("&Quit"), this, &QWidget::close);
    quit->setShortcut(QKeySequence::Quit);
    resize(1180, 560);
}

void MainWindow::buildControls()
{
    auto *panel = new QWidget;
    auto *form = new QFormLayout(panel);

    m_field = new QComboBox;
    m_field->addItems({"spl2012", "spl2020"});
    m_seed = new QSpinBox;
    m_seed->setRange(0, 1000000);
    m_seed->setValue(1);
    auto *reload = new QPushButton(tr("New robot"));
    connect(reload, &QPushButton::clicked, this,
            [this] { loadRobot(m_field->currentText(), quint64(m_seed->value())); });
    form->addRow(tr("Field"), m_field);
    form->addRow(tr("Truth seed"), m_seed);
    form->addRow(QString(), reload);

    const HeadLimits limits;
    m_yaw = new QSlider(Qt::Horizontal);
    m_yaw->setRange(int(radToDeg(limits.min_yaw_rad) * kSliderScale),
                    int(radToDeg(limits.max_yaw_rad) * kSliderScale));
    m_pitch = new QSlider(Qt::Horizontal);
    m_pitch->setRange(int(radToDeg(limits.min_pitch_rad) * kSliderScale),
                      int(radToDeg(limits.max_pitch_rad) * kSliderScale));
    m_pitch->setValue(int(radToDeg(m_source->head().pitch_rad) * kSliderScale));
    m_yaw_label = new QLabel;
    m_pitch_label = new QLabel;
    form->addRow(tr("Head yaw"), m_yaw);
    form->addRow(QString(), m_yaw_label);
    form->addRow(tr("Head pitch"), m_pitch);
    form->addRow(QString(), m_pitch_label);
    connect(m_yaw, &QSlider::valueChanged, this, &MainWindow::onHeadSliderMoved);
    connect(m_pitch, &QSlider::valueChanged, this, &MainWindow::onHeadSliderMoved);

    auto *degrade = new QCheckBox(tr("Noise, blur and lighting"));
    degrade->setChecked(true);
    connect(degrade, &QCheckBox::toggled, m_source, &SimCameraSource::setDegraded);
    form->addRow(QString(), degrade);

    auto *dock = new QDockWidget(tr("Robot"), this);
    dock->setObjectName("robotDock");
    dock->setWidget(panel);
    dock->setFeatures(QDockWidget::DockWidgetMovable | QDockWidget::DockWidgetFloatable);
    addDockWidget(Qt::RightDockWidgetArea, dock);
    onHeadSliderMoved();
}

void MainWindow::onHeadSliderMoved()
{
    const double yaw_deg = double(m_yaw->value()) / kSliderScale;
    const double pitch_deg = double(m_pitch->value()) / kSliderScale;
    m_yaw_label->setText(tr("%1° (positive turns left)").arg(yaw_deg, 0, 'f', 1));
    m_pitch_label->setText(tr("%1° (positive looks down)").arg(pitch_deg, 0, 'f', 1));
    m_source->setHead(degToRad(yaw_deg), degToRad(pitch_deg));
}

bool MainWindow::loadRobot(const QString &field_preset, quint64 truth_seed)
{
    if (!m_source->reset(field_preset, truth_seed)) {
        QMessageBox::critical(this, tr("Cannot load the simulated robot"), m_source->error());
        return false;
    }
    m_field->setCurrentText(field_preset);
    m_seed->setValue(int(truth_seed));
    setWindowTitle(tr("hmanager — simulated robot %1 on %2")
                       .arg(QString::fromStdString(m_source->truth()->robot_id), field_preset));
    m_source->render();
    return true;
}

void MainWindow::saveFrames()
{
    const QString dir = QFileDialog::getExistingDirectory(this, tr("Save both camera frames to"));
    if (dir.isEmpty())
        return;
    for (ImageView *v : {m_top_view, m_bottom_view}) {
        const QString path = dir + (v == m_top_view ? "/top.png" : "/bottom.png");
        if (!v->image().save(path)) {
            QMessageBox::warning(this, tr("Save failed"), tr("Could not write %1").arg(path));
            return;
        }
    }
    statusBar()->showMessage(tr("Saved top.png and bottom.png in %1").arg(dir), 5000);
}

} // namespace hm::widgets
