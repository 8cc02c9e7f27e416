// Click to repainted segmentation in the real workbench window: a left click with the Classify
// tool on the top view of a 640x480 frame, until the view has repainted the segmentation
// classified with that edit. Results: docs/benchmarks.md, "The workbench: click to repainted
// segmentation".
#include "hm/core/imageset.h"
#include "hm/core/units.h"
#include "hm/widgets/colour_panel.h"
#include "hm/widgets/colour_table_document.h"
#include "hm/widgets/frame_processor.h"
#include "hm/widgets/image_view.h"
#include "hm/widgets/main_window.h"

#include <benchmark/benchmark.h>

#include <QApplication>
#include <QElapsedTimer>
#include <QEventLoop>
#include <QProcess>
#include <QSettings>
#include <QTemporaryDir>
#include <QTest>
#include <QTimer>
#include <QUndoStack>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <map>
#include <memory>
#include <string>
#include <vector>

using hm::CameraId;
using hm::widgets::MainWindow;

namespace {

using Clock = std::chrono::steady_clock;

constexpr int kClicksPerRun = 200;

double msBetween(Clock::time_point a, Clock::time_point b)
{
    return std::chrono::duration<double, std::milli>(b - a).count();
}

QTemporaryDir &scratch()
{
    static QTemporaryDir dir;
    return dir;
}

// The set a user has: `hmanager-cli simulate --random-truth 7 --plan colour` in this format,
// written once per process.
QString imageSet(const QString &format, std::string &error)
{
    static std::map<QString, QString> written;
    if (auto it = written.find(format); it != written.end())
        return it->second;
    const QString dir = scratch().filePath("colour-" + format);
    QProcess cli;
    cli.start(HM_CLI, {"simulate", "--random-truth", "7", "--plan", "colour", "--format", format, "--out", dir,
                       "--quiet"});
    if (!cli.waitForFinished(300000) || cli.exitStatus() != QProcess::NormalExit || cli.exitCode() != 0) {
        error = "hmanager-cli simulate failed: " + cli.readAllStandardError().toStdString();
        return {};
    }
    written[format] = dir;
    return dir;
}

// The top camera's frame looking straight ahead (yaw 0, pitch 5 degrees): carpet, lines, a goal.
int frameAhead(const hm::ImageSet &set)
{
    int best = -1;
    double best_off = 1e9;
    for (std::size_t i = 0; i < set.frames.size(); ++i) {
        const hm::FrameInfo &f = set.frames[i];
        if (f.camera != CameraId::Top)
            continue;
        const double off = std::abs(f.head.yaw_rad) + std::abs(f.head.pitch_rad - hm::degToRad(5.0));
        if (off < best_off) {
            best_off = off;
            best = int(i);
        }
    }
    return best;
}

// Counts the paint events a widget really receives, so that a repaint is known to have happened.
class PaintCounter : public QObject
{
public:
    int count = 0;

protected:
    bool eventFilter(QObject *watched, QEvent *event) override
    {
        if (event->type() == QEvent::Paint)
            ++count;
        return QObject::eventFilter(watched, event);
    }
};

// Processes events until both cameras show their complete analysis with the same table edit (the
// top one of this set frame) and the workers are idle: each click starts from a settled
// workbench, as a user's does.
bool settle(MainWindow &w, int top_frame)
{
    QElapsedTimer t;
    t.start();
    for (;;) {
        const auto &top = w.latest(CameraId::Top);
        const auto &bottom = w.latest(CameraId::Bottom);
        if (w.processor()->isIdle() && top && bottom && top->complete && bottom->complete &&
            top->frame->meta.set_index == top_frame && top->lut_generation == bottom->lut_generation)
            break;
        if (t.elapsed() > 60000)
            return false;
        QTest::qWait(2);
    }
    QCoreApplication::processEvents(); // the views' pending updates
    return true;
}

double percentile(std::vector<double> v, double p)
{
    if (v.empty())
        return 0.0;
    std::sort(v.begin(), v.end());
    const std::size_t rank = std::size_t(std::ceil(p * double(v.size())));
    return v[std::clamp<std::size_t>(rank, 1, v.size()) - 1];
}

void BM_ClickToRepaintedSegmentation(benchmark::State &state, const char *format)
{
    std::string error;
    const QString dir = imageSet(format, error);
    if (dir.isEmpty()) {
        state.SkipWithError(error.c_str());
        return;
    }

    MainWindow::Options options;
    options.recovery_dir = scratch().filePath("recovery");
    auto w = std::make_unique<MainWindow>(options);
    w->setAsker([](const QString &, const QString &, QMessageBox::StandardButtons) { return QMessageBox::Discard; });
    w->resize(1500, 900);
    w->show();
    // The overlay goes on before the set opens: an input change while a camera's first frame
    // after opening is still decoding is not applied to it, and its analysis never completes.
    hm::widgets::Overlays overlays;
    overlays.segmentation = true;
    w->setOverlays(overlays);
    if (hm::Status s = w->openImageSet(dir); !s) {
        state.SkipWithError(s.message().c_str());
        return;
    }
    const int shown_frame = frameAhead(*w->imageSet());
    w->showSetFrame(shown_frame);
    hm::widgets::ImageView *view = w->view(CameraId::Top);
    if (!settle(*w, shown_frame) || !view->result()) {
        state.SkipWithError("the first frame was not shown within 60 s");
        return;
    }
    PaintCounter paints;
    view->installEventFilter(&paints);

    // Carpet, the halfway line and the right goal post of that frame; each click gives its pixel
    // the next class of field, line, goal, so that every click changes cells of the table.
    const hm::ColourClasses &classes = w->colourTable()->lut().classes();
    const std::array<hm::ClassId, 3> cycle = {*classes.find("field"), *classes.find("line"), *classes.find("goal")};
    const std::array<QPointF, 3> pixels = {QPointF(150, 300), QPointF(320, 406), QPointF(465, 180)};
    w->colourPanel()->setTool(hm::widgets::ImageTool::Classify);

    std::vector<double> click_ms, classify_ms, edit_ms, wait_ms, repaint_ms;
    int n = 0;
    for (auto _ : state) {
        const int p = n % 3;
        const hm::ClassId cls = cycle[std::size_t((n / 3 + p) % 3)];
        ++n;
        w->colourPanel()->setCurrentClass(cls); // picked before the click, not timed
        if (!settle(*w, shown_frame)) {
            state.SkipWithError("the workbench did not settle");
            break;
        }
        const std::uint64_t expected = view->result()->lut_generation + 1;
        const QPoint at = view->imageToWidget(pixels[std::size_t(p)]).toPoint();
        const QPointF clicked = view->widgetToImage(at);
        const int undo_before = w->colourTable()->undoStack()->count();
        const int paints_before = paints.count;

        bool shown = false;
        Clock::time_point t_repaint, t_done;
        QEventLoop loop;
        // Once the view holds this edit's segmentation: paint it now, synchronously.
        const auto conn = QObject::connect(w.get(), &MainWindow::frameShown, &loop, [&](CameraId camera, bool) {
            if (shown || camera != CameraId::Top || !view->result() || view->result()->lut_generation < expected)
                return;
            t_repaint = Clock::now();
            view->repaint();
            t_done = Clock::now();
            shown = true;
            loop.quit();
        });
        QTimer::singleShot(10000, &loop, &QEventLoop::quit); // a safety net, never reached when all is well

        const Clock::time_point t0 = Clock::now();
        QTest::mouseClick(view, Qt::LeftButton, Qt::NoModifier, at);
        const Clock::time_point t_edit = Clock::now();
        if (!shown)
            loop.exec();
        QObject::disconnect(conn);

        if (!shown) {
            state.SkipWithError("no repainted segmentation within 10 s of a click");
            break;
        }
        const hm::widgets::ProcessedFramePtr &r = view->result();
        const int u = int(std::lround(clicked.x())), v = int(std::lround(clicked.y()));
        if (w->colourTable()->undoStack()->count() != undo_before + 1 || r->lut_generation != expected ||
            paints.count == paints_before || r->segmentation.isNull() || r->classes.empty() ||
            r->classes.at<std::uint8_t>(v, u) != cls) {
            state.SkipWithError("the click did not give one table edit whose class the repainted view shows");
            break;
        }
        const double ms = msBetween(t0, t_done);
        state.SetIterationTime(ms / 1000.0);
        click_ms.push_back(ms);
        classify_ms.push_back(r->classify_ms);
        edit_ms.push_back(msBetween(t0, t_edit));
        wait_ms.push_back(msBetween(t_edit, t_repaint));
        repaint_ms.push_back(msBetween(t_repaint, t_done));
    }
    view->removeEventFilter(&paints);

    // Statistics over this run's clicks (Google Benchmark's own aggregates are over repetitions).
    state.counters["median_ms"] = percentile(click_ms, 0.5);
    state.counters["p99_ms"] = percentile(click_ms, 0.99);
    state.counters["max_ms"] = percentile(click_ms, 1.0);
    state.counters["classify_ms"] = percentile(classify_ms, 0.5);
    // The split: the click's own handling (table edit, new table to the workers), then until the
    // result is in the view (classification of both cameras, queued events), then the repaint.
    state.counters["edit_ms"] = percentile(edit_ms, 0.5);
    state.counters["wait_ms"] = percentile(wait_ms, 0.5);
    state.counters["repaint_ms"] = percentile(repaint_ms, 0.5);
    w->close();
}
// yuyv: frames as a robot sends and records them; png: the simulator's default format.
BENCHMARK_CAPTURE(BM_ClickToRepaintedSegmentation, yuyv, "yuyv")
    ->UseManualTime()->Iterations(kClicksPerRun)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_ClickToRepaintedSegmentation, png, "png")
    ->UseManualTime()->Iterations(kClicksPerRun)->Unit(benchmark::kMillisecond);

} // namespace

int main(int argc, char **argv)
{
    if (qEnvironmentVariableIsEmpty("QT_QPA_PLATFORM"))
        qputenv("QT_QPA_PLATFORM", "offscreen");
    if (qEnvironmentVariableIsEmpty("HMANAGER_RESOURCES"))
        qputenv("HMANAGER_RESOURCES", HM_SOURCE_RESOURCE_DIR);
    benchmark::Initialize(&argc, argv);
    if (benchmark::ReportUnrecognizedArguments(argc, argv))
        return 1;
    QApplication app(argc, argv);
    // The window reads and writes its settings: keep them away from the user's.
    QCoreApplication::setOrganizationName("hmanager-bench");
    QCoreApplication::setApplicationName("hmanager-bench");
    QSettings::setPath(QSettings::NativeFormat, QSettings::UserScope, scratch().filePath("settings"));
    benchmark::RunSpecifiedBenchmarks();
    benchmark::Shutdown();
    return 0;
}
