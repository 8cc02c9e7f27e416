// Auto-seeded colour table + a few simulated clicks against the renderer's label image, and the
// same seeding on real Nao V6 frames.
#include "hm/core/blobs.h"
#include "hm/core/field_model.h"
#include "hm/core/lut_commands.h"
#include "hm/core/lut_seed.h"
#include "hm/core/renderer.h"
#include "hm/core/segmentation.h"
#include "hm/core/sim_truth.h"
#include "hm/core/units.h"
#include "real_nao_frames.h"

#include <gtest/gtest.h>

#include <opencv2/imgcodecs.hpp>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <algorithm>
#include <cstdlib>
#include <map>
#include <optional>
#include <sstream>

using namespace hm;
namespace fs = std::filesystem;

namespace {

struct LabelledFrame {
    cv::Mat yuyv;
    cv::Mat labels;
    CameraView nominal_view;
};

// Frames of random robots (noise, blur, lighting gradient, vignetting, carpet texture,
// distractors) at head angles a calibration session uses.
std::vector<LabelledFrame> renderSet(const FieldModel &field, std::uint64_t first_seed, int robots)
{
    const Renderer renderer(field);
    RenderOptions options;
    options.labels = true;
    std::vector<LabelledFrame> out;
    const HeadAngles heads[] = {{0.0, degToRad(10.0)}, {degToRad(30.0), degToRad(-5.0)},
                                {degToRad(-40.0), degToRad(20.0)}};
    for (int r = 0; r < robots; ++r) {
        const SimTruth truth = SimTruth::random(first_seed + std::uint64_t(r), field);
        for (CameraId cam : {CameraId::Top, CameraId::Bottom})
            for (const HeadAngles &head : heads) {
                const RenderedFrame f =
                    renderer.render(truth, cam, head, first_seed * 100 + out.size(), options);
                FrameInfo info;
                info.camera = cam;
                info.head = head;
                out.push_back({f.yuyv, f.labels, nominalView(info)});
            }
    }
    return out;
}

struct Accuracy {
    std::size_t field_total = 0, field_ok = 0, line_total = 0, line_ok = 0;
    double fieldAndLine() const
    {
        return double(field_ok + line_ok) / double(std::max<std::size_t>(1, field_total + line_total));
    }
    double field() const { return double(field_ok) / double(std::max<std::size_t>(1, field_total)); }
    double line() const { return double(line_ok) / double(std::max<std::size_t>(1, line_total)); }
};

Accuracy measure(const ColourLut &lut, const std::vector<LabelledFrame> &frames)
{
    const ClassId field = *lut.classes().find("field"), line = *lut.classes().find("line");
    Accuracy a;
    cv::Mat classes;
    for (const LabelledFrame &f : frames) {
        EXPECT_TRUE(classifyYuyv(lut, f.yuyv, Resolution::Full, classes).ok());
        for (int v = 0; v < classes.rows; ++v)
            for (int u = 0; u < classes.cols; ++u) {
                const auto truth = Label(f.labels.at<std::uint8_t>(v, u));
                const ClassId got = classes.at<ClassId>(v, u);
                if (truth == Label::Field) {
                    ++a.field_total;
                    a.field_ok += got == field;
                } else if (truth == Label::Line) {
                    ++a.line_total;
                    a.line_ok += got == line;
                }
            }
    }
    return a;
}

// What a user does after seeding: look at the worst-segmented colour and click on it. The click
// takes the colour cell that holds the most wrongly classified field/line pixels and assigns it,
// with a small neighbourhood, to the class most of its pixels truly have.
void simulateClick(ColourLut &lut, LutUndoStack &stack, const std::vector<LabelledFrame> &frames,
                   double radius_levels)
{
    const ClassId field = *lut.classes().find("field"), line = *lut.classes().find("line");
    std::map<std::size_t, std::pair<std::size_t, std::size_t>> wrong; // cell -> (field, line)
    std::map<std::size_t, Yuv> colour;
    cv::Mat classes;
    for (const LabelledFrame &f : frames) {
        EXPECT_TRUE(classifyYuyv(lut, f.yuyv, Resolution::Full, classes).ok());
        for (int v = 0; v < classes.rows; ++v) {
            const std::uint8_t *row = f.yuyv.ptr<std::uint8_t>(v);
            for (int u = 0; u < classes.cols; ++u) {
                const auto truth = Label(f.labels.at<std::uint8_t>(v, u));
                if (truth != Label::Field && truth != Label::Line)
                    continue;
                const ClassId want = truth == Label::Field ? field : line;
                if (classes.at<ClassId>(v, u) == want)
                    continue;
                const std::uint8_t *pair = row + 4 * (u / 2);
                const Yuv c{row[2 * u], pair[1], pair[3]};
                const std::size_t cell = lut.cellIndex(c);
                auto &w = wrong[cell];
                (want == field ? w.first : w.second) += 1;
                colour[cell] = c;
            }
        }
    }
    if (wrong.empty())
        return;
    auto worst = std::max_element(wrong.begin(), wrong.end(), [](const auto &a, const auto &b) {
        return a.second.first + a.second.second < b.second.first + b.second.second;
    });
    const ClassId cls = worst->second.first >= worst->second.second ? field : line;
    stack.push(std::make_unique<AssignColoursCommand>(
        lut, std::vector<Yuv>{colour[worst->first]}, cls, radius_levels, AssignPolicy::Overwrite));
}

std::vector<SeedFrame> seedFrames(const std::vector<LabelledFrame> &frames)
{
    std::vector<SeedFrame> out;
    for (const LabelledFrame &f : frames)
        out.push_back({f.yuyv, f.nominal_view});
    return out;
}

} // namespace

