#pragma once

#include "hm/core/field_model.h"

#include <QWidget>

#include <optional>
#include <vector>

namespace hm::widgets {

/// A top view of the field (lines, circle, marks, goals) with robots drawn as arrows at their
/// placements: the chosen station, the radial-sweep spots, the advised stations (numbered).
/// A click on the field reports the field point (mm, field frame: x towards the opponent goal,
/// y to the left).
class FieldView : public QWidget
{
    Q_OBJECT
public:
    struct Marker {
        hm::Placement placement;
        QString label;
        QColor colour;
        bool bold = false;
    };

    explicit FieldView(QWidget *parent = nullptr);
    void setField(const hm::FieldModel *field);
    void setMarkers(std::vector<Marker> markers);
    QPointF fieldToWidget(const Eigen::Vector2d &field_mm) const;
    Eigen::Vector2d widgetToField(const QPointF &widget) const;
    QSize sizeHint() const override { return {520, 380}; }
    bool hasHeightForWidth() const override { return true; }
    int heightForWidth(int w) const override;

signals:
    void fieldClicked(double x_mm, double y_mm);

protected:
    void paintEvent(QPaintEvent *event) override;
    void mousePressEvent(QMouseEvent *event) override;

private:
    double scale() const;

    const hm::FieldModel *m_field = nullptr;
    std::vector<Marker> m_markers;
};

} // namespace hm::widgets
