#pragma once

#include "hm/widgets/colour_tools.h"

#include "hm/core/colour_classes.h"
#include "hm/core/lut_commands.h"

#include <QWidget>

class QButtonGroup;
class QCheckBox;
class QComboBox;
class QDoubleSpinBox;
class QListWidget;
class QSpinBox;

namespace hm::widgets {

/// The colour dock's controls: the class palette, the image tool and its settings (YUV radius of
/// a click, brush size, fill tolerance, whether assigned cells are kept, the light range a click
/// also covers), auto-seed and clear-class.
class ColourPanel : public QWidget
{
    Q_OBJECT
public:
    explicit ColourPanel(QWidget *parent = nullptr);

    void setClasses(const hm::ColourClasses &classes);
    /// Cells of each class, shown beside its name.
    void setCellCounts(const std::vector<std::size_t> &cells);
    hm::ClassId currentClass() const;
    void setCurrentClass(hm::ClassId id);
    ImageTool tool() const { return m_tool; }
    void setTool(ImageTool tool);
    double radiusLevels() const;
    double brushRadiusPx() const;
    int fillTolerance() const;
    hm::AssignPolicy policy() const;
    hm::LightRange light() const;

signals:
    void currentClassChanged(hm::ClassId id);
    void toolChanged(hm::widgets::ImageTool tool);
    void brushRadiusChanged(double radius_px);
    void seedRequested();
    void clearClassRequested(hm::ClassId id);

private:
    QListWidget *m_classes = nullptr;
    QButtonGroup *m_tools = nullptr;
    ImageTool m_tool = ImageTool::Classify;
    QDoubleSpinBox *m_radius = nullptr;
    QSpinBox *m_brush = nullptr;
    QSpinBox *m_tolerance = nullptr;
    QComboBox *m_policy = nullptr;
    QCheckBox *m_light = nullptr;
    std::vector<QString> m_names;
};

} // namespace hm::widgets