TEST(LutSeed, SeededTablePlusFiveClicksGetsFieldAndLinePixelsRight)
{
    auto field = FieldModel::preset("spl2012");
    ASSERT_TRUE(field.ok()) << field.message();
    auto classes = ColourClasses::standard();
    ASSERT_TRUE(classes.ok());
    // Seed and click on one set of robots; measure on other robots (other lenses, lighting,
    // placements and noise).
    const std::vector<LabelledFrame> train = renderSet(*field, 100, 2);
    const std::vector<LabelledFrame> test = renderSet(*field, 200, 3);
    SeedReport report;
    auto lut = seedLut(*classes, seedFrames(train), {}, &report);
    ASSERT_TRUE(lut.ok()) << lut.message();
    const Accuracy seeded = measure(*lut, test);
    LutUndoStack stack;
    for (int click = 0; click < 5; ++click)
        simulateClick(*lut, stack, train, 4.0);
    const Accuracy clicked = measure(*lut, test);
    std::printf("seeded: field+line %.4f (field %.4f, line %.4f); after %zu clicks: %.4f "
                "(field %.4f, line %.4f); %zu field + %zu line pixels\n",
                seeded.fieldAndLine(), seeded.field(), seeded.line(), stack.count(),
                clicked.fieldAndLine(), clicked.field(), clicked.line(), clicked.field_total,
                clicked.line_total);
    std::printf("seed: field median Y%d U%d V%d, line median Y%d, split t %.3f, field luma %d..%d, "
                "line luma >= %d, %zu field cells, %zu line cells\n",
                report.field_median.y, report.field_median.u, report.field_median.v,
                report.line_median.y, report.split_t, report.field_luma_min, report.field_luma_max,
                report.line_luma_min, report.field_cells, report.line_cells);
    EXPECT_LE(stack.count(), 5u);
    EXPECT_GE(clicked.fieldAndLine(), 0.99);
    EXPECT_GE(clicked.field(), 0.99);
    EXPECT_GE(clicked.line(), 0.98);
    // The clicks are made on the training robots; on other robots they may cost a little but
    // must not undo the seeding.
    EXPECT_GE(clicked.fieldAndLine(), seeded.fieldAndLine() - 0.002);
    const Accuracy train_after = measure(*lut, train);
    std::printf("training frames after the clicks: field+line %.4f\n", train_after.fieldAndLine());
}

