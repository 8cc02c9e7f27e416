// Classification straight from YUYV and BGR, and runs + union-find blobs.
#include "hm/core/blobs.h"
#include "hm/core/lut.h"
#include "hm/core/lut_commands.h"
#include "hm/core/segmentation.h"
#include "hm/core/yuyv.h"

#include <gtest/gtest.h>

#include <opencv2/imgproc.hpp>

#include <cstring>
#include <random>
#include <set>
#include <string>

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

namespace {

// Every run and blob of `finder` after find(classes) checked against a plain labelling: the
// runs tile the known pixels (maximal, in raster order), and each blob is one of OpenCV's
// 4-connected components of its class with the same area, box, centroid and row segments.
void expectMatchesConnectedComponents(const cv::Mat &classes, const BlobFinder &finder,
                                      const std::string &what)
{
    SCOPED_TRACE(what);
    const std::vector<Blob> &blobs = finder.blobs();
    cv::Mat covered(classes.size(), CV_8UC1, cv::Scalar(0));
    int last_row = -1, last_end = 0;
    std::size_t next_blob = 0; // blobs come in raster order of their first run
    for (const Run &r : finder.runs()) {
        ASSERT_TRUE(r.row >= 0 && r.row < classes.rows && r.start >= 0 && r.start < r.end &&
                    r.end <= classes.cols)
            << "run " << r.row << ":" << r.start << "-" << r.end;
        ASSERT_TRUE(r.row > last_row || (r.row == last_row && r.start >= last_end))
            << "runs out of raster order at row " << r.row;
        last_row = r.row;
        last_end = r.end;
        const ClassId *row = classes.ptr<ClassId>(r.row);
        ASSERT_NE(r.cls, kUnknownClass);
        for (int u = r.start; u < r.end; ++u) {
            ASSERT_EQ(row[u], r.cls) << "row " << r.row << " column " << u;
            covered.at<std::uint8_t>(r.row, u) = 1;
        }
        EXPECT_TRUE(r.start == 0 || row[r.start - 1] != r.cls) << "run not maximal";
        EXPECT_TRUE(r.end == classes.cols || row[r.end] != r.cls) << "run not maximal";
        ASSERT_GE(r.blob, 0);
        ASSERT_LE(std::size_t(r.blob), next_blob) << "blob before its first run";
        ASSERT_LT(std::size_t(r.blob), blobs.size());
        EXPECT_EQ(blobs[std::size_t(r.blob)].cls, r.cls);
        next_blob += std::size_t(r.blob) == next_blob;
    }
    EXPECT_EQ(next_blob, blobs.size());
    EXPECT_EQ(cv::countNonZero(covered), cv::countNonZero(classes)) << "known pixels in no run";

    std::vector<int> label_of_blob(blobs.size(), -1);
    for (int c = 1; c < 256; ++c) {
        const cv::Mat mask = classes == c;
        if (cv::countNonZero(mask) == 0)
            continue;
        cv::Mat labels, stats, centroids;
        const int n = cv::connectedComponentsWithStats(mask, labels, stats, centroids, 4, CV_32S);
        std::vector<int> blob_of_label(std::size_t(n), -1), segments(std::size_t(n), 0);
        for (int v = 0; v < labels.rows; ++v)
            for (int u = 0; u < labels.cols; ++u) {
                const int l = labels.at<int>(v, u);
                if (l > 0 && (u == 0 || labels.at<int>(v, u - 1) != l))
                    ++segments[std::size_t(l)];
            }
        for (const Run &r : finder.runs()) {
            if (r.cls != c)
                continue;
            const int l = labels.at<int>(r.row, r.start);
            int &b = blob_of_label[std::size_t(l)];
            int &lb = label_of_blob[std::size_t(r.blob)];
            ASSERT_TRUE((b == -1 || b == r.blob) && (lb == -1 || lb == l))
                << "class " << c << ": blob " << r.blob << " and component " << l
                << " are not the same pixels";
            b = r.blob;
            lb = l;
        }
        for (int l = 1; l < n; ++l) {
            const int b = blob_of_label[std::size_t(l)];
            ASSERT_GE(b, 0) << "class " << c << ": component " << l << " has no blob";
            const Blob &blob = blobs[std::size_t(b)];
            EXPECT_EQ(blob.area_px, stats.at<int>(l, cv::CC_STAT_AREA));
            EXPECT_EQ(blob.min_u, stats.at<int>(l, cv::CC_STAT_LEFT));
            EXPECT_EQ(blob.min_v, stats.at<int>(l, cv::CC_STAT_TOP));
            EXPECT_EQ(blob.width(), stats.at<int>(l, cv::CC_STAT_WIDTH));
            EXPECT_EQ(blob.height(), stats.at<int>(l, cv::CC_STAT_HEIGHT));
            EXPECT_NEAR(blob.centroid_u, centroids.at<double>(l, 0), 1e-9);
            EXPECT_NEAR(blob.centroid_v, centroids.at<double>(l, 1), 1e-9);
            EXPECT_EQ(blob.runs, segments[std::size_t(l)]);
        }
    }
}

// Rows of runs of random lengths (up to a per-row maximum, so that long and short runs meet in
// one 32-column chunk), some rows a copy of the one above with a few pixels changed.
cv::Mat randomRunRows(int w, int h, int classes, std::mt19937 &rng)
{
    cv::Mat out(h, w, CV_8UC1);
    for (int v = 0; v < h; ++v) {
        auto *row = out.ptr<std::uint8_t>(v);
        if (v > 0 && rng() % 3 == 0) {
            std::memcpy(row, out.ptr<std::uint8_t>(v - 1), std::size_t(w));
            for (int k = int(rng() % 5); k > 0; --k)
                row[rng() % unsigned(w)] = std::uint8_t(rng() % unsigned(classes));
            continue;
        }
        const unsigned max_len = 1 + rng() % 40;
        for (int u = 0; u < w;) {
            const int len = 1 + int(rng() % max_len);
            const auto c = std::uint8_t(rng() % unsigned(classes));
            for (int k = 0; k < len && u < w; ++k)
                row[u++] = c;
        }
    }
    return out;
}

} // namespace

