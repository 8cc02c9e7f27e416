#include "hm/core/yuyv.h"

#include <gtest/gtest.h>
#include <opencv2/core.hpp>

#include <algorithm>
#include <cstdint>
#include <cstdlib>

namespace {

cv::Mat solid(int width, int height, const cv::Vec3b &bgr)
{
    return cv::Mat(height, width, CV_8UC3, cv::Scalar(bgr[0], bgr[1], bgr[2]));
}

/// A colour gradient whose two pixels of each horizontal pair are equal, so that chroma
/// subsampling loses nothing and only the conversion's rounding remains.
cv::Mat pairConstantGradient(int width, int height)
{
    cv::Mat bgr(height, width, CV_8UC3);
    for (int y = 0; y < height; ++y)
        for (int x = 0; x < width; ++x) {
            const int pair = x / 2;
            bgr.at<cv::Vec3b>(y, x) =
                cv::Vec3b(static_cast<std::uint8_t>((pair * 255) / (width / 2 - 1)),
                          static_cast<std::uint8_t>((y * 255) / (height - 1)),
                          static_cast<std::uint8_t>(255 - (pair * 7 + y * 3) % 256));
        }
    return bgr;
}

int maxAbsDifference(const cv::Mat &a, const cv::Mat &b)
{
    cv::Mat diff;
    cv::absdiff(a, b, diff);
    double max_value = 0.0;
    cv::minMaxLoc(diff.reshape(1), nullptr, &max_value);
    return static_cast<int>(max_value);
}

} // namespace

TEST(Yuyv, ByteLayoutIsY0U0Y1V0)
{
    // Two different pixels in one pair: Y per pixel, U and V shared, in the camera's byte order.
    cv::Mat bgr(1, 2, CV_8UC3);
    bgr.at<cv::Vec3b>(0, 0) = cv::Vec3b(255, 255, 255);
    bgr.at<cv::Vec3b>(0, 1) = cv::Vec3b(0, 0, 0);
    const cv::Mat yuyv = hm::bgrToYuyv(bgr);
    ASSERT_EQ(yuyv.type(), CV_8UC2);
    ASSERT_EQ(yuyv.cols, 2);
    const std::uint8_t *bytes = yuyv.ptr<std::uint8_t>(0);
    EXPECT_EQ(bytes[0], 255); // Y0
    EXPECT_EQ(bytes[1], 128); // U of the pair
    EXPECT_EQ(bytes[2], 0);   // Y1
    EXPECT_EQ(bytes[3], 128); // V of the pair
}

TEST(Yuyv, KnownValuesForWhiteBlackGreen)
{
    struct Case {
        cv::Vec3b bgr;
        std::uint8_t y, u, v;
        cv::Vec3b back; ///< what the 8-bit round trip gives (green loses a little to rounding)
    };
    const Case cases[] = {
        {{255, 255, 255}, 255, 128, 128, {255, 255, 255}},
        {{0, 0, 0}, 0, 128, 128, {0, 0, 0}},
        // Full-range BT.601: Y = 0.587*255 = 149.7, U = 128 - 0.331*255 = 43.5, V = 128 -
        // 0.419*255 = 21.2.
        {{0, 255, 0}, 150, 44, 21, {1, 255, 0}},
    };
    for (const Case &c : cases) {
        const cv::Mat yuyv = hm::bgrToYuyv(solid(4, 2, c.bgr));
        ASSERT_FALSE(yuyv.empty());
        for (int y = 0; y < yuyv.rows; ++y)
            for (int x = 0; x < yuyv.cols; ++x) {
                const cv::Vec2b px = yuyv.at<cv::Vec2b>(y, x);
                EXPECT_EQ(px[0], c.y) << "Y at " << x << "," << y;
                EXPECT_EQ(px[1], x % 2 == 0 ? c.u : c.v) << "chroma at " << x << "," << y;
            }
        const cv::Mat back = hm::yuyvToBgr(yuyv);
        ASSERT_EQ(back.type(), CV_8UC3);
        for (int y = 0; y < back.rows; ++y)
            for (int x = 0; x < back.cols; ++x)
                EXPECT_EQ(back.at<cv::Vec3b>(y, x), c.back) << "at " << x << "," << y;
    }
}

