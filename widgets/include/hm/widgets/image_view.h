#pragma once

#include <QImage>
#include <QString>
#include <QWidget>

namespace hm::widgets {

/// Shows a camera image scaled to fit, keeping its aspect ratio, with a caption. Reports the image
/// pixel under the mouse (u right, v down, (0,0) the centre of the top-left pixel).
class ImageView : public QWidget
{
    Q_OBJECT
public:
    explicit ImageView(QString caption, QWidget *parent = nullptr);

    void setImage(const QImage &image);
    const QImage &image() const { return m_image; }
    QSize sizeHint() const override { return {480, 360}; }

signals:
    void pixelHovered(double u, double v);

protected:
    void paintEvent(QPaintEvent *event) override;
    void mouseMoveEvent(QMouseEvent *event) override;

private:
    QRectF imageRect() const;

    QString m_caption;
    QImage m_image;
};

} // namespace hm::widgets
