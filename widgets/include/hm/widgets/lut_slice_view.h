#pragma once

#include "hm/core/colour_classes.h"
#include "hm/core/lut.h"

#include <QImage>
#include <QPoint>
#include <QPointer>
#include <QWidget>

#include <optional>
#include <vector>

class QLabel;
class QPainter;
class QSlider;

namespace hm::widgets {

class ColourTableDocument;
class LutSliceGrid;

/// A U-V slice of the colour lookup table at one Y, for seeing and editing the table itself: one
/// square per cell, U to the right, V up, each in its class's display colour; unknown cells show
/// their own (cell-centre) colour, dimmed, so the user sees which colours lie where. Left
/// click/drag assigns the current class to the cells under the mouse, right click/drag erases
/// them; a drag is one undo step of the document.
class LutSliceView : public QWidget
{
    Q_OBJECT
public:
    explicit LutSliceView(QWidget *parent = nullptr);
    ~LutSliceView() override;

    /// The table shown and edited; may be null. Not owned; a destroyed document is dropped.
    void setDocument(ColourTableDocument *doc);
    ColourTableDocument *document() const;

    hm::ClassId currentClass() const { return m_class; }
    /// The slice's Y in levels: the lowest level of its cell row (a multiple of the cell size).
    int yLevel() const { return m_y; }
    /// Cells along U and V (64 at 6 bits, 128 at 7); 0 without a document.
    int cellsPerAxis() const;

    /// The child that draws the cells and takes the mouse (objectName "lutSliceView").
    QWidget *gridWidget() const;
    /// Centre of a cell in gridWidget() coordinates (cell indices 0 .. cellsPerAxis()-1).
    QPoint cellCentreInGrid(int u_cell, int v_cell) const;
    /// The cell (x = U cell, y = V cell) under a gridWidget() point, if any.
    std::optional<QPoint> cellAtGridPoint(const QPoint &pos) const;

    QSize sizeHint() const override;
    QSize minimumSizeHint() const override { return {160, 200}; }

public slots:
    /// The class left clicks assign (an id the table does not have assigns nothing).
    void setCurrentClass(hm::ClassId id);
    /// Shows the slice holding Y level y_level (clamped to 0..255).
    void setY(int y_level);
    /// Moves the slice to c's Y and marks c's cell with a crosshair (the colour under the mouse in
    /// a camera image).
    void showColour(const hm::Yuv &c);
    void clearMarker();

signals:
    /// The cell under the mouse: its lowest levels (each a multiple of cellSizeLevels()) and class.
    void cellHovered(int y, int u, int v, hm::ClassId cls);
    /// The class clicks assign changed (setCurrentClass or a pick in the legend).
    void currentClassChanged(hm::ClassId id);

private:
    friend class LutSliceGrid;

    enum class Brush { None, Assign, Erase };

    // Called by the grid.
    void paintGrid(QPainter &p);
    void pressCell(const QPoint &pos, Qt::MouseButton button);
    void dragTo(const QPoint &pos);
    void releaseButton(Qt::MouseButton button);
    void hoverAt(const QPoint &pos);
    QString cellText(int u_cell, int v_cell) const;
    QString cellToolTip(int u_cell, int v_cell) const;

    /// Where the cells are drawn in the grid and the side of one cell, in pixels.
    QRectF cellArea() const;
    double cellSidePx() const;
    QRectF cellRect(int u_cell, int v_cell) const;

    void applyBrush(const std::vector<QPoint> &cells);
    void endBrush();
    void rebuildSlice();
    void updateLabels();
    void updateLegend();

    QPointer<ColourTableDocument> m_doc;
    LutSliceGrid *m_grid = nullptr;
    QSlider *m_slider = nullptr;
    QLabel *m_y_label = nullptr;
    QLabel *m_caption = nullptr;
    QLabel *m_status = nullptr;
    QLabel *m_legend = nullptr;

    hm::ClassId m_class = 1;
    int m_y = 128;
    QImage m_slice;  ///< one pixel per cell of the current slice, V up
    QImage m_scaled; ///< m_slice at screen size, rebuilt when stale or resized
    bool m_scaled_stale = true;
    std::optional<hm::Yuv> m_marker;
    std::optional<QPoint> m_hover;

    Brush m_brush = Brush::None;
    Qt::MouseButton m_brush_button = Qt::NoButton;
    bool m_stroke_open = false; ///< the document's stroke is begun lazily, at the first change
    std::optional<QPoint> m_last_cell;
};

} // namespace hm::widgets
