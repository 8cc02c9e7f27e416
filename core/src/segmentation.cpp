#include "hm/core/segmentation.h"

#include <opencv2/imgproc.hpp>

#include <cstdint>
#include <cstring>

#if defined(__SSE2__)
#include <emmintrin.h>
#endif

namespace hm {

namespace {

Status prepare(const cv::Mat &frame, int type, Resolution resolution, cv::Mat &classes)
{
    if (frame.empty() || frame.type() != type)
        return makeError(type == CV_8UC2 ? "classifyYuyv needs a CV_8UC2 YUYV frame"
                                         : "classifyBgr needs a CV_8UC3 BGR frame");
    if (frame.cols % 2 != 0 && (type == CV_8UC2 || resolution == Resolution::Half))
        return makeError("frame width " + std::to_string(frame.cols) + " is odd");
    if (resolution == Resolution::Half && frame.rows % 2 != 0)
        return makeError("half resolution needs an even frame height, not " +
                         std::to_string(frame.rows));
    // create() is a no-op when the buffer already has this size and type.
    classes.create(classImageSize(frame.size(), resolution), CV_8UC1);
    return Status::success();
}

} // namespace

cv::Size classImageSize(cv::Size frame, Resolution resolution)
{
    return resolution == Resolution::Half ? cv::Size(frame.width / 2, frame.height / 2) : frame;
}

Status classifyYuyv(const ColourLut &lut, const cv::Mat &yuyv, Resolution resolution,
                    cv::Mat &classes)
{
    if (Status s = prepare(yuyv, CV_8UC2, resolution, classes); !s)
        return s;
    // The (u', v', y') copy of the table: a pair's two lookups share a cache line.
    const ClassId *table = lut.dataUvy();
    const int s = lut.shift();
    const int bits = lut.bits();
    const int pairs = yuyv.cols / 2;
    if (resolution == Resolution::Full) {
        for (int row = 0; row < yuyv.rows; ++row) {
            const std::uint8_t *in = yuyv.ptr<std::uint8_t>(row);
            ClassId *out = classes.ptr<ClassId>(row);
            // Two pairs (8 bytes in, 4 classes out) per step: one 64-bit load and one 32-bit
            // store instead of eight byte loads and four byte stores; the chroma part of the
            // index is shared by a pair's two pixels. memcpy keeps the unaligned access legal.
            int p = 0;
#if defined(__SSE2__)
            // Four pairs (16 bytes, 8 pixels) per step: the table indices are computed in SSE2
            // lanes (shifts and masks for 8 pixels at once), then 8 scalar lookups. Every
            // x86-64 CPU, the Nao's Atom included, has SSE2.
            const __m128i low_byte = _mm_set1_epi16(0x00FF);
            const __m128i low_half = _mm_set1_epi32(0xFFFF);
            for (; p + 4 <= pairs; p += 4, in += 16, out += 8) {
                const __m128i x = _mm_loadu_si128(reinterpret_cast<const __m128i *>(in));
                // 16-bit lanes: Y of pixel 0..7 (shifted to y'), and U0 V0 U1 V1 ... (to u', v').
                const __m128i y = _mm_srli_epi16(_mm_and_si128(x, low_byte), s);
                const __m128i c = _mm_srli_epi16(x, 8 + s);
                // 32-bit lane k: ((u'_k << bits) | v'_k) << bits, the (u', v') row of pair k.
                const __m128i uv = _mm_and_si128(
                    _mm_or_si128(_mm_slli_epi32(c, bits), _mm_srli_epi32(c, 16)), low_half);
                const __m128i row_start = _mm_slli_epi32(uv, bits);
                alignas(16) std::uint32_t even[4], odd[4];
                _mm_store_si128(reinterpret_cast<__m128i *>(even),
                                _mm_or_si128(row_start, _mm_and_si128(y, low_half)));
                _mm_store_si128(reinterpret_cast<__m128i *>(odd),
                                _mm_or_si128(row_start, _mm_srli_epi32(y, 16)));
                const std::uint64_t k = std::uint64_t(table[even[0]]) |
                                        std::uint64_t(table[odd[0]]) << 8 |
                                        std::uint64_t(table[even[1]]) << 16 |
                                        std::uint64_t(table[odd[1]]) << 24 |
                                        std::uint64_t(table[even[2]]) << 32 |
                                        std::uint64_t(table[odd[2]]) << 40 |
                                        std::uint64_t(table[even[3]]) << 48 |
                                        std::uint64_t(table[odd[3]]) << 56;
                std::memcpy(out, &k, 8); // little-endian byte order = pixel order
            }
#endif
            for (; p + 2 <= pairs; p += 2, in += 8, out += 4) {
                std::uint64_t w;
                std::memcpy(&w, in, 8);
                const auto byte = [w](int k) { return std::uint32_t(w >> (8 * k)) & 0xFFu; };
                const ClassId *t0 = table + ((((byte(1) >> s) << bits) | (byte(3) >> s)) << bits);
                const ClassId *t1 = table + ((((byte(5) >> s) << bits) | (byte(7) >> s)) << bits);
                const std::uint32_t c = std::uint32_t(t0[byte(0) >> s]) |
                                        std::uint32_t(t0[byte(2) >> s]) << 8 |
                                        std::uint32_t(t1[byte(4) >> s]) << 16 |
                                        std::uint32_t(t1[byte(6) >> s]) << 24;
                std::memcpy(out, &c, 4); // little-endian byte order = pixel order
            }
            for (; p < pairs; ++p, in += 4, out += 2) {
                const ClassId *t = table + ((((std::uint32_t(in[1]) >> s) << bits) | (in[3] >> s)) << bits);
                out[0] = t[in[0] >> s];
                out[1] = t[in[2] >> s];
            }
        }
    } else {
        for (int row = 0; row < classes.rows; ++row) {
            const std::uint8_t *in = yuyv.ptr<std::uint8_t>(2 * row);
            ClassId *out = classes.ptr<ClassId>(row);
            for (int p = 0; p < pairs; ++p, in += 4) {
                const int y = (in[0] + in[2] + 1) >> 1;
                out[p] = table[(((std::uint32_t(in[1] >> s) << bits) | (in[3] >> s)) << bits) |
                               std::uint32_t(y >> s)];
            }
        }
    }
    return Status::success();
}

Status classifyBgr(const ColourLut &lut, const cv::Mat &bgr, Resolution resolution,
                   cv::Mat &classes)
{
    if (Status s = prepare(bgr, CV_8UC3, resolution, classes); !s)
        return s;
    const int step = resolutionStep(resolution);
    for (int row = 0; row < classes.rows; ++row) {
        const std::uint8_t *in = bgr.ptr<std::uint8_t>(row * step);
        ClassId *out = classes.ptr<ClassId>(row);
        for (int u = 0; u < classes.cols; ++u, in += 3 * step)
            out[u] = lut.classify(yuvFromBgr(in[0], in[1], in[2]));
    }
    return Status::success();
}

Status classifyFrame(const ColourLut &lut, const cv::Mat &frame, Resolution resolution,
                     cv::Mat &classes)
{
    if (frame.type() == CV_8UC3)
        return classifyBgr(lut, frame, resolution, classes);
    return classifyYuyv(lut, frame, resolution, classes);
}

cv::Mat renderClasses(const ColourLut &lut, const cv::Mat &classes, const cv::Mat &under)
{
    cv::Mat out(classes.size(), CV_8UC3, cv::Scalar(0, 0, 0));
    const bool has_under = !under.empty() && under.type() == CV_8UC3 && under.size() == classes.size();
    for (int v = 0; v < classes.rows; ++v) {
        const ClassId *c = classes.ptr<ClassId>(v);
        cv::Vec3b *o = out.ptr<cv::Vec3b>(v);
        const cv::Vec3b *b = has_under ? under.ptr<cv::Vec3b>(v) : nullptr;
        for (int u = 0; u < classes.cols; ++u) {
            if (c[u] == kUnknownClass || c[u] >= lut.classes().size()) {
                if (b)
                    o[u] = cv::Vec3b(b[u][0] / 3, b[u][1] / 3, b[u][2] / 3);
                continue;
            }
            const ColourClass &k = lut.classes().at(c[u]);
            o[u] = cv::Vec3b(k.display_b, k.display_g, k.display_r);
        }
    }
    return out;
}

} // namespace hm