namespace {

using hmtest::readRealHead;
const std::string kRealDir = hmtest::realNaoDir();

struct RealFrame {
    std::string name;
    cv::Mat bgr;
    CameraView view;
};

std::vector<RealFrame> realFrames()
{
    std::vector<RealFrame> out;
    for (int point = 1; point <= 5; ++point) {
        const std::string dir = kRealDir + "/point" + std::to_string(point);
        auto head = readRealHead(dir + "/record.csv");
        if (!head)
            continue;
        for (CameraId cam : {CameraId::Top, CameraId::Bottom}) {
            const std::string name = "point" + std::to_string(point) + "/image" + toString(cam) + ".jpg";
            cv::Mat bgr = cv::imread(kRealDir + "/" + name);
            if (bgr.empty())
                continue;
            FrameInfo info;
            info.camera = cam;
            info.head = *head;
            out.push_back({name, bgr, nominalView(info)});
        }
    }
    return out;
}

} // namespace

TEST(LutSeedReal, SeededTablePinsTheClassProportionsOfAHandCheckedFrame)
{
    ASSERT_TRUE(fs::is_directory(kRealDir)) << "real frames missing in " << kRealDir;
    const std::vector<RealFrame> frames = realFrames();
    ASSERT_EQ(frames.size(), 10u) << "expected 5 points x 2 cameras in " << kRealDir;
    auto classes = ColourClasses::standard();
    ASSERT_TRUE(classes.ok());
    std::vector<SeedFrame> seed;
    for (const RealFrame &f : frames)
        seed.push_back({f.bgr, f.view});
    SeedReport report;
    auto lut = seedLut(*classes, seed, {}, &report);
    ASSERT_TRUE(lut.ok()) << lut.message();
    std::printf("real seed: field median Y%d U%d V%d, line median Y%d, %zu line samples\n",
                report.field_median.y, report.field_median.u, report.field_median.v,
                report.line_median.y, report.line_samples);

    // The refinement a user makes: the dark curtains behind the goal have the carpet's
    // chromaticity (a slight green cast at low luma), so one region drag over them on the first
    // frame erases those colours from the field class, keeping the other classes' cells.
    const cv::Mat &p1top = frames.front().bgr;
    cv::Mat curtain(p1top.size(), CV_8UC1, cv::Scalar(0));
    curtain(cv::Rect(280, 10, 150, 200)).setTo(255);
    auto samples = yuvSamples(p1top, curtain);
    ASSERT_TRUE(samples.ok());
    LutUndoStack stack;
    stack.push(std::make_unique<EraseColoursCommand>(*lut, *samples, 0.0,
                                                     *lut->classes().find("field")));

    const char *overlay_dir = std::getenv("HM_OVERLAY_DIR");
    std::map<std::string, std::vector<double>> share;
    cv::Mat cls;
    for (const RealFrame &f : frames) {
        ASSERT_TRUE(classifyBgr(*lut, f.bgr, Resolution::Full, cls).ok());
        std::vector<double> s(std::size_t(lut->classes().size()), 0.0);
        for (int v = 0; v < cls.rows; ++v)
            for (int u = 0; u < cls.cols; ++u)
                s[cls.at<ClassId>(v, u)] += 1.0 / double(cls.total());
        share[f.name] = s;
        std::printf("%-24s", f.name.c_str());
        for (int c = 0; c < lut->classes().size(); ++c)
            if (s[std::size_t(c)] > 0)
                std::printf(" %s %.3f", lut->classes().at(ClassId(c)).name.c_str(), s[std::size_t(c)]);
        std::printf("\n");
        if (overlay_dir) {
            std::string file = f.name;
            std::replace(file.begin(), file.end(), '/', '-');
            cv::imwrite(std::string(overlay_dir) + "/" + file.substr(0, file.size() - 4) + ".png",
                        renderClasses(*lut, cls, f.bgr));
        }
    }
    const ClassId field = *lut->classes().find("field"), line = *lut->classes().find("line");
    // point1/imagetop.jpg, checked by eye on the overlay (docs/images/colour-real-overlay.png):
    // the carpet covers the lower ~48 % of the frame, speckled by a few percent of dark blades
    // left unknown; lines and the balls' white are line; the white walls above the horizon are
    // line-coloured too (a colour table cannot tell them from paint: that is the horizon's job
    // in recognition).
    const std::vector<double> &p1 = share.at("point1/imagetop.jpg");
    EXPECT_NEAR(p1[field], 0.43, 0.02);
    EXPECT_NEAR(p1[line], 0.45, 0.02);
    // The bottom camera looks at carpet only.
    EXPECT_GT(share.at("point1/imagebottom.jpg")[field], 0.97);
}
