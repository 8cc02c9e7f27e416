#include "hm/core/blobs.h"

#include <algorithm>

#if defined(__SSE2__)
#include <emmintrin.h>
#endif

namespace hm {

namespace {

// Grows a buffer; never shrinks it, so later frames reuse it.
template <typename T>
void grow(std::vector<T> &v, std::size_t n)
{
    if (v.size() < n)
        v.resize(n);
}

constexpr int kChunk = 32; // columns per mask word

// Masks of the n (<= kChunk) columns of a row from `base` on. Bit k is for column base + k: in
// `starts` set where a run starts after another (the class differs from the column to the left;
// never for column 0), in `unknown` where the pixel is unknown, in `same` where the pixel is
// known and the pixel above (`above` is null in the first row) has its class.
void chunkMasks(const ClassId *row, const ClassId *above, int base, int n, std::uint32_t &starts,
                std::uint32_t &same, std::uint32_t &unknown)
{
#if defined(__SSE2__)
    if (n == kChunk) {
        const auto load = [](const ClassId *p) {
            return _mm_loadu_si128(reinterpret_cast<const __m128i *>(p));
        };
        const auto bits = [](__m128i lo, __m128i hi) {
            const auto half = [](__m128i x) { return std::uint32_t(_mm_movemask_epi8(x)); };
            return half(lo) | (half(hi) << 16);
        };
        const __m128i cur0 = load(row + base), cur1 = load(row + base + 16);
        const __m128i left0 = base == 0 ? _mm_slli_si128(cur0, 1) : load(row + base - 1);
        const __m128i left1 = load(row + base + 15);
        starts = ~bits(_mm_cmpeq_epi8(cur0, left0), _mm_cmpeq_epi8(cur1, left1));
        starts &= ~std::uint32_t(base == 0);
        const __m128i none = _mm_set1_epi8(char(kUnknownClass));
        const __m128i unknown0 = _mm_cmpeq_epi8(cur0, none), unknown1 = _mm_cmpeq_epi8(cur1, none);
        unknown = bits(unknown0, unknown1);
        same = 0;
        if (above)
            same = bits(_mm_andnot_si128(unknown0, _mm_cmpeq_epi8(cur0, load(above + base))),
                        _mm_andnot_si128(unknown1, _mm_cmpeq_epi8(cur1, load(above + base + 16))));
        return;
    }
#endif
    starts = 0;
    same = 0;
    unknown = 0;
    for (int k = 0; k < n; ++k) {
        const int u = base + k;
        const ClassId c = row[u];
        starts |= std::uint32_t(u > 0 && c != row[u - 1]) << k;
        unknown |= std::uint32_t(c == kUnknownClass) << k;
        if (above)
            same |= std::uint32_t(c != kUnknownClass && c == above[u]) << k;
    }
}

// Index of the lowest set bit of x != 0.
int lowestBit(std::uint32_t x)
{
    return __builtin_ctz(x);
}

// Set bits of each byte value (without -mpopcnt, __builtin_popcount is a library call).
struct BitCounts {
    std::uint8_t of[256];
    constexpr BitCounts() : of()
    {
        for (int i = 1; i < 256; ++i)
            of[i] = std::uint8_t((i & 1) + of[i / 2]);
    }
};
constexpr BitCounts kBitCounts;

int bitCount(std::uint32_t x)
{
    return kBitCounts.of[x & 0xffu] + kBitCounts.of[(x >> 8) & 0xffu] +
           kBitCounts.of[(x >> 16) & 0xffu] + kBitCounts.of[x >> 24];
}

// At most two bits set.
bool fewBits(std::uint32_t x)
{
    x &= x - 1;
    return (x & (x - 1)) == 0;
}

} // namespace

std::int32_t BlobFinder::root(std::int32_t i)
{
    // A run points at its root, or one step short of it, nearly always: two steps without a
    // branch, then path halving for the rare deeper run.
    std::int32_t *parent = m_parent.data();
    std::int32_t r = parent[parent[i]];
    while (parent[r] != r) {
        parent[r] = parent[parent[r]];
        r = parent[r];
    }
    return r;
}

int BlobFinder::join(std::int32_t above, std::int32_t below)
{
    // The smaller index becomes the root, so a set's root is its first run in raster order.
    std::int32_t *parent = m_parent.data();
    const std::int32_t x = root(above), y = root(below);
    const std::int32_t lo = std::min(x, y);
    parent[std::max(x, y)] = lo;
    parent[above] = lo;
    parent[below] = lo;
    return int(x != y);
}

void BlobFinder::find(const cv::Mat &classes, int min_area_px)
{
    m_run_count = 0;
    m_row_start.resize(std::size_t(classes.rows) + 1);
    if (classes.empty() || classes.type() != CV_8UC1) {
        m_blobs.clear();
        std::fill(m_row_start.begin(), m_row_start.end(), 0);
        return;
    }
    const int w = classes.cols, h = classes.rows;
    const int chunks = (w + kChunk - 1) / kChunk;
    grow(m_end, classes.total());
    grow(m_parent, classes.total());
    grow(m_chunks, 2 * std::size_t(chunks));
    std::int32_t *const end = m_end.data();
    std::int32_t *const parent = m_parent.data();

    // 1. Per row: the internal runs, then their joins with the row above, both on masks of 32
    //    columns. A stretch of a run (most of a real frame) costs nothing but its masks; a chunk
    //    with many starts (noise) is done without a branch per column, which would mispredict
    //    at nearly every one.
    std::int32_t next = 0; // first internal run of the row
    // Sets of known runs, counted exactly so that step 2 can size the blobs first: each known
    // run starts one, each join of two different sets ends one.
    std::int32_t sets = 0;
    for (int v = 0; v < h; ++v) {
        const ClassId *row = classes.ptr<ClassId>(v);
        const ClassId *above = v > 0 ? classes.ptr<ClassId>(v - 1) : nullptr;
        Chunk *const chunk = m_chunks.data() + std::size_t(v & 1) * std::size_t(chunks);
        const Chunk *const chunk_above =
            m_chunks.data() + std::size_t((v & 1) ^ 1) * std::size_t(chunks);
        m_row_start[std::size_t(v)] = next;
        std::int32_t cur = next; // run of the current column
        parent[cur] = cur;
        sets += 1 - std::int32_t(row[0] == kUnknownClass);
        for (int c = 0; c < chunks; ++c) {
            const int base = c * kChunk;
            const int n = std::min(kChunk, w - base);
            std::uint32_t starts, same, unknown;
            chunkMasks(row, above, base, n, starts, same, unknown);
            chunk[c] = Chunk{starts, same, cur};
            if (starts == 0)
                continue;
            if (fewBits(starts)) { // a run's end (or two)
                std::uint32_t s = starts;
                do {
                    const int k = lowestBit(s);
                    s &= s - 1;
                    end[cur] = base + k;
                    ++cur;
                    parent[cur] = cur;
                    sets += 1 - std::int32_t((unknown >> k) & 1u);
                } while (s);
                continue;
            }
            // Every column writes the end its run has so far and advances where a run starts
            // (the run before the chunk may end at its first column).
            sets += bitCount(starts & ~unknown);
            end[cur] = base;
            if (n == kChunk) {
#pragma GCC unroll 32
                for (int k = 0; k < kChunk; ++k) {
                    cur += std::int32_t((starts >> k) & 1u);
                    end[cur] = base + k + 1;
                    parent[cur] = cur;
                }
            } else {
                for (int k = 0; k < n; ++k) {
                    cur += std::int32_t((starts >> k) & 1u);
                    end[cur] = base + k + 1;
                    parent[cur] = cur;
                }
            }
        }
        end[cur] = w;
        next = cur + 1;
        if (!above)
            continue;
        // A pixel of the class of the one above joins their two runs (4-connectivity). If the
        // pixel to its left matched too and no run starts here (then none starts above either),
        // it joined the same two runs already: only the first column of each contact is joined.
        // The run of column base + k is the chunk's first run plus the starts up to k.
        std::uint32_t carry = 0; // `same` of the column left of the chunk
        for (int c = 0; c < chunks; ++c) {
            const Chunk &b = chunk[c], &a = chunk_above[c];
            std::uint32_t joins = b.same & (~((b.same << 1) | carry) | b.starts);
            carry = (b.same >> (kChunk - 1)) & 1u;
            while (joins) {
                const std::uint32_t upto = (2u << lowestBit(joins)) - 1u;
                joins &= joins - 1;
                const std::int32_t run_above = a.run + bitCount(a.starts & upto);
                sets -= join(run_above, b.run + bitCount(b.starts & upto));
            }
        }
    }
    m_row_start[std::size_t(h)] = next;
    const std::size_t n = std::size_t(next);

    // 2. Statistics, straight into one Blob record per set, and the output runs (unknown ones
    //    left out). A set's root is its smallest index, so in index order a run's parent is done
    //    before the run: parent[] is overwritten with each run's blob as we go, and a run's blob
    //    is its parent's. The only branch is first run of a set or not.
    grow(m_runs, n);
    grow(m_multi_run_sets, n + 1);
    // One spare record: an unknown run writes a record it does not keep into the next set's.
    m_blobs.reserve(n + 1); // allocates only for a frame with more runs than any before
    m_blobs.resize(std::size_t(sets) + 1);
    Blob *const blobs = m_blobs.data();
    Run *const out = m_runs.data();
    std::int32_t *const multi = m_multi_run_sets.data();
    std::int32_t set = 0; // next set
    std::int32_t multi_count = 0;
    std::size_t o = 0;
    for (int v = 0; v < h; ++v) {
        const ClassId *row = classes.ptr<ClassId>(v);
        std::int32_t start = 0;
        const std::int32_t first = m_row_start[std::size_t(v)];
        const std::int32_t last = m_row_start[std::size_t(v) + 1];
        for (std::int32_t i = first; i < last; ++i) {
            const std::int32_t e = end[i];
            const ClassId cls = row[start];
            const std::int32_t p = parent[i];
            const std::int32_t len = e - start;
            const bool known = cls != kUnknownClass;
            // Written for every run, kept (o advances) for known ones.
            Run &run = out[o];
            run.row = v;
            run.start = start;
            run.end = e;
            run.cls = cls;
            o += std::size_t(known);
            if (p == i) { // the first run of its set, or an unknown run (never joined)
                Blob &blob = blobs[set];
                blob.cls = cls;
                blob.area_px = len;
                blob.runs = 1;
                blob.min_u = start;
                blob.max_u = e - 1;
                blob.min_v = blob.max_v = v;
                // The centroid of a one-run blob, exactly what dividing the sums would give.
                blob.centroid_u = 0.5 * double(start + e - 1);
                blob.centroid_v = double(v);
                run.blob = parent[i] = set;
                set += std::int32_t(known);
            } else {
                const std::int32_t s = parent[p];
                run.blob = parent[i] = s;
                Blob &blob = blobs[s];
                // From the second run on, the centroid fields hold sums (2 x sum of u, sum of v;
                // exact in a double up to 2^53) until step 3 divides them.
                const bool second = blob.runs == 1;
                const double sum_u =
                    second ? double(std::int64_t(blob.min_u + blob.max_u) * blob.area_px)
                           : blob.centroid_u;
                const double sum_v =
                    second ? double(std::int64_t(blob.min_v) * blob.area_px) : blob.centroid_v;
                multi[multi_count] = s;
                multi_count += std::int32_t(second);
                blob.area_px += len;
                ++blob.runs;
                blob.min_u = std::min(blob.min_u, start);
                blob.max_u = std::max(blob.max_u, e - 1);
                blob.max_v = v; // rows never decrease with the run index
                blob.centroid_u = sum_u + double(std::int64_t(start + e - 1) * len);
                blob.centroid_v = sum_v + double(std::int64_t(v) * len);
            }
            start = e;
        }
    }
    m_run_count = o;
    m_blobs.resize(std::size_t(set));

    // 3. Centroids of the blobs of more than one run (the others have theirs).
    for (std::int32_t k = 0; k < multi_count; ++k) {
        Blob &blob = blobs[multi[k]];
        blob.centroid_u = 0.5 * blob.centroid_u / blob.area_px;
        blob.centroid_v = blob.centroid_v / blob.area_px;
    }

    // 4. Blobs smaller than the minimum dropped in place (parent[] then maps old -> new index).
    if (min_area_px <= 1)
        return; // every blob has a pixel
    std::int32_t *const kept_index = parent;
    std::size_t kept = 0;
    for (std::size_t b = 0; b < std::size_t(set); ++b) {
        if (blobs[b].area_px < min_area_px) {
            kept_index[b] = -1;
            continue;
        }
        kept_index[b] = std::int32_t(kept);
        if (kept != b) // only once a blob was dropped does anything move
            blobs[kept] = blobs[b];
        ++kept;
    }
    m_blobs.resize(kept);
    if (kept < std::size_t(set))
        for (std::size_t i = 0; i < o; ++i)
            out[i].blob = kept_index[std::size_t(out[i].blob)];
}

} // namespace hm
