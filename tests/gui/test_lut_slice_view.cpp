// LutSliceView: clicks and drags edit exactly the cells under the mouse on the shown slice, a drag
// is one undo step, and the view follows changes made elsewhere.

#include "hm/core/colour_classes.h"
#include "hm/core/lut.h"
#include "hm/core/lut_commands.h"
#include "hm/widgets/colour_table_document.h"
#include "hm/widgets/lut_slice_view.h"

#include <QApplication>
#include <QLabel>
#include <QMouseEvent>
#include <QSignalSpy>
#include <QSlider>
#include <QTest>
#include <QUndoStack>

#include <cstdlib>
#include <memory>
#include <set>
#include <vector>

using hm::widgets::ColourTableDocument;
using hm::widgets::LutSliceView;

namespace {

std::unique_ptr<ColourTableDocument> makeDocument(int bits = 6)
{
    auto classes = hm::ColourClasses::standard();
    if (!classes)
        qFatal("colour classes: %s", classes.message().c_str());
    auto lut = hm::ColourLut::create(*classes, bits);
    if (!lut)
        qFatal("table: %s", lut.message().c_str());
    return std::make_unique<ColourTableDocument>(std::move(*lut));
}

hm::ClassId classId(const ColourTableDocument &doc, const char *name)
{
    const auto id = doc.lut().classes().find(name);
    if (!id)
        qFatal("no class %s", name);
    return *id;
}

// Indices of the cells whose class differs between two tables of the same size.
std::set<std::size_t> changedCells(const hm::ColourLut &a, const hm::ColourLut &b)
{
    std::set<std::size_t> out;
    for (std::size_t i = 0; i < a.cellCount(); ++i)
        if (a.cell(i) != b.cell(i))
            out.insert(i);
    return out;
}

// QTest::mouseMove only moves the cursor in Qt 5; a drag needs move events with buttons held.
void moveMouse(QWidget *w, const QPoint &pos, Qt::MouseButtons buttons)
{
    QMouseEvent e(QEvent::MouseMove, pos, w->mapToGlobal(pos), Qt::NoButton, buttons,
                  Qt::NoModifier);
    QApplication::sendEvent(w, &e);
}

} // namespace

class TestLutSliceView : public QObject
{
    Q_OBJECT

private:
    // A shown view of a fresh all-unknown table, Y at 128, painting field.
    void setUpView(LutSliceView &view, ColourTableDocument *doc)
    {
        view.resize(300, 360);
        view.setDocument(doc);
        view.setY(128);
        view.setCurrentClass(classId(*doc, "field"));
        view.show();
        QVERIFY(QTest::qWaitForWindowExposed(&view));
    }

private slots:
    void gridIsNamedAndCellsAreSquare()
    {
        auto doc = makeDocument();
        LutSliceView view;
        setUpView(view, doc.get());
        QVERIFY(view.gridWidget());
        QCOMPARE(view.gridWidget()->objectName(), QStringLiteral("lutSliceView"));
        QCOMPARE(view.cellsPerAxis(), 64);
        // Neighbouring centres are one cell apart, alike along U and V (V up: higher V is higher;
        // cells of a fractional size differ by a pixel).
        const QPoint a = view.cellCentreInGrid(10, 10);
        const QPoint right = view.cellCentreInGrid(11, 10);
        const QPoint up = view.cellCentreInGrid(10, 11);
        QVERIFY(right.x() - a.x() >= 2);
        QCOMPARE(right.y(), a.y());
        QCOMPARE(up.x(), a.x());
        QVERIFY(std::abs((a.y() - up.y()) - (right.x() - a.x())) <= 1);
        // Across the whole grid the cells are square: 64 cells span the same along U and V.
        const QPoint corner = view.cellCentreInGrid(0, 0), far = view.cellCentreInGrid(63, 63);
        QVERIFY(std::abs((far.x() - corner.x()) - (corner.y() - far.y())) <= 1);
        // Every cell's centre maps back to the cell, and its colour is drawn there.
        for (int u = 0; u < 64; ++u)
            for (int v = 0; v < 64; ++v)
                QCOMPARE(view.cellAtGridPoint(view.cellCentreInGrid(u, v)),
                         std::optional<QPoint>(QPoint(u, v)));
    }

