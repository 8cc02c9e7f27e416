#include "hm/widgets/colour_panel.h"

#include <QAction>
#include <QButtonGroup>
#include <QCheckBox>
#include <QComboBox>
#include <QDoubleSpinBox>
#include <QFormLayout>
#include <QGridLayout>
#include <QGroupBox>
#include <QHBoxLayout>
#include <QLabel>
#include <QListWidget>
#include <QPainter>
#include <QPushButton>
#include <QSpinBox>
#include <QToolButton>
#include <QVBoxLayout>

namespace hm::widgets {

namespace {

// The light range a click covers when "brighter and dimmer light" is on: the same surface under
// light from 0.7 to 1.4 times as bright (the range of a hall's lighting over a field).
constexpr hm::LightRange kWideLight{0.7, 1.4};

QIcon swatch(const hm::ColourClass &c)
{
    QPixmap pm(16, 16);
    pm.fill(QColor(c.display_r, c.display_g, c.display_b));
    QPainter p(&pm);
    p.setPen(Qt::black);
    p.drawRect(0, 0, 15, 15);
    return QIcon(pm);
}

} // namespace

ColourPanel::ColourPanel(QWidget *parent) : QWidget(parent)
{
    auto *layout = new QVBoxLayout(this);
    auto *tools = new QGroupBox(tr("Left click on a camera image"));
    auto *tl = new QGridLayout(tools);
    m_tools = new QButtonGroup(this);
    const struct {
        ImageTool tool;
        QString text, tip, key, name;
    } entries[] = {
        {ImageTool::Look, tr("Look"), tr("Turn the head so the clicked pixel comes to the image centre"), "L", "toolLook"},
        {ImageTool::Classify, tr("Classify"), tr("The clicked colour and its YUV radius become the current class"), "C",
         "toolClassify"},
        {ImageTool::Brush, tr("Brush"), tr("Every colour under the brush becomes the current class (one undo step per stroke)"),
         "B", "toolBrush"},
        {ImageTool::Erase, tr("Erase"), tr("The colours under the brush go back to unknown"), "E", "toolErase"},
        {ImageTool::Fill, tr("Fill"), tr("The connected region of similar colour around the click becomes the current class"),
         "F", "toolFill"},
    };
    int col = 0;
    for (const auto &e : entries) {
        auto *b = new QToolButton;
        b->setText(e.text);
        b->setToolTip(e.tip + tr(" (%1)").arg(e.key));
        b->setShortcut(QKeySequence(e.key));
        b->setCheckable(true);
        b->setObjectName(e.name);
        b->setToolButtonStyle(Qt::ToolButtonTextOnly);
        m_tools->addButton(b, int(e.tool));
        tl->addWidget(b, 0, col++);
    }
    m_tools->button(int(m_tool))->setChecked(true);
    connect(m_tools, &QButtonGroup::idClicked, this, [this](int id) {
        m_tool = ImageTool(id);
        emit toolChanged(m_tool);
    });
    layout->addWidget(tools);

    m_classes = new QListWidget;
    m_classes->setObjectName("classPalette");
    m_classes->setToolTip(tr("The class a click assigns (keys 1-9)"));
    m_classes->setMaximumHeight(170);
    connect(m_classes, &QListWidget::currentRowChanged, this, [this](int row) {
        if (row >= 0)
            emit currentClassChanged(hm::ClassId(row + 1));
    });
    layout->addWidget(new QLabel(tr("Class")));
    layout->addWidget(m_classes);

    auto *settings = new QFormLayout;
    m_radius = new QDoubleSpinBox;
    m_radius->setObjectName("yuvRadius");
    m_radius->setRange(0, 64);
    m_radius->setValue(6);
    m_radius->setSuffix(tr(" levels"));
    m_radius->setToolTip(tr("Cells within this YUV distance of a clicked colour are assigned too"));
    settings->addRow(tr("YUV radius"), m_radius);
    m_brush = new QSpinBox;
    m_brush->setObjectName("brushRadius");
    m_brush->setRange(1, 60);
    m_brush->setValue(6);
    m_brush->setSuffix(tr(" px"));
    connect(m_brush, QOverload<int>::of(&QSpinBox::valueChanged), this,
            [this](int) { emit brushRadiusChanged(brushRadiusPx()); });
    settings->addRow(tr("Brush radius"), m_brush);
    m_tolerance = new QSpinBox;
    m_tolerance->setObjectName("fillTolerance");
    m_tolerance->setRange(1, 60);
    m_tolerance->setValue(6);
    m_tolerance->setToolTip(tr("Fill: how much neighbouring pixels may differ (levels per channel)"));
    settings->addRow(tr("Fill tolerance"), m_tolerance);
    m_policy = new QComboBox;
    m_policy->addItems({tr("Overwrite other classes"), tr("Only fill unknown cells")});
    settings->addRow(tr("Assigned cells"), m_policy);
    m_light = new QCheckBox(tr("Also under brighter and dimmer light"));
    m_light->setToolTip(tr("A click also covers the colour as the surface looks under light 0.7 to 1.4 times as bright"));
    settings->addRow(m_light);
    layout->addLayout(settings);

    auto *buttons = new QHBoxLayout;
    auto *seed = new QPushButton(tr("Auto-seed"));
    seed->setObjectName("autoSeed");
    seed->setToolTip(tr("Seed field and line from the frames in view (ground below the horizon)"));
    connect(seed, &QPushButton::clicked, this, &ColourPanel::seedRequested);
    auto *clear = new QPushButton(tr("Clear class"));
    clear->setToolTip(tr("Every cell of the current class back to unknown"));
    connect(clear, &QPushButton::clicked, this, [this] { emit clearClassRequested(currentClass()); });
    buttons->addWidget(seed);
    buttons->addWidget(clear);
    layout->addLayout(buttons);
}

void ColourPanel::setClasses(const hm::ColourClasses &classes)
{
    const int row = m_classes->currentRow();
    m_classes->clear();
    m_names.clear();
    for (int i = 1; i < classes.size(); ++i) {
        const hm::ColourClass &c = classes.at(hm::ClassId(i));
        m_names.push_back(QString::fromStdString(c.name));
        auto *item = new QListWidgetItem(swatch(c), m_names.back());
        m_classes->addItem(item);
        if (i <= 9) {
            auto *action = new QAction(this);
            action->setShortcut(QKeySequence(QString::number(i)));
            action->setShortcutContext(Qt::WindowShortcut);
            connect(action, &QAction::triggered, this, [this, i] { setCurrentClass(hm::ClassId(i)); });
            addAction(action);
        }
    }
    m_classes->setCurrentRow(row >= 0 && row < m_classes->count() ? row : 0);
}

void ColourPanel::setCellCounts(const std::vector<std::size_t> &cells)
{
    for (int row = 0; row < m_classes->count(); ++row) {
        const std::size_t id = std::size_t(row + 1);
        const std::size_t n = id < cells.size() ? cells[id] : 0;
        m_classes->item(row)->setText(tr("%1   (%2 cells)").arg(m_names[std::size_t(row)]).arg(n));
    }
}

hm::ClassId ColourPanel::currentClass() const
{
    return hm::ClassId(std::max(0, m_classes->currentRow()) + 1);
}

void ColourPanel::setCurrentClass(hm::ClassId id)
{
    if (id >= 1 && int(id) <= m_classes->count())
        m_classes->setCurrentRow(int(id) - 1);
}

void ColourPanel::setTool(ImageTool tool)
{
    m_tool = tool;
    m_tools->button(int(tool))->setChecked(true);
    emit toolChanged(tool);
}

double ColourPanel::radiusLevels() const
{
    return m_radius->value();
}

double ColourPanel::brushRadiusPx() const
{
    return m_brush->value();
}

int ColourPanel::fillTolerance() const
{
    return m_tolerance->value();
}

hm::AssignPolicy ColourPanel::policy() const
{
    return m_policy->currentIndex() == 0 ? hm::AssignPolicy::Overwrite : hm::AssignPolicy::KeepAssigned;
}

hm::LightRange ColourPanel::light() const
{
    return m_light->isChecked() ? kWideLight : hm::LightRange{};
}

} // namespace hm::widgets
