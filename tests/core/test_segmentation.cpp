// Classification straight from YUYV and BGR, and runs + union-find blobs.
#include "hm/core/blobs.h"
#include "hm/core/lut.h"
#include "hm/core/lut_commands.h"
#include "hm/core/segmentation.h"
#include "hm/core/yuyv.h"

#include <gtest/gtest.h>

#include <opencv2/imgproc.hpp>

#include <random>
#include <set>

using namespace hm;

namespace {

ColourLut emptyLut()
{
    auto classes = ColourClasses::standard();
    EXPECT_TRUE(classes.ok());
    auto lut = ColourLut::create(*classes);
    EXPECT_TRUE(lut.ok());
    return *lut;
}

} // namespace

TEST(Segmentation, YuyvPixelsClassifyAsTheirCellWithThePairsChroma)
{
    ColourLut lut = emptyLut();
    std::mt19937 rng(4);
    std::uniform_int_distribution<int> cls(0, lut.classes().size() - 1);
    for (std::size_t i = 0; i < lut.cellCount(); ++i)
        lut.setCell(i, ClassId(cls(rng)));
    cv::Mat yuyv(6, 8, CV_8UC2);
    cv::randu(yuyv, 0, 256);
    cv::Mat classes;
    ASSERT_TRUE(classifyYuyv(lut, yuyv, Resolution::Full, classes).ok());
    ASSERT_EQ(classes.size(), yuyv.size());
    for (int v = 0; v < yuyv.rows; ++v)
        for (int u = 0; u < yuyv.cols; ++u) {
            const std::uint8_t *pair = yuyv.ptr<std::uint8_t>(v) + 4 * (u / 2);
            const int y = pair[2 * (u % 2)];
            EXPECT_EQ(classes.at<ClassId>(v, u), lut.classify(y, pair[1], pair[3]));
        }
    // Half resolution: one per pair, even rows, mean luma.
    cv::Mat half;
    ASSERT_TRUE(classifyYuyv(lut, yuyv, Resolution::Half, half).ok());
    ASSERT_EQ(half.size(), cv::Size(4, 3));
    for (int v = 0; v < half.rows; ++v)
        for (int u = 0; u < half.cols; ++u) {
            const std::uint8_t *pair = yuyv.ptr<std::uint8_t>(2 * v) + 4 * u;
            EXPECT_EQ(half.at<ClassId>(v, u),
                      lut.classify((pair[0] + pair[2] + 1) / 2, pair[1], pair[3]));
        }
}

TEST(Segmentation, EveryWidthAndBothDepthsMatchTheTableAfterEditsAndReload)
{
    // 11 pairs a row: the 4-pair (SSE2), 2-pair and 1-pair paths all run; 6 and 7 bits; the
    // chroma-major copy the classifier reads must follow setCell and survive encode/decode.
    auto classes = ColourClasses::standard();
    ASSERT_TRUE(classes.ok());
    std::mt19937 rng(5);
    for (int bits : {6, 7}) {
        auto lut = ColourLut::create(*classes, bits);
        ASSERT_TRUE(lut.ok());
        std::uniform_int_distribution<int> cls(0, lut->classes().size() - 1);
        for (std::size_t i = 0; i < lut->cellCount(); ++i)
            lut->setCell(i, ClassId(cls(rng)));
        auto reloaded = ColourLut::decode(lut->encode().data(), lut->encode().size());
        ASSERT_TRUE(reloaded.ok()) << reloaded.message();
        for (const ColourLut *table : {&*lut, &*reloaded}) {
            cv::Mat yuyv(5, 22, CV_8UC2);
            cv::randu(yuyv, 0, 256);
            cv::Mat out;
            ASSERT_TRUE(classifyYuyv(*table, yuyv, Resolution::Full, out).ok());
            for (int v = 0; v < yuyv.rows; ++v)
                for (int u = 0; u < yuyv.cols; ++u) {
                    const std::uint8_t *pair = yuyv.ptr<std::uint8_t>(v) + 4 * (u / 2);
                    ASSERT_EQ(out.at<ClassId>(v, u), table->classify(pair[2 * (u % 2)], pair[1], pair[3]))
                        << bits << " bits, pixel " << u << "," << v;
                }
        }
    }
}

TEST(Segmentation, BgrClassifiesLikeItsYuyvConversion)
{
    // A frame of uniform pairs: then YUYV's shared chroma equals each pixel's own, and the two
    // paths must agree exactly (they use the same fixed-point BT.601 matrix).
    ColourLut lut = emptyLut();
    std::mt19937 rng(9);
    std::uniform_int_distribution<int> cls(0, lut.classes().size() - 1);
    for (std::size_t i = 0; i < lut.cellCount(); ++i)
        lut.setCell(i, ClassId(cls(rng)));
    cv::Mat bgr(16, 32, CV_8UC3);
    cv::randu(bgr, 0, 256);
    for (int v = 0; v < bgr.rows; ++v)
        for (int u = 0; u < bgr.cols; u += 2)
            bgr.at<cv::Vec3b>(v, u + 1) = bgr.at<cv::Vec3b>(v, u);
    cv::Mat a, b;
    ASSERT_TRUE(classifyBgr(lut, bgr, Resolution::Full, a).ok());
    ASSERT_TRUE(classifyYuyv(lut, bgrToYuyv(bgr), Resolution::Full, b).ok());
    EXPECT_EQ(cv::countNonZero(a != b), 0);
}

