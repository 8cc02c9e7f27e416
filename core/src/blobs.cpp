#include "hm/core/blobs.h"

#include <algorithm>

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
            if (c != kUnknownClass)
                m_runs.push_back(Run{v, u, e, c, -1});
            u = e;
        }
    }
    m_row_start[std::size_t(classes.rows)] = std::int32_t(m_runs.size());
    const std::size_t n = m_runs.size();
    grow(m_parent, n);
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

    // 3. Statistics per set, in flat arrays. Roots have the smallest index of their set, so in
    //    index order a run's parent is already resolved to its root when the run is reached: one
    //    assignment flattens the whole forest.
    grow(m_label, n);
    for (auto *v : {&m_area, &m_runs_of, &m_min_u, &m_max_u, &m_min_v, &m_max_v})
        grow(*v, n);
    grow(m_sum_u2, n);
    grow(m_sum_v, n);
    std::int32_t *label = m_label.data();
    std::int32_t *area = m_area.data(), *count = m_runs_of.data();
    std::int32_t *min_u = m_min_u.data(), *max_u = m_max_u.data();
    std::int32_t *min_v = m_min_v.data(), *max_v = m_max_v.data();
    std::int64_t *sum_u2 = m_sum_u2.data(), *sum_v = m_sum_v.data();
    std::int32_t sets = 0;
    for (std::size_t i = 0; i < n; ++i) {
        const Run &run = runs[i];
        const std::int32_t len = run.end - run.start;
        std::int32_t p = parent[i];
        if (std::size_t(p) == i) {
            const std::int32_t s = sets++;
            label[i] = s;
            area[s] = len;
            count[s] = 1;
            min_u[s] = run.start;
            max_u[s] = run.end - 1;
            min_v[s] = max_v[s] = run.row;
            sum_u2[s] = std::int64_t(run.start + run.end - 1) * len; // 2 x sum of u
            sum_v[s] = std::int64_t(run.row) * len;
            continue;
        }
        p = parent[p]; // a root, see above
        parent[i] = p;
        const std::int32_t s = label[p];
        area[s] += len;
        ++count[s];
        min_u[s] = std::min(min_u[s], run.start);
        max_u[s] = std::max(max_u[s], run.end - 1);
        max_v[s] = run.row; // rows never decrease with the run index
        sum_u2[s] += std::int64_t(run.start + run.end - 1) * len;
        sum_v[s] += std::int64_t(run.row) * len;
    }

    // 4. Blob records only for the kept sets; area[s] then holds the set's blob index (or -1).
    m_blobs.reserve(std::size_t(sets));
    for (std::int32_t s = 0; s < sets; ++s) {
        if (area[s] < min_area_px) {
            area[s] = -1;
            continue;
        }
        Blob blob;
        blob.cls = kUnknownClass; // set below from the root run
        blob.area_px = area[s];
        blob.runs = count[s];
        blob.min_u = min_u[s];
        blob.max_u = max_u[s];
        blob.min_v = min_v[s];
        blob.max_v = max_v[s];
        blob.centroid_u = 0.5 * double(sum_u2[s]) / area[s];
        blob.centroid_v = double(sum_v[s]) / area[s];
        area[s] = std::int32_t(m_blobs.size());
        m_blobs.push_back(blob);
    }
    Run *out = m_runs.data();
    for (std::size_t i = 0; i < n; ++i) {
        const std::int32_t b = area[label[parent[i]]];
        out[i].blob = b;
        if (b >= 0 && std::size_t(parent[i]) == i)
            m_blobs[std::size_t(b)].cls = out[i].cls;
    }
}

} // namespace hm