TEST(Yuyv, RoundTripOfPairConstantGradientIsWithinTwoLevels)
{
    const cv::Mat bgr = pairConstantGradient(64, 48);
    const cv::Mat back = hm::yuyvToBgr(hm::bgrToYuyv(bgr));
    ASSERT_EQ(back.size(), bgr.size());
    EXPECT_LE(maxAbsDifference(bgr, back), 2);
}

TEST(Yuyv, ChromaOfAPairIsTheMeanOfBothPixels)
{
    // Red next to blue: U and V are the mean of the two pixels' chroma, never the chroma of
    // only one of them (which would give 85 / 255 or 255 / 107).
    cv::Mat bgr(1, 2, CV_8UC3);
    bgr.at<cv::Vec3b>(0, 0) = cv::Vec3b(0, 0, 255); // red: U = 85.0, V = 255.5
    bgr.at<cv::Vec3b>(0, 1) = cv::Vec3b(255, 0, 0); // blue: U = 255.5, V = 107.3
    const cv::Mat yuyv = hm::bgrToYuyv(bgr);
    const std::uint8_t *bytes = yuyv.ptr<std::uint8_t>(0);
    // Exact means: U = (-0.168736*255 + 0.5*255)/2 + 128 = 170.2, V = (0.5*255 - 0.081312*255)/2
    // + 128 = 181.4.
    EXPECT_EQ(bytes[1], 170);
    EXPECT_EQ(bytes[3], 181);
}

TEST(Yuyv, WorksOnNonContinuousRegions)
{
    const cv::Mat big = pairConstantGradient(64, 48);
    const cv::Mat roi = big(cv::Rect(8, 4, 32, 20));
    ASSERT_FALSE(roi.isContinuous());
    const cv::Mat yuyv = hm::bgrToYuyv(roi);
    const cv::Mat expected = hm::bgrToYuyv(roi.clone());
    ASSERT_EQ(yuyv.size(), expected.size());
    EXPECT_EQ(maxAbsDifference(yuyv, expected), 0);

    const cv::Mat yuyv_big = hm::bgrToYuyv(big);
    const cv::Mat yuyv_roi = yuyv_big(cv::Rect(8, 4, 32, 20));
    EXPECT_EQ(maxAbsDifference(hm::yuyvToBgr(yuyv_roi), hm::yuyvToBgr(yuyv_roi.clone())), 0);
}

TEST(Yuyv, InvalidInputGivesEmptyMat)
{
    EXPECT_TRUE(hm::bgrToYuyv(cv::Mat()).empty());
    EXPECT_TRUE(hm::bgrToYuyv(solid(3, 2, {1, 2, 3})).empty()) << "odd width";
    EXPECT_TRUE(hm::bgrToYuyv(cv::Mat(2, 2, CV_8UC1, cv::Scalar(0))).empty()) << "wrong type";
    EXPECT_TRUE(hm::yuyvToBgr(cv::Mat(2, 3, CV_8UC2, cv::Scalar(0, 0))).empty()) << "odd width";
    EXPECT_TRUE(hm::yuyvToBgr(cv::Mat(2, 2, CV_8UC3, cv::Scalar(0))).empty()) << "wrong type";
}

TEST(Yuyv, SaturatedChromaIsClampedNotWrapped)
{
    // Y = 255 with extreme chroma would give components above 255 / below 0: clamp, never wrap.
    cv::Mat yuyv(1, 2, CV_8UC2);
    yuyv.at<cv::Vec2b>(0, 0) = cv::Vec2b(255, 0);
    yuyv.at<cv::Vec2b>(0, 1) = cv::Vec2b(0, 255);
    const cv::Mat bgr = hm::yuyvToBgr(yuyv);
    const cv::Vec3b bright = bgr.at<cv::Vec3b>(0, 0);
    const cv::Vec3b dark = bgr.at<cv::Vec3b>(0, 1);
    EXPECT_EQ(bright[0], 28);  // B = 255 + 1.772*(-128) = 28.2
    EXPECT_EQ(bright[2], 255); // R = 255 + 1.402*127 clamped
    EXPECT_EQ(dark[0], 0);     // B = 0 - 226.8 clamped
    EXPECT_EQ(dark[2], 178);   // R = 1.402*127 = 178.1
}