TEST(Blobs, EveryRunAndBlobMatchesOpenCvComponentsOnNoiseAndRandomRuns)
{
    // The extraction reads a row 32 columns at a time and has separate paths for chunks inside a
    // run, with one or two run starts, and with more (noise): widths around the chunk size, a
    // VGA noise frame and a view into a larger image (rows not contiguous) cover them all. One
    // finder for every image, as a stream reuses it.
    std::mt19937 rng(5);
    BlobFinder finder;
    const int widths[] = {1, 2, 17, 31, 32, 33, 63, 64, 65, 100, 161};
    for (int trial = 0; trial < 60; ++trial) {
        const int w = widths[trial % 11], h = 1 + int(rng() % 40);
        const int classes = 2 + trial % 7;
        cv::Mat image;
        if (trial % 3 == 0) {
            image.create(h, w, CV_8UC1);
            cv::randu(image, 0, classes);
        } else {
            image = randomRunRows(w, h, classes, rng);
        }
        if (trial % 5 == 4) // not contiguous
            image = randomRunRows(w + 7, h + 3, classes, rng)(cv::Rect(3, 2, w, h));
        finder.find(image);
        expectMatchesConnectedComponents(image, finder, "trial " + std::to_string(trial));
        if (HasFatalFailure())
            return;
    }
    cv::Mat noise(480, 640, CV_8UC1);
    cv::randu(noise, 0, 8);
    finder.find(noise);
    EXPECT_GT(finder.runs().size(), 200000u) << "not a noise frame";
    expectMatchesConnectedComponents(noise, finder, "VGA noise");
}

TEST(Blobs, MinimumAreaDropsExactlyTheSmallBlobsAndKeepsTheOthersUnchanged)
{
    // The kept blobs are the same records, in the same order, as without a minimum; runs of a
    // dropped blob say -1, the others point at their blob's new index.
    std::mt19937 rng(8);
    BlobFinder all, big;
    for (int trial = 0; trial < 20; ++trial) {
        const cv::Mat image = randomRunRows(17 + trial * 13, 30, 2 + trial % 5, rng);
        const int min_area = 2 + trial;
        all.find(image);
        big.find(image, min_area);
        std::vector<int> new_index(all.blobs().size(), -1);
        std::size_t kept = 0;
        for (std::size_t b = 0; b < all.blobs().size(); ++b) {
            const Blob &a = all.blobs()[b];
            if (a.area_px < min_area)
                continue;
            ASSERT_LT(kept, big.blobs().size());
            const Blob &k = big.blobs()[kept];
            EXPECT_TRUE(a.cls == k.cls && a.area_px == k.area_px && a.runs == k.runs &&
                        a.min_u == k.min_u && a.min_v == k.min_v && a.max_u == k.max_u &&
                        a.max_v == k.max_v && a.centroid_u == k.centroid_u &&
                        a.centroid_v == k.centroid_v)
                << "trial " << trial << " blob " << b;
            new_index[b] = int(kept++);
        }
        EXPECT_EQ(kept, big.blobs().size());
        ASSERT_EQ(all.runs().size(), big.runs().size());
        for (std::size_t i = 0; i < all.runs().size(); ++i)
            EXPECT_EQ(big.runs()[i].blob, new_index[std::size_t(all.runs()[i].blob)]);
    }
}
