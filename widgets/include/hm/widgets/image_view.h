#pragma once

#include "hm/widgets/camera_frame.h"

#include <QImage>
#include <QString>
#include <QWidget>

namespace hm::widgets {

/// Shows a camera frame with its overlays, zoomable (wheel, Ctrl++ / Ctrl+-) and pannable (drag
/// with the middle or right button). Reports the image pixel under the mouse and what the left
/// button does on the image (u right, v down, (0,0) the centre of the top-left pixel); what a
/// click means (look there, classify, brush, erase, fill) is the window's tool.
class ImageView : public QWidget
{
    Q_OBJECT
public:
    explicit ImageView(QString caption, QWidget *parent = nullptr);

    void setResult(ProcessedFramePtr result);
    const ProcessedFramePtr &result() const { return m_result; }
    const QImage &image() const { return m_image; }
    void setOverlays(const Overlays &overlays);
    void setCaption(const QString &caption);
    /// Radius of the brush drawn around the cursor (image pixels); 0 hides it.
    void setBrushRadius(double radius_px);

    double zoom() const { return m_zoom; }
    void setZoom(double zoom, QPointF anchor_widget = {-1, -1});
    void zoomIn() { setZoom(m_zoom * 1.25); }
    void zoomOut() { setZoom(m_zoom / 1.25); }
    void fitToWindow();

    QPointF widgetToImage(const QPointF &widget) const;
    QPointF imageToWidget(const QPointF &image_px) const;
    QSize sizeHint() const override { return {480, 360}; }

signals:
    void pixelHovered(double u, double v);
    void pixelLeft();
    void leftPressed(QPointF image_px, Qt::KeyboardModifiers modifiers);
    void leftDragged(QPointF image_px);
    void leftReleased(QPointF image_px);
    /// Arrow keys: move the head by this much (rad), Shift for larger steps.
    void headNudged(double yaw_rad, double pitch_rad);

protected:
    void paintEvent(QPaintEvent *event) override;
    void mousePressEvent(QMouseEvent *event) override;
    void mouseMoveEvent(QMouseEvent *event) override;
    void mouseReleaseEvent(QMouseEvent *event) override;
    void wheelEvent(QWheelEvent *event) override;
    void keyPressEvent(QKeyEvent *event) override;
    void leaveEvent(QEvent *event) override;

private:
    double baseScale() const;
    double scale() const { return baseScale() * m_zoom; }
    QPointF origin() const;
    void paintOverlays(QPainter &p) const;
    void paintLandmarks(QPainter &p) const;

    QString m_caption;
    QImage m_image;
    ProcessedFramePtr m_result;
    Overlays m_overlays;
    double m_zoom = 1.0;
    QPointF m_pan; ///< widget pixels the image centre is moved from the widget centre
    bool m_panning = false;
    bool m_left_down = false;
    QPoint m_last_mouse;
    QPointF m_cursor_image{-1, -1};
    double m_brush_radius_px = 0.0;
};

} // namespace hm::widgets