    void drawnWhereClicksEditAtAnySize()
    {
        auto doc = makeDocument();
        LutSliceView view;
        setUpView(view, doc.get());
        const hm::ClassId field = classId(*doc, "field");
        const hm::ColourClass &fc = doc->lut().classes().at(field);
        const QRgb field_colour = qRgb(fc.display_r, fc.display_g, fc.display_b);
        // Every other cell of one row and of one column: every cell boundary along U and V lies
        // between a field cell and an unknown one.
        hm::ColourLut &table = doc->commandTarget();
        const int cy = 128 >> table.shift();
        std::vector<hm::Yuv> colours;
        auto assigned = [](const QPoint &c) {
            return (c.y() == 37 && c.x() % 2 == 0) || (c.x() == 21 && c.y() % 2 == 0);
        };
        for (int i = 0; i < 64; ++i) {
            for (const QPoint c : {QPoint(i, 37), QPoint(21, i)})
                if (assigned(c))
                    colours.push_back(table.cellCentre(table.cellIndexOfCell(cy, c.x(), c.y())));
        }
        doc->push(std::make_unique<hm::AssignColoursCommand>(table, colours, field));
        // Sizes with whole and with fractional pixels per cell.
        for (const QSize size :
             {QSize(300, 360), QSize(300, 338), QSize(300, 390), QSize(520, 640)}) {
            view.resize(size);
            QApplication::processEvents();
            const QImage shot = view.gridWidget()->grab().toImage();
            int drawn = 0;
            for (int y = 0; y < shot.height(); ++y)
                for (int x = 0; x < shot.width(); ++x) {
                    const std::optional<QPoint> cell = view.cellAtGridPoint({x, y});
                    const bool is_field = shot.pixel(x, y) == field_colour;
                    QVERIFY2((cell && assigned(*cell)) == is_field,
                             qPrintable(QStringLiteral("size %1x%2 pixel %3,%4")
                                            .arg(size.width())
                                            .arg(size.height())
                                            .arg(x)
                                            .arg(y)));
                    drawn += is_field;
                }
            QVERIFY(drawn >= 4 * 63);
        }
    }

    void clickAssignsExactlyThatCell()
    {
        auto doc = makeDocument();
        LutSliceView view;
        setUpView(view, doc.get());
        const hm::ColourLut before = doc->lut();

        QTest::mouseClick(view.gridWidget(), Qt::LeftButton, {}, view.cellCentreInGrid(24, 40));

        const hm::ColourLut &lut = doc->lut();
        const std::size_t index = lut.cellIndexOfCell(128 >> lut.shift(), 24, 40);
        QCOMPARE(changedCells(before, lut), std::set<std::size_t>{index});
        QCOMPARE(lut.cell(index), classId(*doc, "field"));
        QCOMPARE(doc->undoStack()->count(), 1);
        QVERIFY(!doc->inStroke());

        // Clicking it again changes nothing and leaves no empty undo step.
        QTest::mouseClick(view.gridWidget(), Qt::LeftButton, {}, view.cellCentreInGrid(24, 40));
        QCOMPARE(doc->undoStack()->count(), 1);
    }

    void dragIsOneUndoStepAndUndoIsExact()
    {
        auto doc = makeDocument();
        LutSliceView view;
        setUpView(view, doc.get());
        // Something assigned beforehand, partly under the drag, which undo must give back.
        view.setCurrentClass(classId(*doc, "line"));
        QTest::mouseClick(view.gridWidget(), Qt::LeftButton, {}, view.cellCentreInGrid(15, 10));
        view.setCurrentClass(classId(*doc, "field"));
        const hm::ColourLut before = doc->lut();
        const int steps = doc->undoStack()->count();

        QWidget *grid = view.gridWidget();
        QTest::mousePress(grid, Qt::LeftButton, {}, view.cellCentreInGrid(10, 10));
        // Far jumps: the cells in between are painted too.
        moveMouse(grid, view.cellCentreInGrid(20, 10), Qt::LeftButton);
        moveMouse(grid, view.cellCentreInGrid(20, 20), Qt::LeftButton);
        QTest::mouseRelease(grid, Qt::LeftButton, {}, view.cellCentreInGrid(20, 20));

        const hm::ColourLut after = doc->lut();
        const int cy = 128 >> after.shift();
        std::set<std::size_t> expected;
        for (int u = 10; u <= 20; ++u)
            expected.insert(after.cellIndexOfCell(cy, u, 10));
        for (int v = 11; v <= 20; ++v)
            expected.insert(after.cellIndexOfCell(cy, 20, v));
        QCOMPARE(changedCells(before, after), expected);
        for (std::size_t i : expected)
            QCOMPARE(after.cell(i), classId(*doc, "field"));
        QCOMPARE(doc->undoStack()->count(), steps + 1);

        doc->undoStack()->undo();
        QVERIFY(doc->lut() == before);
        doc->undoStack()->redo();
        QVERIFY(doc->lut() == after);
    }

