#include "hm/core/yuyv.h"

#include <cstdint>

namespace hm {

namespace {

// BT.601 full range (the JFIF/JPEG YCbCr matrix): the Nao's cameras deliver Y, U and V over the
// whole 0..255 range, not the 16..235 "studio" range of broadcast BT.601. Coefficients are fixed
// point with 16 fractional bits; each row of the forward matrix is rounded so that it sums exactly
// to 65536 (Y) or 0 (U, V), which keeps grey levels exact: white is (255, 128, 128), black
// (0, 128, 128).
constexpr int kShift = 16;
constexpr int kHalf = 1 << (kShift - 1);

constexpr int kYr = 19595; // 0.299
constexpr int kYg = 38470; // 0.587
constexpr int kYb = 7471;  // 0.114
static_assert(kYr + kYg + kYb == 1 << kShift, "Y row must sum to one");

constexpr int kUr = -11059; // -0.168736
constexpr int kUg = -21709; // -0.331264
constexpr int kUb = 32768;  //  0.5
static_assert(kUr + kUg + kUb == 0, "U row must sum to zero");

constexpr int kVr = 32768;  //  0.5
constexpr int kVg = -27439; // -0.418688
constexpr int kVb = -5329;  // -0.081312
static_assert(kVr + kVg + kVb == 0, "V row must sum to zero");

constexpr int kRv = 91881;  // 1.402
constexpr int kGu = -22554; // -0.344136
constexpr int kGv = -46802; // -0.714136
constexpr int kBu = 116130; // 1.772

inline std::uint8_t clampByte(int value)
{
    return static_cast<std::uint8_t>(value < 0 ? 0 : (value > 255 ? 255 : value));
}

// Round-half-up division by 2^shift that is also correct for negative numerators (a right shift
// of a negative int is only guaranteed to be arithmetic from C++20 on).
inline int roundShift(int value, int shift)
{
    const int half = 1 << (shift - 1);
    return value >= 0 ? (value + half) >> shift : -((-value + half - 1) >> shift);
}

} // namespace

cv::Mat bgrToYuyv(const cv::Mat &bgr)
{
    // An empty result reports invalid input: the header's API returns a plain cv::Mat and core
    // never lets exceptions cross its boundary.
    if (bgr.empty() || bgr.type() != CV_8UC3 || bgr.cols % 2 != 0)
        return {};

    cv::Mat yuyv(bgr.rows, bgr.cols, CV_8UC2);
    const int pairs = bgr.cols / 2;
    for (int row = 0; row < bgr.rows; ++row) {
        const std::uint8_t *in = bgr.ptr<std::uint8_t>(row);
        std::uint8_t *out = yuyv.ptr<std::uint8_t>(row);
        for (int pair = 0; pair < pairs; ++pair, in += 6, out += 4) {
            const int b0 = in[0], g0 = in[1], r0 = in[2];
            const int b1 = in[3], g1 = in[4], r1 = in[5];
            out[0] = clampByte((kYr * r0 + kYg * g0 + kYb * b0 + kHalf) >> kShift);
            out[2] = clampByte((kYr * r1 + kYg * g1 + kYb * b1 + kHalf) >> kShift);
            // The chroma of a pair is the mean of both pixels' chroma; the matrix is linear, so
            // it is computed once from the summed colours (one more fractional bit for the /2).
            const int r = r0 + r1, g = g0 + g1, b = b0 + b1;
            out[1] = clampByte(roundShift(kUr * r + kUg * g + kUb * b, kShift + 1) + 128);
            out[3] = clampByte(roundShift(kVr * r + kVg * g + kVb * b, kShift + 1) + 128);
        }
    }
    return yuyv;
}

cv::Mat yuyvToBgr(const cv::Mat &yuyv)
{
    if (yuyv.empty() || yuyv.type() != CV_8UC2 || yuyv.cols % 2 != 0)
        return {};

    cv::Mat bgr(yuyv.rows, yuyv.cols, CV_8UC3);
    const int pairs = yuyv.cols / 2;
    for (int row = 0; row < yuyv.rows; ++row) {
        const std::uint8_t *in = yuyv.ptr<std::uint8_t>(row);
        std::uint8_t *out = bgr.ptr<std::uint8_t>(row);
        for (int pair = 0; pair < pairs; ++pair, in += 4, out += 6) {
            const int u = in[1] - 128;
            const int v = in[3] - 128;
            // Both pixels of a pair share their chroma (nearest-neighbour upsampling): cheap and
            // never invents colours at edges, which matters for colour-table editing.
            const int dr = kRv * v;
            const int dg = kGu * u + kGv * v;
            const int db = kBu * u;
            for (int k = 0; k < 2; ++k) {
                const int y = in[2 * k] << kShift;
                out[3 * k + 0] = clampByte(roundShift(y + db, kShift));
                out[3 * k + 1] = clampByte(roundShift(y + dg, kShift));
                out[3 * k + 2] = clampByte(roundShift(y + dr, kShift));
            }
        }
    }
    return bgr;
}

} // namespace hm
