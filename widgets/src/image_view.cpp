#include "hm/widgets/image_view.h"

#include "hm/core/units.h"

#include <QKeyEvent>
#include <QMouseEvent>
#include <QPainter>
#include <QPainterPath>
#include <QWheelEvent>

#include <algorithm>
#include <cmath>

namespace hm::widgets {

namespace {

constexpr double kMinZoom = 0.25;
constexpr double kMaxZoom = 16.0;
constexpr double kNudgeRad = 0.5 * M_PI / 180.0; // arrow key: half a degree, Shift: five

QColor kindColour(hm::LandmarkKind kind)
{
    switch (kind) {
    case hm::LandmarkKind::GoalPost:
        return QColor(255, 220, 0);
    case hm::LandmarkKind::Ball:
        return QColor(255, 120, 0);
    case hm::LandmarkKind::FieldBorder:
        return QColor(0, 200, 255);
    case hm::LandmarkKind::LCorner:
        return QColor(255, 60, 60);
    }
    return Qt::white;
}

} // namespace

ImageView::ImageView(QString caption, QWidget *parent) : QWidget(parent), m_caption(std::move(caption))
{
    setMouseTracking(true);
    setMinimumSize(160, 120);
    setFocusPolicy(Qt::StrongFocus);
    setAttribute(Qt::WA_OpaquePaintEvent);
}

void ImageView::setResult(ProcessedFramePtr result)
{
    m_result = std::move(result);
    m_image = m_result && m_result->frame ? m_result->frame->image : QImage();
    update();
}

void ImageView::setOverlays(const Overlays &overlays)
{
    m_overlays = overlays;
    update();
}

void ImageView::setCaption(const QString &caption)
{
    m_caption = caption;
    update();
}

void ImageView::setBrushRadius(double radius_px)
{
    m_brush_radius_px = radius_px;
    update();
}

double ImageView::baseScale() const
{
    if (m_image.isNull())
        return 1.0;
    return std::min(double(width()) / m_image.width(), double(height()) / m_image.height());
}

QPointF ImageView::origin() const
{
    const double s = scale();
    return QPointF((width() - s * m_image.width()) / 2.0, (height() - s * m_image.height()) / 2.0) + m_pan;
}

QPointF ImageView::widgetToImage(const QPointF &widget) const
{
    const double s = scale();
    return (widget - origin()) / s - QPointF(0.5, 0.5);
}

QPointF ImageView::imageToWidget(const QPointF &image_px) const
{
    return origin() + (image_px + QPointF(0.5, 0.5)) * scale();
}

void ImageView::setZoom(double zoom, QPointF anchor_widget)
{
    zoom = std::clamp(zoom, kMinZoom, kMaxZoom);
    if (anchor_widget.x() < 0)
        anchor_widget = QPointF(width() / 2.0, height() / 2.0);
    const QPointF at = widgetToImage(anchor_widget);
    m_zoom = zoom;
    // Keep the image point under the anchor where it was.
    m_pan += anchor_widget - imageToWidget(at);
    update();
}

void ImageView::fitToWindow()
{
    m_zoom = 1.0;
    m_pan = {};
    update();
}

void ImageView::paintEvent(QPaintEvent *)
{
    QPainter p(this);
    p.fillRect(rect(), palette().window().color().darker(160));
    if (m_image.isNull()) {
        p.setPen(Qt::white);
        QString text = m_caption + tr(": no image");
        if (m_result && !m_result->error.isEmpty())
            text += "\n" + m_result->error;
        p.drawText(rect(), Qt::AlignCenter | Qt::TextWordWrap, text);
        return;
    }
    const double s = scale();
    const QRectF target(origin(), QSizeF(m_image.width() * s, m_image.height() * s));
    p.setRenderHint(QPainter::SmoothPixmapTransform, s < 2.0);
    p.drawImage(target, m_image);
    if (m_overlays.segmentation && m_result && !m_result->segmentation.isNull()) {
        p.setOpacity(0.65);
        p.drawImage(target, m_result->segmentation);
        p.setOpacity(1.0);
    }
    p.save();
    p.setClipRect(target);
    p.setRenderHint(QPainter::Antialiasing);
    paintOverlays(p);
    p.restore();

    if (m_brush_radius_px > 0 && m_cursor_image.x() >= 0) {
        p.setRenderHint(QPainter::Antialiasing);
        p.setPen(QPen(Qt::white, 1, Qt::DashLine));
        p.setBrush(Qt::NoBrush);
        const double r = m_brush_radius_px * s;
        p.drawEllipse(imageToWidget(m_cursor_image), r, r);
    }

    // Caption on a translucent strip so it reads on any image.
    QString caption = m_caption;
    if (m_result && m_result->frame) {
        const FrameMeta &m = m_result->frame->meta;
        caption += tr("   yaw %1°  pitch %2°").arg(hm::radToDeg(m.head.yaw_rad), 0, 'f', 1)
                       .arg(hm::radToDeg(m.head.pitch_rad), 0, 'f', 1);
        if (m.set_index >= 0)
            caption += tr("   frame %1").arg(m.set_index + 1);
        if (std::abs(m_zoom - 1.0) > 1e-6)
            caption += tr("   zoom %1×").arg(m_zoom, 0, 'f', 2);
    }
    const QRectF strip(0, 0, width(), 22);
    p.fillRect(strip, QColor(0, 0, 0, 150));
    p.setPen(Qt::white);
    p.drawText(strip.adjusted(6, 0, -6, 0), Qt::AlignVCenter | Qt::AlignLeft, caption);
    if (m_result && !m_result->error.isEmpty()) {
        const QRectF bar(0, height() - 22, width(), 22);
        p.fillRect(bar, QColor(150, 0, 0, 200));
        p.drawText(bar.adjusted(6, 0, -6, 0), Qt::AlignVCenter | Qt::AlignLeft, m_result->error);
    }
}

void ImageView::paintOverlays(QPainter &p) const
{
    if (!m_result)
        return;
    auto map = [this](double u, double v) { return imageToWidget(QPointF(u, v)); };
    if (m_overlays.field_model && m_result->field) {
        p.setPen(QPen(QColor(255, 0, 255, 220), 2));
        for (const QPolygonF &line : m_result->field->lines) {
            QPolygonF mapped;
            for (const QPointF &q : line)
                mapped << map(q.x(), q.y());
            p.drawPolyline(mapped);
        }
    }
    if (m_overlays.blobs) {
        p.setBrush(Qt::NoBrush);
        for (const hm::Blob &b : m_result->blobs) {
            if (b.area_px < 30)
                continue;
            p.setPen(QPen(QColor(255, 255, 255, 160), 1));
            p.drawRect(QRectF(map(b.min_u - 0.5, b.min_v - 0.5), map(b.max_u + 0.5, b.max_v + 0.5)));
        }
    }
    if (m_overlays.lines) {
        p.setPen(QPen(QColor(0, 255, 255), 1.5));
        for (const hm::LineCrossingPx &c : m_result->line_points) {
            const QPointF q = map(c.u_px, c.v_px);
            p.drawLine(q - QPointF(3, 0), q + QPointF(3, 0));
            p.drawLine(q - QPointF(0, 3), q + QPointF(0, 3));
        }
        for (const hm::DetectedJunction &j : m_result->junctions) {
            const QColor c = j.type == hm::JunctionType::L ? QColor(255, 40, 40)
                             : j.type == hm::JunctionType::T ? QColor(60, 120, 255)
                                                             : QColor(255, 0, 255);
            p.setPen(QPen(QColor(60, 255, 60), 1.5));
            for (const hm::JunctionArm &a : j.arms)
                if (!a.points_px.empty())
                    p.drawLine(map(j.pixel.x(), j.pixel.y()), map(a.points_px.back().x(), a.points_px.back().y()));
            p.setPen(QPen(c, 2.5));
            p.drawEllipse(map(j.pixel.x(), j.pixel.y()), 6, 6);
            p.drawText(map(j.pixel.x(), j.pixel.y()) + QPointF(8, -8), QString::fromStdString(hm::toString(j.type)));
        }
    }
    if (m_overlays.landmarks && m_result->landmarks)
        paintLandmarks(p);
}

void ImageView::paintLandmarks(QPainter &p) const
{
    const hm::Landmarks &lm = *m_result->landmarks;
    auto map = [this](double u, double v) { return imageToWidget(QPointF(u, v)); };
    if (lm.horizon && !lm.horizon->points().empty()) {
        p.setPen(QPen(QColor(255, 255, 255, 180), 1.5, Qt::DashLine));
        QPolygonF poly;
        for (const Eigen::Vector2d &q : lm.horizon->points())
            poly << map(q.x(), q.y());
        p.drawPolyline(poly);
    }
    QFont small = p.font();
    small.setPointSizeF(std::max(7.0, small.pointSizeF() - 1.5));
    p.setFont(small);
    // Rejected first, so the accepted are drawn over them. Speckle (a few pixels of a class on a
    // wall) makes many tiny rejected blobs: they get their box but no label, and at most
    // kMaxRejectedLabels labels are written, so that the reasons stay readable.
    constexpr int kMaxRejectedLabels = 24;
    constexpr int kMinLabelledBlobPx = 64;
    int rejected_labels = 0;
    for (int pass = 0; pass < 2; ++pass) {
        for (const hm::LandmarkCandidate &c : lm.candidates) {
            if (c.accepted != (pass == 1))
                continue;
            const bool blob = c.kind == hm::LandmarkKind::GoalPost || c.kind == hm::LandmarkKind::Ball;
            const bool tiny = blob && (c.max_u - c.min_u + 1) * (c.max_v - c.min_v + 1) < kMinLabelledBlobPx;
            const bool labelled = c.accepted || (!tiny && rejected_labels < kMaxRejectedLabels);
            rejected_labels += !c.accepted && labelled;
            const QColor colour = c.accepted ? kindColour(c.kind) : QColor(170, 170, 170, 200);
            p.setPen(QPen(colour, c.accepted ? 2.5 : 1.0, c.accepted ? Qt::SolidLine : Qt::DotLine));
            p.setBrush(Qt::NoBrush);
            QPointF label;
            switch (c.kind) {
            case hm::LandmarkKind::GoalPost:
            case hm::LandmarkKind::Ball: {
                const QRectF r(map(c.min_u - 0.5, c.min_v - 0.5), map(c.max_u + 0.5, c.max_v + 0.5));
                if (c.kind == hm::LandmarkKind::Ball)
                    p.drawEllipse(r);
                else
                    p.drawRect(r);
                label = r.bottomLeft() + QPointF(0, 12);
                break;
            }
            case hm::LandmarkKind::FieldBorder:
            case hm::LandmarkKind::LCorner: {
                const QPointF at = map(c.pixel.x(), c.pixel.y());
                for (const Eigen::Vector2d &e : c.ends)
                    p.drawLine(c.kind == hm::LandmarkKind::LCorner ? at : map(c.ends.front().x(), c.ends.front().y()),
                               map(e.x(), e.y()));
                if (c.kind == hm::LandmarkKind::LCorner)
                    p.drawEllipse(at, 5, 5);
                label = at + QPointF(6, 14);
                break;
            }
            }
            if (!labelled)
                continue;
            const QString text = c.accepted ? QString::fromStdString(c.profile)
                                            : QString::fromStdString(c.profile + ": " + c.reason);
            // Inside the view, whatever the box touches.
            const QRect extent = p.fontMetrics().boundingRect(text);
            label.setX(std::clamp(label.x(), 2.0, std::max(2.0, width() - extent.width() - 4.0)));
            label.setY(std::clamp(label.y(), 38.0, height() - 6.0));
            const QRectF box = extent.translated(label.toPoint()).adjusted(-2, -1, 2, 1);
            p.fillRect(box, QColor(0, 0, 0, c.accepted ? 170 : 110));
            p.setPen(colour);
            p.drawText(label, text);
        }
    }
}

void ImageView::mousePressEvent(QMouseEvent *event)
{
    m_last_mouse = event->pos();
    if (event->button() == Qt::MiddleButton || event->button() == Qt::RightButton) {
        m_panning = true;
        setCursor(Qt::ClosedHandCursor);
        return;
    }
    if (event->button() == Qt::LeftButton && !m_image.isNull()) {
        m_left_down = true;
        emit leftPressed(widgetToImage(event->pos()), event->modifiers());
    }
}

void ImageView::mouseMoveEvent(QMouseEvent *event)
{
    if (m_panning) {
        m_pan += event->pos() - m_last_mouse;
        m_last_mouse = event->pos();
        update();
        return;
    }
    if (m_image.isNull())
        return;
    const QPointF px = widgetToImage(event->pos());
    const bool inside = px.x() >= -0.5 && px.y() >= -0.5 && px.x() < m_image.width() - 0.5 &&
                        px.y() < m_image.height() - 0.5;
    m_cursor_image = inside ? px : QPointF(-1, -1);
    if (m_brush_radius_px > 0)
        update();
    if (inside)
        emit pixelHovered(px.x(), px.y());
    else
        emit pixelLeft();
    if (m_left_down)
        emit leftDragged(px);
}

void ImageView::mouseReleaseEvent(QMouseEvent *event)
{
    if (m_panning && (event->button() == Qt::MiddleButton || event->button() == Qt::RightButton)) {
        m_panning = false;
        unsetCursor();
        return;
    }
    if (event->button() == Qt::LeftButton && m_left_down) {
        m_left_down = false;
        emit leftReleased(widgetToImage(event->pos()));
    }
}

void ImageView::wheelEvent(QWheelEvent *event)
{
    const double steps = event->angleDelta().y() / 120.0;
    if (steps != 0.0)
        setZoom(m_zoom * std::pow(1.25, steps), event->position());
    event->accept();
}

void ImageView::keyPressEvent(QKeyEvent *event)
{
    const double step = (event->modifiers() & Qt::ShiftModifier) ? 10 * kNudgeRad : kNudgeRad;
    switch (event->key()) {
    case Qt::Key_Left:
        emit headNudged(step, 0.0); // positive yaw turns left
        return;
    case Qt::Key_Right:
        emit headNudged(-step, 0.0);
        return;
    case Qt::Key_Up:
        emit headNudged(0.0, -step); // positive pitch looks down
        return;
    case Qt::Key_Down:
        emit headNudged(0.0, step);
        return;
    default:
        QWidget::keyPressEvent(event);
    }
}

void ImageView::leaveEvent(QEvent *event)
{
    m_cursor_image = {-1, -1};
    emit pixelLeft();
    update();
    QWidget::leaveEvent(event);
}

} // namespace hm::widgets
