#include "hm/widgets/image_view.h"

#include <QMouseEvent>
#include <QPainter>

namespace hm::widgets {

ImageView::ImageView(QString caption, QWidget *parent) : QWidget(parent), m_caption(std::move(caption))
{
    setMouseTracking(true);
    setMinimumSize(160, 120);
}

void ImageView::setImage(const QImage &image)
{
    m_image = image;
    update();
}

QRectF ImageView::imageRect() const
{
    if (m_image.isNull())
        return {};
    const QSizeF s = QSizeF(m_image.size()).scaled(QSizeF(size()), Qt::KeepAspectRatio);
    return {QPointF((width() - s.width()) / 2, (height() - s.height()) / 2), s};
}

void ImageView::paintEvent(QPaintEvent *)
{
    QPainter p(this);
    p.fillRect(rect(), palette().window().color().darker(160));
    if (m_image.isNull()) {
        p.setPen(Qt::white);
        p.drawText(rect(), Qt::AlignCenter, m_caption + tr(": no image"));
        return;
    }
    p.setRenderHint(QPainter::SmoothPixmapTransform);
    const QRectF r = imageRect();
    p.drawImage(r, m_image);
    // Caption on a translucent strip so it reads on any image.
    const QRectF strip(r.left(), r.top(), r.width(), 22);
    p.fillRect(strip, QColor(0, 0, 0, 140));
    p.setPen(Qt::white);
    p.drawText(strip.adjusted(6, 0, -6, 0), Qt::AlignVCenter | Qt::AlignLeft, m_caption);
}

void ImageView::mouseMoveEvent(QMouseEvent *event)
{
    const QRectF r = imageRect();
    if (r.isEmpty() || !r.contains(event->pos()))
        return;
    const double u = (event->pos().x() - r.left()) * m_image.width() / r.width() - 0.5;
    const double v = (event->pos().y() - r.top()) * m_image.height() / r.height() - 0.5;
    emit pixelHovered(u, v);
}

} // namespace hm::widgets