    void rightClickAndDragErase()
    {
        auto doc = makeDocument();
        LutSliceView view;
        setUpView(view, doc.get());
        const hm::ColourLut empty = doc->lut();
        QWidget *grid = view.gridWidget();
        QTest::mousePress(grid, Qt::LeftButton, {}, view.cellCentreInGrid(30, 30));
        moveMouse(grid, view.cellCentreInGrid(34, 30), Qt::LeftButton);
        QTest::mouseRelease(grid, Qt::LeftButton, {}, view.cellCentreInGrid(34, 30));
        QCOMPARE(changedCells(empty, doc->lut()).size(), std::size_t(5));

        QTest::mouseClick(grid, Qt::RightButton, {}, view.cellCentreInGrid(32, 30));
        const hm::ColourLut &lut = doc->lut();
        const int cy = 128 >> lut.shift();
        QCOMPARE(lut.cell(lut.cellIndexOfCell(cy, 32, 30)), hm::kUnknownClass);
        QCOMPARE(changedCells(empty, lut).size(), std::size_t(4));

        QTest::mousePress(grid, Qt::RightButton, {}, view.cellCentreInGrid(29, 30));
        moveMouse(grid, view.cellCentreInGrid(35, 30), Qt::RightButton);
        QTest::mouseRelease(grid, Qt::RightButton, {}, view.cellCentreInGrid(35, 30));
        QVERIFY(doc->lut() == empty);
        QCOMPARE(doc->undoStack()->count(), 3);
    }

    void setYChangesTheEditedSlice()
    {
        auto doc = makeDocument();
        LutSliceView view;
        setUpView(view, doc.get());
        auto *slider = view.findChild<QSlider *>(QStringLiteral("lutSliceY"));
        QVERIFY(slider);

        view.setY(201);
        QCOMPARE(view.yLevel(), 200); // snapped to the cell's lowest level
        QCOMPARE(slider->value(), 200);
        QTest::mouseClick(view.gridWidget(), Qt::LeftButton, {}, view.cellCentreInGrid(5, 6));
        const hm::ColourLut &lut = doc->lut();
        QCOMPARE(lut.cell(lut.cellIndexOfCell(200 >> lut.shift(), 5, 6)), classId(*doc, "field"));
        QCOMPARE(lut.cell(lut.cellIndexOfCell(128 >> lut.shift(), 5, 6)), hm::kUnknownClass);
        QCOMPARE(lut.cellsPerClass()[classId(*doc, "field")], std::size_t(1));

        // The slider moves the slice too.
        slider->setValue(66);
        QCOMPARE(view.yLevel(), 64);
        QTest::mouseClick(view.gridWidget(), Qt::LeftButton, {}, view.cellCentreInGrid(5, 6));
        QCOMPARE(lut.cell(lut.cellIndexOfCell(64 >> lut.shift(), 5, 6)), classId(*doc, "field"));
        QCOMPARE(lut.cellsPerClass()[classId(*doc, "field")], std::size_t(2));
    }

    void changeFromOutsideRepaints()
    {
        auto doc = makeDocument();
        LutSliceView view;
        setUpView(view, doc.get());
        const hm::ClassId field = classId(*doc, "field");
        const hm::ColourClass &fc = doc->lut().classes().at(field);
        const QColor field_colour(fc.display_r, fc.display_g, fc.display_b);
        const QPoint at = view.cellCentreInGrid(24, 40);
        QVERIFY(view.gridWidget()->grab().toImage().pixelColor(at) != field_colour);

        hm::ColourLut &table = doc->commandTarget();
        const hm::Yuv c = table.cellCentre(table.cellIndexOfCell(128 >> table.shift(), 24, 40));
        doc->push(
            std::make_unique<hm::AssignColoursCommand>(table, std::vector<hm::Yuv>{c}, field));
        QCOMPARE(view.gridWidget()->grab().toImage().pixelColor(at), field_colour);

        doc->undoStack()->undo();
        QVERIFY(view.gridWidget()->grab().toImage().pixelColor(at) != field_colour);
    }

