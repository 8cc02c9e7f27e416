#include "hm/core/blobs.h"

#include <algorithm>

namespace hm {

std::int32_t BlobFinder::root(std::int32_t i)
{
    // Path halving: every visited run points to its grandparent, which keeps the trees flat
    // without a second pass.
    while (m_runs[std::size_t(i)].parent != i) {
        Run &r = m_runs[std::size_t(i)];
        r.parent = m_runs[std::size_t(r.parent)].parent;
        i = r.parent;
    }
    return i;
}

void BlobFinder::find(const cv::Mat &classes, int min_area_px)
{
    m_runs.clear();
    m_blobs.clear();
    m_row_start.resize(std::size_t(classes.rows) + 1);
    if (classes.empty() || classes.type() != CV_8UC1) {
        std::fill(m_row_start.begin(), m_row_start.end(), 0);
        return;
    }

    // 1. Runs per row.
    for (int v = 0; v < classes.rows; ++v) {
        m_row_start[std::size_t(v)] = std::int32_t(m_runs.size());
        const ClassId *p = classes.ptr<ClassId>(v);
        const int w = classes.cols;
        int u = 0;
        while (u < w) {
            const ClassId c = p[u];
            int e = u + 1;
            while (e < w && p[e] == c)
                ++e;
            if (c != kUnknownClass) {
                const auto index = std::int32_t(m_runs.size());
                m_runs.push_back(Run{v, u, e, c, index});
            }
            u = e;
        }
    }
    m_row_start[std::size_t(classes.rows)] = std::int32_t(m_runs.size());

    // 2. Union-find: walk each row's runs against the previous row's in column order; runs of one
    // class that share a column are joined. The smaller index becomes the root, so a blob's root
    // is its first run in raster order.
    for (int v = 1; v < classes.rows; ++v) {
        std::int32_t a = m_row_start[std::size_t(v - 1)], a_end = m_row_start[std::size_t(v)];
        std::int32_t b = a_end, b_end = m_row_start[std::size_t(v + 1)];
        while (a < a_end && b < b_end) {
            const Run &ra = m_runs[std::size_t(a)];
            const Run &rb = m_runs[std::size_t(b)];
            if (ra.cls == rb.cls && ra.start < rb.end && rb.start < ra.end) {
                const std::int32_t x = root(a), y = root(b);
                if (x != y) {
                    if (x < y)
                        m_runs[std::size_t(y)].parent = x;
                    else
                        m_runs[std::size_t(x)].parent = y;
                }
            }
            // Advance whichever run ends first; both when they end together.
            if (ra.end <= rb.end)
                ++a;
            if (rb.end <= ra.end)
                ++b;
        }
    }

    // 3. Statistics per root. Roots have the smallest index of their set, so in index order a
    //    run's parent is already resolved to its root when the run is reached: one assignment
    //    flattens the whole forest, and the parent slot then holds the blob index.
    const std::size_t n = m_runs.size();
    m_sum_u.clear();
    m_sum_v.clear();
    for (std::size_t i = 0; i < n; ++i) {
        Run &run = m_runs[i];
        std::int32_t b;
        if (std::size_t(run.parent) == i) {
            b = std::int32_t(m_blobs.size());
            Blob blob;
            blob.cls = run.cls;
            blob.min_u = run.start;
            blob.max_u = run.end - 1;
            blob.min_v = blob.max_v = run.row;
            m_blobs.push_back(blob);
            m_sum_u.push_back(0);
            m_sum_v.push_back(0);
            m_blob_of_root.resize(std::max(m_blob_of_root.size(), n));
            m_blob_of_root[i] = b;
        } else {
            const std::int32_t r = m_runs[std::size_t(run.parent)].parent; // a root, see above
            run.parent = r;
            b = m_blob_of_root[std::size_t(r)];
        }
        Blob &blob = m_blobs[std::size_t(b)];
        const int len = run.end - run.start;
        blob.area_px += len;
        ++blob.runs;
        blob.min_u = std::min(blob.min_u, run.start);
        blob.max_u = std::max(blob.max_u, run.end - 1);
        blob.max_v = std::max(blob.max_v, run.row);
        m_sum_u[std::size_t(b)] += std::int64_t(run.start + run.end - 1) * len; // 2 x sum of u
        m_sum_v[std::size_t(b)] += std::int64_t(run.row) * len;
    }
    std::size_t kept = 0;
    for (std::size_t b = 0; b < m_blobs.size(); ++b) {
        Blob blob = m_blobs[b];
        if (blob.area_px < min_area_px)
            continue;
        blob.centroid_u = 0.5 * double(m_sum_u[b]) / blob.area_px;
        blob.centroid_v = double(m_sum_v[b]) / blob.area_px;
        m_blobs[kept++] = blob;
    }
    m_blobs.resize(kept);
}

} // namespace hm