TEST(Segmentation, ReusesTheCallersBufferAndRejectsBadFrames)
{
    const ColourLut lut = emptyLut();
    cv::Mat yuyv(480, 640, CV_8UC2, cv::Scalar(100, 128));
    cv::Mat classes;
    ASSERT_TRUE(classifyYuyv(lut, yuyv, Resolution::Full, classes).ok());
    const std::uint8_t *buffer = classes.data;
    ASSERT_TRUE(classifyYuyv(lut, yuyv, Resolution::Full, classes).ok());
    EXPECT_EQ(classes.data, buffer) << "a second frame of the same size must not reallocate";

    cv::Mat odd(4, 5, CV_8UC2);
    Status s = classifyYuyv(lut, odd, Resolution::Full, classes);
    EXPECT_FALSE(s.ok());
    EXPECT_NE(s.message().find("odd"), std::string::npos);
    EXPECT_FALSE(classifyYuyv(lut, cv::Mat(4, 4, CV_8UC3), Resolution::Full, classes).ok());
    EXPECT_FALSE(classifyBgr(lut, cv::Mat(), Resolution::Full, classes).ok());
}

TEST(Blobs, ShapesGiveExactAreaBoxCentroidAndRunCount)
{
    cv::Mat classes(40, 60, CV_8UC1, cv::Scalar(0));
    // A filled rectangle of class 1, rows 5..14, columns 10..29.
    classes(cv::Rect(10, 5, 20, 10)).setTo(1);
    // A 'U' of class 2: two legs joined at the bottom only (union-find must merge late).
    classes(cv::Rect(40, 20, 3, 15)).setTo(2);
    classes(cv::Rect(52, 20, 3, 15)).setTo(2);
    classes(cv::Rect(40, 32, 15, 3)).setTo(2);
    // A class-3 square touching the rectangle: same pixels adjacent, other class, separate blob.
    classes(cv::Rect(30, 5, 4, 4)).setTo(3);
    // Diagonal neighbours are not 4-connected.
    classes.at<ClassId>(0, 0) = 4;
    classes.at<ClassId>(1, 1) = 4;

    BlobFinder finder;
    finder.find(classes);
    const auto &blobs = finder.blobs();
    ASSERT_EQ(blobs.size(), 5u);
    auto byClass = [&](ClassId c) {
        std::vector<Blob> out;
        for (const Blob &b : blobs)
            if (b.cls == c)
                out.push_back(b);
        return out;
    };
    const Blob r = byClass(1).at(0);
    EXPECT_EQ(r.area_px, 200);
    EXPECT_EQ(r.runs, 10);
    EXPECT_EQ(r.min_u, 10);
    EXPECT_EQ(r.max_u, 29);
    EXPECT_EQ(r.min_v, 5);
    EXPECT_EQ(r.max_v, 14);
    EXPECT_DOUBLE_EQ(r.centroid_u, 19.5);
    EXPECT_DOUBLE_EQ(r.centroid_v, 9.5);
    EXPECT_DOUBLE_EQ(r.fillRatio(), 1.0);

    ASSERT_EQ(byClass(2).size(), 1u) << "the U's legs must be merged into one blob";
    const Blob u = byClass(2).at(0);
    EXPECT_EQ(u.area_px, 3 * 15 * 2 + 9 * 3);
    EXPECT_EQ(u.runs, 12 * 2 + 3);
    EXPECT_EQ(u.width(), 15);
    EXPECT_EQ(u.height(), 15);
    EXPECT_EQ(byClass(3).at(0).area_px, 16);
    EXPECT_EQ(byClass(4).size(), 2u);

    finder.find(classes, 17);
    EXPECT_EQ(finder.blobs().size(), 2u);
}

TEST(Blobs, MatchOpenCvConnectedComponentsOnRandomImages)
{
    // Every class's 4-connected components, counted and sized by OpenCV, must equal ours.
    std::mt19937 rng(21);
    BlobFinder finder;
    for (int trial = 0; trial < 5; ++trial) {
        cv::Mat small(30, 40, CV_8UC1);
        cv::randu(small, 0, 3);
        cv::Mat classes;
        cv::resize(small, classes, cv::Size(160, 120), 0, 0, cv::INTER_NEAREST);
        cv::Mat noise(120, 160, CV_8UC1);
        cv::randu(noise, 0, 3);
        cv::Mat sprinkle = noise == 0;
        noise.copyTo(classes, sprinkle);
        finder.find(classes);
        for (int c = 1; c < 3; ++c) {
            cv::Mat labels, stats, centroids;
            const int n = cv::connectedComponentsWithStats(classes == c, labels, stats, centroids, 4);
            std::multiset<int> theirs, ours;
            for (int k = 1; k < n; ++k)
                theirs.insert(stats.at<int>(k, cv::CC_STAT_AREA));
            for (const Blob &b : finder.blobs())
                if (b.cls == c)
                    ours.insert(b.area_px);
            EXPECT_EQ(ours, theirs) << "trial " << trial << " class " << c;
        }
    }
}