    void hoverReportsTheCell()
    {
        auto doc = makeDocument();
        LutSliceView view;
        setUpView(view, doc.get());
        QSignalSpy spy(&view, &LutSliceView::cellHovered);
        moveMouse(view.gridWidget(), view.cellCentreInGrid(24, 40), Qt::NoButton);
        QCOMPARE(spy.count(), 1);
        const QList<QVariant> args = spy.takeFirst();
        QCOMPARE(args.at(0).toInt(), 128);
        QCOMPARE(args.at(1).toInt(), 96);
        QCOMPARE(args.at(2).toInt(), 160);
        QCOMPARE(args.at(3).value<hm::ClassId>(), hm::kUnknownClass);
        auto *status = view.findChild<QLabel *>(QStringLiteral("lutSliceStatus"));
        QVERIFY(status);
        QCOMPARE(status->text(), QStringLiteral("Y 128 U 96 V 160: unknown"));

        // Hovering changes nothing in the table.
        QCOMPARE(doc->undoStack()->count(), 0);
        QTest::mouseClick(view.gridWidget(), Qt::LeftButton, {}, view.cellCentreInGrid(24, 40));
        QCOMPARE(status->text(), QStringLiteral("Y 128 U 96 V 160: field"));
    }

    void showColourMovesTheSliceAndMarksTheCell()
    {
        auto doc = makeDocument();
        LutSliceView view;
        setUpView(view, doc.get());
        view.setY(90);
        const QImage unmarked = view.gridWidget()->grab().toImage();
        view.showColour(hm::Yuv{90, 110, 100});
        QCOMPARE(view.yLevel(), 88);
        QVERIFY(view.gridWidget()->grab().toImage() != unmarked); // the crosshair
        view.showColour(hm::Yuv{201, 110, 100});
        QCOMPARE(view.yLevel(), 200);
        view.clearMarker();
        view.setY(90);
        QCOMPARE(view.gridWidget()->grab().toImage(), unmarked);
    }

    void sevenBitTable()
    {
        auto doc = makeDocument(7);
        LutSliceView view;
        setUpView(view, doc.get());
        QCOMPARE(view.cellsPerAxis(), 128);
        view.setY(131);
        QCOMPARE(view.yLevel(), 130);
        const hm::ColourLut before = doc->lut();
        QTest::mouseClick(view.gridWidget(), Qt::LeftButton, {}, view.cellCentreInGrid(100, 3));
        const hm::ColourLut &lut = doc->lut();
        QCOMPARE(changedCells(before, lut), std::set<std::size_t>{lut.cellIndexOfCell(65, 100, 3)});
    }

    void replacedAndDestroyedDocuments()
    {
        auto first = makeDocument();
        auto second = makeDocument();
        LutSliceView view;
        setUpView(view, first.get());
        const hm::ColourLut empty = first->lut();
        view.setDocument(second.get());
        QTest::mouseClick(view.gridWidget(), Qt::LeftButton, {}, view.cellCentreInGrid(1, 2));
        QVERIFY(first->lut() == empty);
        QCOMPARE(changedCells(empty, second->lut()).size(), std::size_t(1));

        // Destroyed in the middle of a drag: the view drops it and keeps working.
        QTest::mousePress(view.gridWidget(), Qt::LeftButton, {}, view.cellCentreInGrid(3, 3));
        second.reset();
        QVERIFY(!view.document());
        moveMouse(view.gridWidget(), view.cellCentreInGrid(6, 3), Qt::LeftButton);
        QTest::mouseRelease(view.gridWidget(), Qt::LeftButton, {}, view.cellCentreInGrid(6, 3));
        QVERIFY(!view.gridWidget()->grab().isNull());
        QCOMPARE(view.cellsPerAxis(), 0);

        view.setDocument(first.get());
        QTest::mouseClick(view.gridWidget(), Qt::LeftButton, {}, view.cellCentreInGrid(1, 2));
        QCOMPARE(changedCells(empty, first->lut()).size(), std::size_t(1));
        QCOMPARE(first->undoStack()->count(), 1);
    }

    void currentClassSignal()
    {
        auto doc = makeDocument();
        LutSliceView view;
        setUpView(view, doc.get());
        QSignalSpy spy(&view, &LutSliceView::currentClassChanged);
        view.setCurrentClass(classId(*doc, "ball"));
        view.setCurrentClass(classId(*doc, "ball"));
        QCOMPARE(spy.count(), 1);
        QCOMPARE(view.currentClass(), classId(*doc, "ball"));
    }
};

QTEST_MAIN(TestLutSliceView)
#include "test_lut_slice_view.moc"
