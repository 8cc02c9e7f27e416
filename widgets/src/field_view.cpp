#include "hm/widgets/field_view.h"

#include <QMouseEvent>
#include <QPainter>
#include <QPainterPath>

#include <cmath>

namespace hm::widgets {

FieldView::FieldView(QWidget *parent) : QWidget(parent)
{
    setMinimumSize(300, 220);
    QSizePolicy p(QSizePolicy::Expanding, QSizePolicy::Expanding);
    p.setHeightForWidth(true);
    setSizePolicy(p);
}

void FieldView::setField(const hm::FieldModel *field)
{
    m_field = field;
    update();
}

void FieldView::setMarkers(std::vector<Marker> markers)
{
    m_markers = std::move(markers);
    update();
}

int FieldView::heightForWidth(int w) const
{
    if (!m_field)
        return w * 2 / 3;
    const double b = m_field->borderMm();
    return int(w * (m_field->widthMm() + 2 * b) / (m_field->lengthMm() + 2 * b));
}

double FieldView::scale() const
{
    if (!m_field)
        return 1.0;
    const double b = m_field->borderMm();
    return std::min(width() / (m_field->lengthMm() + 2 * b), height() / (m_field->widthMm() + 2 * b));
}

QPointF FieldView::fieldToWidget(const Eigen::Vector2d &f) const
{
    const double s = scale();
    return QPointF(width() / 2.0 + f.x() * s, height() / 2.0 - f.y() * s);
}

Eigen::Vector2d FieldView::widgetToField(const QPointF &w) const
{
    const double s = scale();
    return {(w.x() - width() / 2.0) / s, -(w.y() - height() / 2.0) / s};
}

void FieldView::paintEvent(QPaintEvent *)
{
    QPainter p(this);
    p.setRenderHint(QPainter::Antialiasing);
    p.fillRect(rect(), palette().window());
    if (!m_field)
        return;
    const double s = scale();
    const double b = m_field->borderMm();
    const QPointF tl = fieldToWidget({-m_field->lengthMm() / 2 - b, m_field->widthMm() / 2 + b});
    const QPointF br = fieldToWidget({m_field->lengthMm() / 2 + b, -m_field->widthMm() / 2 - b});
    p.fillRect(QRectF(tl, br), QColor(30, 120, 40));
    const QPen paint(Qt::white, std::max(1.5, m_field->lineWidthMm() * s));
    p.setPen(paint);
    for (const hm::FieldLine &l : m_field->lines())
        p.drawLine(fieldToWidget(l.a), fieldToWidget(l.b));
    p.setBrush(Qt::NoBrush);
    for (const hm::FieldCircle &c : m_field->circles())
        p.drawEllipse(fieldToWidget(c.centre), c.radius_mm * s, c.radius_mm * s);
    for (const hm::FieldMark &m : m_field->marks()) {
        const double h = m.size_mm / 2 * s;
        const QPointF c = fieldToWidget(m.centre);
        p.drawLine(c - QPointF(h, 0), c + QPointF(h, 0));
        p.drawLine(c - QPointF(0, h), c + QPointF(0, h));
    }
    for (const hm::Goal &g : m_field->goals()) {
        const QColor post(int(g.colour_bgr.z()), int(g.colour_bgr.y()), int(g.colour_bgr.x()));
        p.setPen(QPen(post.darker(130), 1));
        p.setBrush(post);
        const double r = std::max(3.0, g.post_diameter_mm / 2 * s);
        p.drawEllipse(fieldToWidget(g.left_post), r, r);
        p.drawEllipse(fieldToWidget(g.right_post), r, r);
    }
    // Robots: an arrow along the heading.
    for (const Marker &m : m_markers) {
        const QPointF at = fieldToWidget({m.placement.x_mm, m.placement.y_mm});
        const double len = std::max(14.0, 350 * s);
        const QPointF dir(std::cos(m.placement.heading_rad), -std::sin(m.placement.heading_rad));
        const QPointF side(-dir.y(), dir.x());
        QPainterPath arrow;
        arrow.moveTo(at + dir * len);
        arrow.lineTo(at - dir * (len * 0.4) + side * (len * 0.45));
        arrow.lineTo(at - dir * (len * 0.15));
        arrow.lineTo(at - dir * (len * 0.4) - side * (len * 0.45));
        arrow.closeSubpath();
        p.setPen(QPen(Qt::black, m.bold ? 2.0 : 1.0));
        p.setBrush(m.colour);
        p.drawPath(arrow);
        if (!m.label.isEmpty()) {
            QFont f = p.font();
            f.setBold(m.bold);
            p.setFont(f);
            const QRectF box = p.fontMetrics().boundingRect(m.label).translated((at + QPointF(8, -8)).toPoint());
            p.fillRect(box.adjusted(-2, -1, 2, 1), QColor(0, 0, 0, 150));
            p.setPen(Qt::white);
            p.drawText(box, Qt::AlignCenter, m.label);
        }
    }
}

void FieldView::mousePressEvent(QMouseEvent *event)
{
    if (event->button() != Qt::LeftButton || !m_field)
        return;
    const Eigen::Vector2d f = widgetToField(event->pos());
    emit fieldClicked(f.x(), f.y());
}

} // namespace hm::widgets
