#include "hm/core/blobs.h"

#include <algorithm>
#include <cstring>

namespace hm {

namespace {

// Grows a per-run or per-set buffer; never shrinks it, so later frames reuse it.
template <typename T>
void grow(std::vector<T> &v, std::size_t n)
{
    if (v.size() < n)
        v.resize(n);
}

} // namespace

std::int32_t BlobFinder::root(std::int32_t i)
{
    // Path halving: every visited run points to its grandparent, which keeps the trees flat
    // without a second pass.
    std::int32_t *parent = m_parent.data();
    while (parent[i] != i) {
        parent[i] = parent[parent[i]];
        i = parent[i];
    }
    return i;
}

void BlobFinder::find(const cv::Mat &classes, int min_area_px)
{
    m_run_count = 0;
    m_blobs.clear();
    m_row_start.resize(std::size_t(classes.rows) + 1);
    if (classes.empty() || classes.type() != CV_8UC1) {
        std::fill(m_row_start.begin(), m_row_start.end(), 0);
        return;
    }

    // 1. Runs per row, without a branch per pixel: every pixel writes the run it would close
    //    into the next slot, and the slot is kept (the write pointer advances) only where the
    //    class changes and the closed run is not unknown. A noise frame (a run every pixel or
    //    two) would otherwise mispredict at nearly every pixel.
    grow(m_runs, classes.total() + 1);
    grow(m_parent, classes.total() + 1);
    Run *const first = m_runs.data();
    Run *o = first;
    for (int v = 0; v < classes.rows; ++v) {
        m_row_start[std::size_t(v)] = std::int32_t(o - first);
        const ClassId *p = classes.ptr<ClassId>(v);
        const int w = classes.cols;
        ClassId c = p[0];
        int start = 0;
        for (int u = 1; u < w; ++u) {
            // Inside a long run (most of a real frame) eight pixels at a time. The test is
            // predictable both ways: nearly always true in a run, nearly never in noise.
            if (u + 8 <= w) {
                std::uint64_t x;
                std::memcpy(&x, p + u, 8);
                if (x == 0x0101010101010101ull * c) {
                    u += 7;
                    continue;
                }
            }
            const ClassId d = p[u];
            *o = Run{v, start, u, c, -1};
            const bool boundary = d != c;
            o += int(boundary & (c != kUnknownClass));
            start = boundary ? u : start;
            c = d;
        }
        *o = Run{v, start, w, c, -1};
        o += int(c != kUnknownClass);
    }
    m_run_count = std::size_t(o - first);
    m_row_start[std::size_t(classes.rows)] = std::int32_t(m_run_count);
    const std::size_t n = m_run_count;
    std::int32_t *parent = m_parent.data();
    for (std::size_t i = 0; i < n; ++i)
        parent[i] = std::int32_t(i);

    // 2. Union-find: walk each row's runs against the previous row's in column order; runs of one
    // class that share a column are joined. The smaller index becomes the root, so a set's root
    // is its first run in raster order.
    const Run *runs = m_runs.data();
    for (int v = 1; v < classes.rows; ++v) {
        std::int32_t a = m_row_start[std::size_t(v - 1)], a_end = m_row_start[std::size_t(v)];
        std::int32_t b = a_end, b_end = m_row_start[std::size_t(v + 1)];
        while (a < a_end && b < b_end) {
            const Run &ra = runs[a];
            const Run &rb = runs[b];
            if (ra.cls == rb.cls && ra.start < rb.end && rb.start < ra.end) {
                const std::int32_t x = root(a), y = root(b);
                // Link the larger root under the smaller (no branch on which is which).
                parent[std::max(x, y)] = std::min(x, y);
            }
            // Advance whichever run ends first; both when they end together.
            const std::int32_t ea = ra.end, eb = rb.end;
            a += ea <= eb;
            b += eb <= ea;
        }
    }

    // 3. Statistics, straight into one Blob record per set. Roots have the smallest index of
    //    their set, so in index order a run's parent is already resolved to its root when the run
    //    is reached: one assignment flattens the whole forest. Until step 4 the centroid fields
    //    hold sums (2 x sum of u, sum of v; exact in a double up to 2^53).
    grow(m_label, n);
    std::int32_t *label = m_label.data();
    Run *out = m_runs.data();
    m_blobs.reserve(n);
    for (std::size_t i = 0; i < n; ++i) {
        Run &run = out[i];
        const std::int32_t len = run.end - run.start;
        std::int32_t p = parent[i];
        if (std::size_t(p) == i) {
            Blob blob;
            blob.cls = run.cls;
            blob.area_px = len;
            blob.runs = 1;
            blob.min_u = run.start;
            blob.max_u = run.end - 1;
            blob.min_v = blob.max_v = run.row;
            blob.centroid_u = double(std::int64_t(run.start + run.end - 1) * len);
            blob.centroid_v = double(std::int64_t(run.row) * len);
            run.blob = label[i] = std::int32_t(m_blobs.size());
            m_blobs.push_back(blob);
            continue;
        }
        p = parent[p]; // a root, see above
        parent[i] = p;
        const std::int32_t s = label[p];
        run.blob = s;
        Blob &blob = m_blobs[std::size_t(s)];
        blob.area_px += len;
        ++blob.runs;
        blob.min_u = std::min(blob.min_u, run.start);
        blob.max_u = std::max(blob.max_u, run.end - 1);
        blob.max_v = run.row; // rows never decrease with the run index
        blob.centroid_u += double(std::int64_t(run.start + run.end - 1) * len);
        blob.centroid_v += double(std::int64_t(run.row) * len);
    }

    // 4. Centroids, and the small blobs dropped in place (label then maps old -> new index).
    const std::size_t sets = m_blobs.size();
    std::size_t kept = 0;
    for (std::size_t b = 0; b < sets; ++b) {
        Blob &blob = m_blobs[b];
        if (blob.area_px < min_area_px) {
            label[b] = -1;
            continue;
        }
        blob.centroid_u = 0.5 * blob.centroid_u / blob.area_px;
        blob.centroid_v = blob.centroid_v / blob.area_px;
        label[b] = std::int32_t(kept);
        if (kept != b) // only once a blob was dropped does anything move
            m_blobs[kept] = blob;
        ++kept;
    }
    m_blobs.resize(kept);
    if (kept < sets)
        for (std::size_t i = 0; i < n; ++i)
            out[i].blob = label[std::size_t(out[i].blob)];
}

} // namespace hm
