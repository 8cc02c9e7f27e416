#pragma once

#include "hm/core/colour_classes.h"

#include <opencv2/core/mat.hpp>

#include <cstdint>
#include <vector>

namespace hm {

/// A horizontal run of one class in one row of a class image: columns [start, end).
struct Run {
    std::int32_t row = 0;
    std::int32_t start = 0;
    std::int32_t end = 0;
    ClassId cls = kUnknownClass;
    /// After BlobFinder::find: index of the run's blob in blobs(), or -1 when its blob was
    /// dropped as smaller than the minimum area.
    std::int32_t blob = -1;
};

/// The runs of the last frame (a view into the finder's buffer, valid until the next find()).
class RunList
{
public:
    RunList(const Run *first, std::size_t count) : m_first(first), m_count(count) {}
    const Run *begin() const { return m_first; }
    const Run *end() const { return m_first + m_count; }
    std::size_t size() const { return m_count; }
    bool empty() const { return m_count == 0; }
    const Run &operator[](std::size_t i) const { return m_first[i]; }

private:
    const Run *m_first;
    std::size_t m_count;
};

/// Connected pixels of one class (4-connected: runs in touching rows that share a column).
/// Coordinates are class-image pixels, (0,0) the centre of the top-left pixel.
struct Blob {
    ClassId cls = kUnknownClass;
    int area_px = 0;
    int runs = 0;
    int min_u = 0, min_v = 0, max_u = 0, max_v = 0; ///< bounding box, inclusive
    double centroid_u = 0.0;
    double centroid_v = 0.0;

    int width() const { return max_u - min_u + 1; }
    int height() const { return max_v - min_v + 1; }
    /// Area over bounding-box area (1 for a filled rectangle, pi/4 for a disc).
    double fillRatio() const { return double(area_px) / (double(width()) * height()); }
};

/// Run-length encoding per row, union-find over runs of one class in touching rows, then blob
/// statistics (CMVision, Bruce et al. 2000). Keeps its buffers between frames: after the first
/// frame of a size, find() allocates nothing unless a frame has more runs than any before.
class BlobFinder
{
public:
    /// Unknown pixels form no runs; blobs smaller than min_area_px are dropped. Blobs come in
    /// raster order of their first run.
    void find(const cv::Mat &classes, int min_area_px = 1);

    RunList runs() const { return RunList(m_runs.data(), m_run_count); }
    const std::vector<Blob> &blobs() const { return m_blobs; }

private:
    std::int32_t root(std::int32_t i);
    /// Unites the sets of two internal runs; 1 if they were two sets, 0 if one already.
    int join(std::int32_t above, std::int32_t below);

    std::vector<Run> m_runs; ///< kept between frames, like every buffer below
    std::size_t m_run_count = 0;
    std::vector<Blob> m_blobs;
    // Internally a row is cut into runs at every class change, unknown runs included: the runs
    // of a row tile it, so a run starts where the one before it ends.
    std::vector<std::int32_t> m_end;       ///< end column of each internal run
    std::vector<std::int32_t> m_parent;    ///< union-find link (a root is its own), then the blob
    std::vector<std::int32_t> m_row_start; ///< first internal run of each row, and the end
    /// 32 columns of a row: the columns where a run starts, those whose pixel has the known
    /// class of the pixel above, and the run of the first column before the starts.
    struct Chunk {
        std::uint32_t starts, same;
        std::int32_t run;
    };
    std::vector<Chunk> m_chunks;                ///< of the last two rows
    std::vector<std::int32_t> m_multi_run_sets; ///< sets of more than one run
};

} // namespace hm
