#include "hm/widgets/lut_slice_view.h"

#include "hm/core/lut_commands.h"
#include "hm/widgets/colour_table_document.h"

#include <QEvent>
#include <QHBoxLayout>
#include <QHelpEvent>
#include <QLabel>
#include <QMouseEvent>
#include <QPainter>
#include <QSignalBlocker>
#include <QSlider>
#include <QToolTip>
#include <QVBoxLayout>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <memory>

namespace hm::widgets {

namespace {

// Room around the cells for the tick labels (left: V, bottom: U), in pixels.
constexpr int kMarginLeft = 28;
constexpr int kMarginRight = 8;
constexpr int kMarginTop = 6;
constexpr int kMarginBottom = 18;
// Grid geometry without a document: a 6-bit table's.
constexpr int kDefaultCells = 64;

// An unknown cell's own colour (BT.601 full range, the inverse of yuvFromBgr), dimmed so that
// assigned cells stand out; colours no RGB camera produces (far out of gamut) are dimmed more, so
// the reachable region of the slice is visible too.
QRgb unknownCellColour(const hm::Yuv &c)
{
    const double y = c.y, u = c.u - 128.0, v = c.v - 128.0;
    const double rgb[3] = {y + 1.402 * v, y - 0.344136 * u - 0.714136 * v, y + 1.772 * u};
    bool outside = false;
    int out[3];
    for (int i = 0; i < 3; ++i) {
        outside = outside || rgb[i] < -16.0 || rgb[i] > 271.0;
        out[i] = int(std::lround(std::clamp(rgb[i], 0.0, 255.0)));
    }
    const double dim = outside ? 0.3 : 0.7;
    return qRgb(int(out[0] * dim), int(out[1] * dim), int(out[2] * dim));
}

QColor classColour(const hm::ColourClasses &classes, hm::ClassId id)
{
    if (id >= classes.size())
        return Qt::magenta; // cannot happen through the commands; visible if it does
    const hm::ColourClass &c = classes.at(id);
    return QColor(c.display_r, c.display_g, c.display_b);
}

// The cells on the line from a to b, without a (a drag's move events skip cells when fast).
std::vector<QPoint> cellsOnLine(QPoint a, QPoint b)
{
    std::vector<QPoint> out;
    const int dx = std::abs(b.x() - a.x()), dy = -std::abs(b.y() - a.y());
    const int sx = a.x() < b.x() ? 1 : -1, sy = a.y() < b.y() ? 1 : -1;
    int err = dx + dy;
    while (a != b) {
        const int e2 = 2 * err;
        if (e2 >= dy) {
            err += dy;
            a.rx() += sx;
        }
        if (e2 <= dx) {
            err += dx;
            a.ry() += sy;
        }
        out.push_back(a);
    }
    return out;
}

} // namespace

/// The area that draws the cells and takes the mouse; the view does the work.
class LutSliceGrid : public QWidget
{
public:
    explicit LutSliceGrid(LutSliceView *view) : QWidget(view), m_view(view)
    {
        setObjectName(QStringLiteral("lutSliceView"));
        setMouseTracking(true);
        setSizePolicy(QSizePolicy::Expanding, QSizePolicy::Expanding);
        setCursor(Qt::CrossCursor);
        // Right drags erase: no context menu here, nor the parent's (a dock's).
        setContextMenuPolicy(Qt::PreventContextMenu);
    }
    QSize sizeHint() const override
    {
        return {256 + kMarginLeft + kMarginRight, 256 + kMarginTop + kMarginBottom};
    }
    QSize minimumSizeHint() const override
    {
        return {kDefaultCells + kMarginLeft + kMarginRight,
                kDefaultCells + kMarginTop + kMarginBottom};
    }

protected:
    void paintEvent(QPaintEvent *) override
    {
        QPainter p(this);
        m_view->paintGrid(p);
    }
    void mousePressEvent(QMouseEvent *e) override { m_view->pressCell(e->pos(), e->button()); }
    void mouseMoveEvent(QMouseEvent *e) override { m_view->dragTo(e->pos()); }
    void mouseReleaseEvent(QMouseEvent *e) override { m_view->releaseButton(e->button()); }
    void leaveEvent(QEvent *) override
    {
        m_view->m_hover.reset();
        m_view->updateLabels();
        update();
    }
    bool event(QEvent *e) override
    {
        if (e->type() == QEvent::ToolTip) {
            auto *help = static_cast<QHelpEvent *>(e);
            if (auto cell = m_view->cellAtGridPoint(help->pos()))
                QToolTip::showText(help->globalPos(), m_view->cellToolTip(cell->x(), cell->y()),
                                   this);
            else
                QToolTip::hideText();
            return true;
        }
        return QWidget::event(e);
    }

private:
    LutSliceView *m_view;
};

LutSliceView::LutSliceView(QWidget *parent) : QWidget(parent)
{
    // Lets queued connections and QSignalSpy carry the class id by its typedef's name.
    qRegisterMetaType<hm::ClassId>("hm::ClassId");

    // Caption and legend in a smaller font: the cells get the room.
    QFont small = font();
    small.setPointSizeF(font().pointSizeF() * 0.85);
    m_caption = new QLabel(this);
    m_caption->setFont(small);
    m_caption->setSizePolicy(QSizePolicy::Ignored, QSizePolicy::Preferred);
    m_grid = new LutSliceGrid(this);

    m_y_label = new QLabel(this);
    m_y_label->setMinimumWidth(
        m_y_label->fontMetrics().horizontalAdvance(QStringLiteral("Y 255 ")));
    m_slider = new QSlider(Qt::Horizontal, this);
    m_slider->setObjectName(QStringLiteral("lutSliceY"));
    m_slider->setRange(0, 255);
    m_slider->setValue(m_y);
    m_slider->setSingleStep(4); // a 6-bit cell; setDocument sets the table's
    m_slider->setPageStep(16);
    m_slider->setToolTip(tr("Y of the slice shown"));
    connect(m_slider, &QSlider::valueChanged, this, [this](int value) { setY(value); });

    m_status = new QLabel(this);
    m_status->setObjectName(QStringLiteral("lutSliceStatus"));
    m_status->setSizePolicy(QSizePolicy::Ignored, QSizePolicy::Preferred);
    m_legend = new QLabel(this);
    m_legend->setFont(small);
    m_legend->setWordWrap(true);
    m_legend->setTextFormat(Qt::RichText);
    m_legend->setTextInteractionFlags(Qt::LinksAccessibleByMouse);
    m_legend->setToolTip(tr("Click a class to paint it"));
    connect(m_legend, &QLabel::linkActivated, this, [this](const QString &link) {
        bool ok = false;
        const int id = link.toInt(&ok);
        if (ok && id >= 0 && id < 256)
            setCurrentClass(hm::ClassId(id));
    });

    auto *y_row = new QHBoxLayout;
    y_row->addWidget(m_y_label);
    y_row->addWidget(m_slider, 1);

    auto *layout = new QVBoxLayout(this);
    layout->setContentsMargins(4, 4, 4, 4);
    layout->setSpacing(3);
    layout->addWidget(m_caption);
    layout->addWidget(m_grid, 1);
    layout->addLayout(y_row);
    layout->addWidget(m_status);
    layout->addWidget(m_legend);

    rebuildSlice();
    updateLabels();
    updateLegend();
}

LutSliceView::~LutSliceView()
{
    endBrush(); // never leave the document's stroke open
}

void LutSliceView::setDocument(ColourTableDocument *doc)
{
    if (doc == m_doc)
        return;
    endBrush();
    if (m_doc)
        disconnect(m_doc, nullptr, this, nullptr);
    m_doc = doc;
    m_hover.reset();
    if (m_doc) {
        connect(m_doc, &ColourTableDocument::tableChanged, this, [this] {
            rebuildSlice();
            updateLabels();
            m_grid->update();
        });
        // The pointer is already null when destroyed() arrives; drop the drag and show nothing.
        connect(m_doc, &QObject::destroyed, this, [this] {
            m_stroke_open = false;
            m_brush = Brush::None;
            m_last_cell.reset();
            m_hover.reset();
            rebuildSlice();
            updateLabels();
            updateLegend();
            m_grid->update();
        });
        // Another table may have other bits per channel: re-snap Y to its cells.
        const int s = m_doc->lut().shift();
        m_y = (m_y >> s) << s;
        const QSignalBlocker block(m_slider);
        m_slider->setValue(m_y);
        m_slider->setSingleStep(m_doc->lut().cellSizeLevels());
        m_slider->setPageStep(4 * m_doc->lut().cellSizeLevels());
    }
    rebuildSlice();
    updateLabels();
    updateLegend();
    m_grid->update();
}

ColourTableDocument *LutSliceView::document() const
{
    return m_doc;
}

QSize LutSliceView::sizeHint() const
{
    // The layout's: the grid's 4-pixel cells at 6 bits plus the labels.
    return QWidget::sizeHint().expandedTo(QSize(300, 340));
}

int LutSliceView::cellsPerAxis() const
{
    return m_doc ? m_doc->lut().cellsPerAxis() : 0;
}

QWidget *LutSliceView::gridWidget() const
{
    return m_grid;
}

void LutSliceView::setCurrentClass(hm::ClassId id)
{
    if (id == m_class)
        return;
    m_class = id;
    updateLabels();
    updateLegend();
    emit currentClassChanged(id);
}

void LutSliceView::setY(int y_level)
{
    const int s = m_doc ? m_doc->lut().shift() : 2;
    const int y = (std::clamp(y_level, 0, 255) >> s) << s;
    if (m_slider->value() != y) {
        // Snaps the handle to the slice's cell without coming back here.
        const QSignalBlocker block(m_slider);
        m_slider->setValue(y);
    }
    if (y == m_y)
        return;
    m_y = y;
    rebuildSlice();
    updateLabels();
    m_grid->update();
    if (m_hover && m_doc) {
        const hm::ColourLut &lut = m_doc->lut();
        const int cs = lut.cellSizeLevels();
        emit cellHovered(m_y, m_hover->x() * cs, m_hover->y() * cs,
                         lut.cell(lut.cellIndexOfCell(m_y >> s, m_hover->x(), m_hover->y())));
    }
}

void LutSliceView::showColour(const hm::Yuv &c)
{
    m_marker = c;
    setY(c.y);
    updateLabels();
    m_grid->update();
}

void LutSliceView::clearMarker()
{
    if (!m_marker)
        return;
    m_marker.reset();
    updateLabels();
    m_grid->update();
}

QRectF LutSliceView::cellArea() const
{
    const int n = m_doc ? cellsPerAxis() : kDefaultCells;
    const int w = m_grid->width() - kMarginLeft - kMarginRight;
    const int h = m_grid->height() - kMarginTop - kMarginBottom;
    const int side = std::max(1, std::min(w, h));
    // Whole pixels per cell, so that every cell is the same square, unless that wastes much of
    // the room (2 px instead of 2.9); then cells differ by a pixel, still square on average.
    const double exact = double(side) / n;
    const double whole = std::floor(exact);
    const double cs = whole >= 1.0 && whole / exact >= 0.85 ? whole : exact;
    const double extent = cs * n;
    const double x0 = kMarginLeft + std::floor((w - extent) / 2);
    const double y0 = kMarginTop + std::floor((h - extent) / 2);
    return QRectF(x0, y0, extent, extent);
}

double LutSliceView::cellSidePx() const
{
    const int n = m_doc ? cellsPerAxis() : kDefaultCells;
    return cellArea().width() / n;
}

namespace {

// First pixel of cell k along an axis: the pixels whose centres lie in [k cs, (k+1) cs) from the
// origin belong to cell k (the rule cellAtGridPoint inverts).
int cellEdgePx(double origin, double cs, int k)
{
    return int(std::ceil(origin + k * cs - 0.5));
}

} // namespace

QRectF LutSliceView::cellRect(int u_cell, int v_cell) const
{
    const int n = m_doc ? cellsPerAxis() : kDefaultCells;
    const QRectF area = cellArea();
    const double cs = area.width() / n;
    // V up: the top row is the highest V.
    const int row = n - 1 - v_cell;
    const int left = cellEdgePx(area.left(), cs, u_cell),
              right = cellEdgePx(area.left(), cs, u_cell + 1);
    const int top = cellEdgePx(area.top(), cs, row), bottom = cellEdgePx(area.top(), cs, row + 1);
    return QRectF(left, top, right - left, bottom - top);
}

QPoint LutSliceView::cellCentreInGrid(int u_cell, int v_cell) const
{
    // The middle pixel of the cell's pixels.
    const QRectF r = cellRect(u_cell, v_cell);
    return QPoint(int(r.left()) + std::max(0, int(r.width()) - 1) / 2,
                  int(r.top()) + std::max(0, int(r.height()) - 1) / 2);
}

std::optional<QPoint> LutSliceView::cellAtGridPoint(const QPoint &pos) const
{
    if (!m_doc)
        return std::nullopt;
    const int n = cellsPerAxis();
    const QRectF area = cellArea();
    const double cs = area.width() / n;
    // The pixel's centre decides which cell it belongs to.
    const int u = int(std::floor((pos.x() + 0.5 - area.left()) / cs));
    const int row = int(std::floor((pos.y() + 0.5 - area.top()) / cs));
    if (u < 0 || u >= n || row < 0 || row >= n)
        return std::nullopt;
    return QPoint(u, n - 1 - row);
}

QString LutSliceView::cellText(int u_cell, int v_cell) const
{
    if (!m_doc)
        return {};
    const hm::ColourLut &lut = m_doc->lut();
    const int cs = lut.cellSizeLevels();
    const hm::ClassId cls = lut.cell(lut.cellIndexOfCell(m_y >> lut.shift(), u_cell, v_cell));
    const QString name = cls < lut.classes().size()
                             ? QString::fromStdString(lut.classes().at(cls).name)
                             : QStringLiteral("#%1").arg(int(cls));
    return tr("Y %1 U %2 V %3: %4").arg(m_y).arg(u_cell * cs).arg(v_cell * cs).arg(name);
}

QString LutSliceView::cellToolTip(int u_cell, int v_cell) const
{
    if (!m_doc)
        return {};
    const hm::ColourLut &lut = m_doc->lut();
    const std::size_t index = lut.cellIndexOfCell(m_y >> lut.shift(), u_cell, v_cell);
    if (lut.cell(index) != hm::kUnknownClass)
        return cellText(u_cell, v_cell);
    return tr("%1 (drawn in its own colour, dimmed)").arg(cellText(u_cell, v_cell));
}

void LutSliceView::rebuildSlice()
{
    if (!m_doc) {
        m_slice = QImage();
        m_scaled = QImage();
        return;
    }
    const hm::ColourLut &lut = m_doc->lut();
    const int n = lut.cellsPerAxis();
    const int cy = m_y >> lut.shift();
    if (m_slice.width() != n)
        m_slice = QImage(n, n, QImage::Format_RGB32);
    // The class colours once per rebuild rather than per cell.
    std::vector<QRgb> colours(std::size_t(lut.classes().size()));
    for (int i = 0; i < lut.classes().size(); ++i)
        colours[std::size_t(i)] = classColour(lut.classes(), hm::ClassId(i)).rgb();
    for (int v = 0; v < n; ++v) {
        auto *row = reinterpret_cast<QRgb *>(m_slice.scanLine(n - 1 - v));
        for (int u = 0; u < n; ++u) {
            const std::size_t index = lut.cellIndexOfCell(cy, u, v);
            const hm::ClassId cls = lut.cell(index);
            if (cls == hm::kUnknownClass)
                row[u] = unknownCellColour(lut.cellCentre(index));
            else
                row[u] = cls < colours.size() ? colours[cls] : QColor(Qt::magenta).rgb();
        }
    }
    m_scaled_stale = true;
}

void LutSliceView::paintGrid(QPainter &p)
{
    p.fillRect(m_grid->rect(), palette().window());
    if (!m_doc) {
        p.setPen(palette().color(QPalette::Disabled, QPalette::WindowText));
        p.drawText(m_grid->rect(), Qt::AlignCenter, tr("No colour table"));
        return;
    }
    const QRectF area = cellArea();
    const double cs = cellSidePx();
    const int n = cellsPerAxis();
    // The slice at screen size, each pixel taking the cell cellAtGridPoint gives it, so what is
    // drawn under the mouse is exactly what a click edits (a scaled drawImage may round otherwise).
    const int x0 = cellEdgePx(area.left(), cs, 0), y0 = cellEdgePx(area.top(), cs, 0);
    const QSize size(cellEdgePx(area.left(), cs, n) - x0, cellEdgePx(area.top(), cs, n) - y0);
    if (m_scaled.size() != size || m_scaled_stale) {
        m_scaled = QImage(size, QImage::Format_RGB32);
        std::vector<int> column(std::size_t(size.width()));
        for (int x = 0; x < size.width(); ++x)
            column[std::size_t(x)] =
                std::clamp(int(std::floor((x0 + x + 0.5 - area.left()) / cs)), 0, n - 1);
        for (int y = 0; y < size.height(); ++y) {
            const int row = std::clamp(int(std::floor((y0 + y + 0.5 - area.top()) / cs)), 0, n - 1);
            const auto *src = reinterpret_cast<const QRgb *>(m_slice.constScanLine(row));
            auto *dst = reinterpret_cast<QRgb *>(m_scaled.scanLine(y));
            for (int x = 0; x < size.width(); ++x)
                dst[x] = src[column[std::size_t(x)]];
        }
        m_scaled_stale = false;
    }
    p.drawImage(QPoint(x0, y0), m_scaled);

    // Ticks every 64 levels, with their levels.
    QFont small = p.font();
    small.setPointSizeF(std::max(6.0, small.pointSizeF() * 0.8));
    p.setFont(small);
    p.setPen(palette().color(QPalette::WindowText));
    const QFontMetrics fm(small);
    // Every 64 levels where the labels fit side by side, else every 128.
    const int step = area.width() / 4 >= fm.horizontalAdvance(QStringLiteral("255")) + 6 ? 64 : 128;
    for (int level = 0; level <= 256; level += step) {
        const double x = area.left() + area.width() * level / 256.0;
        const double y = area.bottom() - area.height() * level / 256.0;
        const QString text = QString::number(std::min(level, 255));
        p.drawLine(QPointF(x, area.bottom()), QPointF(x, area.bottom() + 3));
        p.drawLine(QPointF(area.left() - 3, y), QPointF(area.left(), y));
        const int tw = fm.horizontalAdvance(text);
        const double tx = level == 0 ? x : (level == 256 ? x - tw : x - tw / 2.0);
        p.drawText(QPointF(tx, area.bottom() + 4 + fm.ascent()), text);
        const double ty = level == 0 ? y : (level == 256 ? y + fm.ascent() : y + fm.ascent() / 2.0);
        p.drawText(QPointF(area.left() - 5 - tw, ty), text);
    }

    // The hovered cell, outlined black and white so it shows on any colour.
    if (m_hover) {
        const QRectF r = cellRect(m_hover->x(), m_hover->y()).adjusted(-1, -1, 1, 1);
        p.setBrush(Qt::NoBrush);
        p.setPen(QPen(Qt::black, 1));
        p.drawRect(r.adjusted(-1, -1, 1, 1));
        p.setPen(QPen(Qt::white, 1));
        p.drawRect(r);
    }

    // The marked colour: a box and four arms; dashed when it lies on another slice.
    if (m_marker) {
        const hm::ColourLut &lut = m_doc->lut();
        const int s = lut.shift();
        const bool here = (m_marker->y >> s) == (m_y >> s);
        const QRectF cell = cellRect(m_marker->u >> s, m_marker->v >> s);
        const double half = std::max(4.0, cs / 2 + 2);
        const QRectF box(cell.center() - QPointF(half, half), QSizeF(2 * half, 2 * half));
        const double arm = std::max(8.0, 2 * cs);
        const QPointF c = box.center();
        const QLineF arms[4] = {{box.left() - arm, c.y(), box.left(), c.y()},
                                {box.right(), c.y(), box.right() + arm, c.y()},
                                {c.x(), box.top() - arm, c.x(), box.top()},
                                {c.x(), box.bottom(), c.x(), box.bottom() + arm}};
        p.setRenderHint(QPainter::Antialiasing, false);
        p.setBrush(Qt::NoBrush);
        for (int pass = 0; pass < 2; ++pass) {
            QPen pen(pass == 0 ? Qt::black : Qt::white, pass == 0 ? 3 : 1);
            if (!here && pass == 1)
                pen.setStyle(Qt::DashLine);
            p.setPen(pen);
            p.drawRect(box);
            p.drawLines(arms, 4);
        }
    }
}

void LutSliceView::pressCell(const QPoint &pos, Qt::MouseButton button)
{
    hoverAt(pos);
    if (!m_doc || m_brush != Brush::None)
        return; // a second button during a drag changes nothing
    if (button == Qt::LeftButton)
        m_brush = Brush::Assign;
    else if (button == Qt::RightButton)
        m_brush = Brush::Erase;
    else
        return;
    m_brush_button = button;
    m_last_cell = cellAtGridPoint(pos);
    if (m_last_cell)
        applyBrush({*m_last_cell});
}

void LutSliceView::dragTo(const QPoint &pos)
{
    hoverAt(pos);
    if (m_brush == Brush::None)
        return;
    const std::optional<QPoint> cell = cellAtGridPoint(pos);
    if (!cell) {
        m_last_cell.reset(); // outside the grid: the stroke resumes where the mouse comes back
        return;
    }
    if (m_last_cell == cell)
        return;
    applyBrush(m_last_cell ? cellsOnLine(*m_last_cell, *cell) : std::vector<QPoint>{*cell});
    m_last_cell = cell;
}

void LutSliceView::releaseButton(Qt::MouseButton button)
{
    if (m_brush != Brush::None && button == m_brush_button)
        endBrush();
}

void LutSliceView::hoverAt(const QPoint &pos)
{
    const std::optional<QPoint> cell = cellAtGridPoint(pos);
    if (cell == m_hover)
        return;
    m_hover = cell;
    updateLabels();
    m_grid->update();
    if (m_hover && m_doc) {
        const hm::ColourLut &lut = m_doc->lut();
        const int cs = lut.cellSizeLevels();
        emit cellHovered(
            m_y, m_hover->x() * cs, m_hover->y() * cs,
            lut.cell(lut.cellIndexOfCell(m_y >> lut.shift(), m_hover->x(), m_hover->y())));
    }
}

void LutSliceView::applyBrush(const std::vector<QPoint> &cells)
{
    if (!m_doc || m_brush == Brush::None)
        return;
    const hm::ColourLut &lut = m_doc->lut();
    if (m_brush == Brush::Assign && m_class >= lut.classes().size())
        return;
    const int cy = m_y >> lut.shift();
    const hm::ClassId target = m_brush == Brush::Assign ? m_class : hm::kUnknownClass;
    // Cell-centre colours with radius 0 change exactly these cells (forCellsNear takes the
    // colour's own cell only); cells that already hold the target are left out.
    std::vector<hm::Yuv> colours;
    for (const QPoint &c : cells) {
        const std::size_t index = lut.cellIndexOfCell(cy, c.x(), c.y());
        if (lut.cell(index) != target)
            colours.push_back(lut.cellCentre(index));
    }
    if (colours.empty())
        return;
    // The stroke is opened at its first change, so a click that changes nothing leaves no empty
    // undo step; inside someone else's open stroke the commands join that one.
    if (!m_stroke_open && !m_doc->inStroke()) {
        m_doc->beginStroke(m_brush == Brush::Assign
                               ? tr("paint %1 in the table")
                                     .arg(QString::fromStdString(lut.classes().at(m_class).name))
                               : tr("erase in the table"));
        m_stroke_open = true;
    }
    hm::ColourLut &table = m_doc->commandTarget();
    if (m_brush == Brush::Assign)
        m_doc->push(
            std::make_unique<hm::AssignColoursCommand>(table, std::move(colours), m_class, 0.0));
    else
        m_doc->push(std::make_unique<hm::EraseColoursCommand>(table, std::move(colours), 0.0));
}

void LutSliceView::endBrush()
{
    if (m_stroke_open && m_doc)
        m_doc->endStroke();
    m_stroke_open = false;
    m_brush = Brush::None;
    m_brush_button = Qt::NoButton;
    m_last_cell.reset();
}

void LutSliceView::updateLabels()
{
    m_y_label->setText(tr("Y %1").arg(m_y));
    if (!m_doc) {
        m_caption->setText(tr("U \u2192 right, V \u2191 up"));
        m_status->setText(tr("No colour table"));
        return;
    }
    const hm::ColourLut &lut = m_doc->lut();
    const int n = lut.cellsPerAxis();
    m_caption->setText(tr("U \u2192 right, V \u2191 up \u00b7 %1\u00d7%1 cells of %2 levels")
                           .arg(n)
                           .arg(lut.cellSizeLevels()));
    m_caption->setToolTip(tr("Each square is one cell of the table at Y %1\u2013%2, in its class's "
                             "colour; unknown cells show their own colour, dimmed (darker still "
                             "where no camera colour lies).")
                              .arg(m_y)
                              .arg(m_y + lut.cellSizeLevels() - 1));
    if (m_hover) {
        m_status->setText(cellText(m_hover->x(), m_hover->y()));
    } else if (m_marker) {
        const hm::ClassId cls = lut.classify(*m_marker);
        const QString name = cls < lut.classes().size()
                                 ? QString::fromStdString(lut.classes().at(cls).name)
                                 : QStringLiteral("#%1").arg(int(cls));
        m_status->setText(tr("Marked Y %1 U %2 V %3: %4")
                              .arg(m_marker->y)
                              .arg(m_marker->u)
                              .arg(m_marker->v)
                              .arg(name));
    } else {
        const QString name = m_class < lut.classes().size()
                                 ? QString::fromStdString(lut.classes().at(m_class).name)
                                 : QStringLiteral("#%1").arg(int(m_class));
        m_status->setText(tr("Left drag paints %1, right drag erases").arg(name));
    }
}

void LutSliceView::updateLegend()
{
    if (!m_doc) {
        m_legend->clear();
        return;
    }
    const hm::ColourClasses &classes = m_doc->lut().classes();
    const QString text_colour = palette().color(QPalette::WindowText).name();
    QStringList items;
    for (int i = 0; i < classes.size(); ++i) {
        // Unknown cells show their own colour, so its swatch is a neutral grey, not its black.
        const QColor swatch = i == hm::kUnknownClass ? QColor(0x60, 0x60, 0x60)
                                                     : classColour(classes, hm::ClassId(i));
        // Non-breaking hyphens: a line break may fall between items only, never in "team-blue".
        QString name = QString::fromStdString(classes.at(hm::ClassId(i)).name)
                           .toHtmlEscaped()
                           .replace(QLatin1Char('-'), QChar(0x2011));
        if (i == m_class)
            name = QStringLiteral("<b>%1</b>").arg(name);
        items << QStringLiteral("<a href=\"%1\" style=\"color:%2; text-decoration:none\">"
                                "<span style=\"background-color:%3\">&nbsp;&nbsp;&nbsp;</span>"
                                "&nbsp;%4</a>")
                     .arg(i)
                     .arg(text_colour, swatch.name(), name);
    }
    m_legend->setText(items.join(QStringLiteral(" &nbsp; ")));
}

} // namespace hm::widgets
