#pragma once

#include "hm/core/colour_classes.h"
#include "hm/core/result.h"

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

namespace hm {

/// A colour in YUV levels (BT.601 full range, 0..255 per channel).
struct Yuv {
    std::uint8_t y = 0;
    std::uint8_t u = 128;
    std::uint8_t v = 128;
};

/// One BGR pixel in YUV, BT.601 full range with the same fixed-point coefficients as bgrToYuyv
/// (yuyv.cpp), so a PNG frame and its YUYV conversion classify alike (up to YUYV's shared chroma).
inline Yuv yuvFromBgr(int b, int g, int r)
{
    auto clamp = [](int x) { return std::uint8_t(x < 0 ? 0 : (x > 255 ? 255 : x)); };
    // Arithmetic right shift of a negative value is implementation-defined before C++20, so the
    // chroma is shifted with a bias that keeps the numerator non-negative (128 << 16 covers
    // the most negative value, -255 * 32768).
    const int y = (19595 * r + 38470 * g + 7471 * b + 32768) >> 16;
    const int u = (-11059 * r - 21709 * g + 32768 * b + (128 << 16) + 32768) >> 16;
    const int v = (32768 * r - 27439 * g - 5329 * b + (128 << 16) + 32768) >> 16;
    return Yuv{clamp(y), clamp(u), clamp(v)};
}

/// The YUV -> colour class lookup table (docs/colour.md): a 3-D table indexed by Y, U and V shifted
/// down to `bits` bits each, one ClassId per cell. 6 bits (2^18 cells, 256 KiB) is the default
/// because it fits in a core's L2 cache, which is what makes per-pixel lookups cheap; 7 bits
/// (2 MiB) separates close colours at the price of cache misses and of more clicks to fill it.
///
/// Cell order (also the on-disk order): index = (y' << 2 bits) | (u' << bits) | v', where y', u', v'
/// are the levels shifted right by 8 - bits.
class ColourLut
{
public:
    static constexpr int kDefaultBits = 6;
    static constexpr int kFormatVersion = 1;

    /// An all-unknown table. bits must be 6 or 7.
    static Result<ColourLut> create(ColourClasses classes, int bits = kDefaultBits);

    const ColourClasses &classes() const { return m_classes; }
    int bits() const { return m_bits; }
    int shift() const { return 8 - m_bits; }
    int cellsPerAxis() const { return 1 << m_bits; }
    std::size_t cellCount() const { return m_cells.size(); }
    /// Width of a cell in levels (4 at 6 bits).
    int cellSizeLevels() const { return 1 << shift(); }

    std::size_t cellIndex(int y, int u, int v) const
    {
        const int s = shift();
        return (std::size_t(y >> s) << (2 * m_bits)) | (std::size_t(u >> s) << m_bits) |
               std::size_t(v >> s);
    }
    std::size_t cellIndex(const Yuv &c) const { return cellIndex(c.y, c.u, c.v); }
    /// Index of the cell with the given cell coordinates (0 .. cellsPerAxis()-1).
    std::size_t cellIndexOfCell(int cy, int cu, int cv) const
    {
        return (std::size_t(cy) << (2 * m_bits)) | (std::size_t(cu) << m_bits) | std::size_t(cv);
    }
    /// The colour at the centre of a cell (rounded down to levels).
    Yuv cellCentre(std::size_t index) const;

    ClassId classify(const Yuv &c) const { return m_cells[cellIndex(c)]; }
    ClassId classify(int y, int u, int v) const { return m_cells[cellIndex(y, u, v)]; }
    ClassId cell(std::size_t index) const { return m_cells[index]; }
    /// id must be below classes().size() (the editing commands guarantee it).
    void setCell(std::size_t index, ClassId id)
    {
        m_cells[index] = id;
        m_cells_uvy[uvyIndexOf(index)] = id;
    }
    const ClassId *data() const { return m_cells.data(); }

    /// The same cells in (u', v', y') order, index ((u' << bits) | v') << bits | y', kept in step
    /// by setCell. Classification reads this one: a YUYV pair's two pixels share U and V, so
    /// both lookups fall in one 64-byte line (at 6 bits), and a frame's colours, clustered in
    /// chroma, touch few lines. The (y', u', v') order stays the file order.
    const ClassId *dataUvy() const { return m_cells_uvy.data(); }
    std::size_t uvyIndexOf(std::size_t index) const
    {
        const std::size_t mask = (std::size_t(1) << m_bits) - 1;
        const std::size_t y = index >> (2 * m_bits), uv = index & ((mask << m_bits) | mask);
        return (uv << m_bits) | y;
    }

    /// Number of cells per class id.
    std::vector<std::size_t> cellsPerClass() const;

    /// Compact, versioned binary form (docs/colour.md): header, class list, run-length encoded
    /// cells, CRC-32. decode(encode(t)) == t and encode(decode(bytes)) == bytes.
    std::vector<std::uint8_t> encode() const;
    /// Parses the binary form completely before building the table: a corrupt, truncated or
    /// newer-versioned input gives an error naming `source` and the byte offset, never a
    /// partially filled table.
    static Result<ColourLut> decode(const std::uint8_t *data, std::size_t size,
                                    const std::string &source = "<memory>");

    /// Writes atomically: temporary file beside the target, fsync, rename over the target.
    Status save(const std::string &path) const;
    static Result<ColourLut> load(const std::string &path);

    bool operator==(const ColourLut &other) const
    {
        return m_bits == other.m_bits && m_classes == other.m_classes && m_cells == other.m_cells;
    }
    bool operator!=(const ColourLut &other) const { return !(*this == other); }

private:
    ColourLut() = default;

    ColourClasses m_classes;
    int m_bits = kDefaultBits;
    std::vector<ClassId> m_cells;
    std::vector<ClassId> m_cells_uvy; ///< m_cells in (u', v', y') order
};

} // namespace hm
