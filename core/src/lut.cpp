#include "hm/core/lut.h"

#include <array>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <unistd.h>

namespace hm {

namespace {

// PNG-style magic: the \r\n and \x1a catch a file that went through a text-mode transfer.
constexpr std::array<std::uint8_t, 8> kMagic{'H', 'M', 'L', 'U', 'T', '\r', '\n', 0x1a};

std::uint32_t crc32(const std::uint8_t *data, std::size_t size)
{
    // IEEE 802.3 polynomial (the one zlib and PNG use), table built once.
    static const std::array<std::uint32_t, 256> table = [] {
        std::array<std::uint32_t, 256> t{};
        for (std::uint32_t i = 0; i < 256; ++i) {
            std::uint32_t c = i;
            for (int k = 0; k < 8; ++k)
                c = (c & 1) ? 0xEDB88320u ^ (c >> 1) : c >> 1;
            t[i] = c;
        }
        return t;
    }();
    std::uint32_t c = 0xFFFFFFFFu;
    for (std::size_t i = 0; i < size; ++i)
        c = table[(c ^ data[i]) & 0xFF] ^ (c >> 8);
    return c ^ 0xFFFFFFFFu;
}

void putU16(std::vector<std::uint8_t> &out, std::uint32_t v)
{
    out.push_back(std::uint8_t(v));
    out.push_back(std::uint8_t(v >> 8));
}

void putU32(std::vector<std::uint8_t> &out, std::uint32_t v)
{
    for (int k = 0; k < 4; ++k)
        out.push_back(std::uint8_t(v >> (8 * k)));
}

void putVarint(std::vector<std::uint8_t> &out, std::uint32_t v)
{
    while (v >= 0x80) {
        out.push_back(std::uint8_t(v | 0x80));
        v >>= 7;
    }
    out.push_back(std::uint8_t(v));
}

// A bounds-checked reader: every read either succeeds or records where the input ended.
class Reader
{
public:
    Reader(const std::uint8_t *data, std::size_t size) : m_data(data), m_size(size) {}

    std::size_t offset() const { return m_pos; }
    std::size_t remaining() const { return m_size - m_pos; }

    bool u8(std::uint32_t &v)
    {
        if (m_pos + 1 > m_size)
            return false;
        v = m_data[m_pos++];
        return true;
    }
    bool u16(std::uint32_t &v)
    {
        if (m_pos + 2 > m_size)
            return false;
        v = std::uint32_t(m_data[m_pos]) | std::uint32_t(m_data[m_pos + 1]) << 8;
        m_pos += 2;
        return true;
    }
    bool u32(std::uint32_t &v)
    {
        if (m_pos + 4 > m_size)
            return false;
        v = 0;
        for (int k = 0; k < 4; ++k)
            v |= std::uint32_t(m_data[m_pos + k]) << (8 * k);
        m_pos += 4;
        return true;
    }
    bool bytes(std::string &s, std::size_t n)
    {
        if (m_pos + n > m_size)
            return false;
        s.assign(reinterpret_cast<const char *>(m_data + m_pos), n);
        m_pos += n;
        return true;
    }
    /// LEB128, at most 5 bytes, canonical (no redundant high zero groups).
    enum class VarintStatus { Ok, Truncated, Invalid };
    VarintStatus varint(std::uint32_t &v)
    {
        v = 0;
        for (int k = 0; k < 5; ++k) {
            if (m_pos >= m_size)
                return VarintStatus::Truncated;
            const std::uint32_t b = m_data[m_pos++];
            if (k == 4 && b > 0x0F)
                return VarintStatus::Invalid;
            v |= (b & 0x7F) << (7 * k);
            if (!(b & 0x80)) {
                if (k > 0 && b == 0)
                    return VarintStatus::Invalid; // overlong: the file would not round-trip
                return VarintStatus::Ok;
            }
        }
        return VarintStatus::Invalid;
    }

private:
    const std::uint8_t *m_data;
    std::size_t m_size;
    std::size_t m_pos = 0;
};

} // namespace

Result<ColourLut> ColourLut::create(ColourClasses classes, int bits)
{
    if (bits != 6 && bits != 7)
        return makeError("a colour table has 6 or 7 bits per channel, not " + std::to_string(bits));
    if (classes.size() == 0)
        return makeError("a colour table needs its class list");
    ColourLut lut;
    lut.m_classes = std::move(classes);
    lut.m_bits = bits;
    lut.m_cells.assign(std::size_t(1) << (3 * bits), kUnknownClass);
    lut.m_cells_uvy = lut.m_cells;
    return lut;
}

Yuv ColourLut::cellCentre(std::size_t index) const
{
    const int n = cellsPerAxis();
    const int s = shift();
    const int half = (1 << s) / 2;
    const int cv = int(index % n), cu = int((index / n) % n), cy = int(index / (std::size_t(n) * n));
    return Yuv{std::uint8_t((cy << s) + half), std::uint8_t((cu << s) + half),
               std::uint8_t((cv << s) + half)};
}

std::vector<std::size_t> ColourLut::cellsPerClass() const
{
    std::vector<std::size_t> counts(std::size_t(m_classes.size()), 0);
    for (ClassId c : m_cells)
        ++counts[c];
    return counts;
}

std::vector<std::uint8_t> ColourLut::encode() const
{
    std::vector<std::uint8_t> out(kMagic.begin(), kMagic.end());
    putU16(out, kFormatVersion);
    out.push_back(std::uint8_t(m_bits));
    out.push_back(std::uint8_t(m_classes.size()));
    for (const ColourClass &c : m_classes.classes()) {
        out.push_back(std::uint8_t(c.name.size()));
        out.insert(out.end(), c.name.begin(), c.name.end());
        out.push_back(c.display_r);
        out.push_back(c.display_g);
        out.push_back(c.display_b);
    }
    // Runs: class byte + LEB128 length; adjacent runs always differ in class (canonical form).
    std::vector<std::uint8_t> runs;
    std::uint32_t run_count = 0;
    for (std::size_t i = 0; i < m_cells.size();) {
        std::size_t j = i + 1;
        while (j < m_cells.size() && m_cells[j] == m_cells[i])
            ++j;
        runs.push_back(m_cells[i]);
        putVarint(runs, std::uint32_t(j - i));
        ++run_count;
        i = j;
    }
    putU32(out, run_count);
    out.insert(out.end(), runs.begin(), runs.end());
    putU32(out, crc32(out.data(), out.size()));
    return out;
}

Result<ColourLut> ColourLut::decode(const std::uint8_t *data, std::size_t size,
                                    const std::string &source)
{
    auto at = [&](std::size_t offset, const std::string &what) {
        return makeError(source + ": byte " + std::to_string(offset) + ": " + what);
    };
    const std::string truncated = "truncated colour table (file ends early)";
    if (size < kMagic.size() || std::memcmp(data, kMagic.data(), kMagic.size()) != 0)
        return makeError(source + ": not an hmanager colour table (bad magic)");
    Reader r(data + kMagic.size(), size - kMagic.size());
    auto off = [&] { return kMagic.size() + r.offset(); };

    std::uint32_t version = 0, bits = 0, class_count = 0;
    if (!r.u16(version))
        return at(off(), truncated);
    if (version != std::uint32_t(kFormatVersion))
        return at(off() - 2, "colour table format version " + std::to_string(version) +
                                 " is not supported (this build reads " +
                                 std::to_string(kFormatVersion) + ")");
    // The checksum covers everything: check it before trusting any count, so a flipped bit is
    // reported as corruption and not as a puzzling field value.
    if (size < kMagic.size() + 2 + 4)
        return at(size, truncated);
    const std::size_t body = size - 4;
    const std::uint32_t stored_crc = std::uint32_t(data[body]) | std::uint32_t(data[body + 1]) << 8 |
                                     std::uint32_t(data[body + 2]) << 16 |
                                     std::uint32_t(data[body + 3]) << 24;
    if (crc32(data, body) != stored_crc)
        return makeError(source + ": checksum mismatch: the colour table is corrupt or truncated");
    r = Reader(data + kMagic.size(), body - kMagic.size());
    r.u16(version);

    if (!r.u8(bits) || !r.u8(class_count))
        return at(off(), truncated);
    if (bits != 6 && bits != 7)
        return at(off() - 2, "bits per channel is " + std::to_string(bits) + ", expected 6 or 7");
    std::vector<ColourClass> list;
    for (std::uint32_t i = 0; i < class_count; ++i) {
        std::uint32_t len = 0, cr = 0, cg = 0, cb = 0;
        ColourClass c;
        if (!r.u8(len) || !r.bytes(c.name, len) || !r.u8(cr) || !r.u8(cg) || !r.u8(cb))
            return at(off(), truncated);
        c.display_r = std::uint8_t(cr);
        c.display_g = std::uint8_t(cg);
        c.display_b = std::uint8_t(cb);
        list.push_back(std::move(c));
    }
    auto classes = ColourClasses::fromList(std::move(list));
    if (!classes)
        return at(off(), classes.message());

    std::uint32_t run_count = 0;
    if (!r.u32(run_count))
        return at(off(), truncated);
    const std::size_t cells = std::size_t(1) << (3 * bits);
    std::vector<ClassId> table;
    table.reserve(cells);
    int previous = -1;
    for (std::uint32_t i = 0; i < run_count; ++i) {
        const std::size_t run_offset = off();
        std::uint32_t cls = 0, length = 0;
        if (!r.u8(cls))
            return at(run_offset, truncated);
        if (cls >= std::uint32_t(classes->size()))
            return at(run_offset, "run " + std::to_string(i) + " has class id " +
                                      std::to_string(cls) + " but the table has " +
                                      std::to_string(classes->size()) + " classes");
        switch (r.varint(length)) {
        case Reader::VarintStatus::Truncated:
            return at(off(), truncated);
        case Reader::VarintStatus::Invalid:
            return at(run_offset + 1, "run " + std::to_string(i) + " has a malformed length");
        case Reader::VarintStatus::Ok:
            break;
        }
        if (length == 0 || int(cls) == previous)
            return at(run_offset, "run " + std::to_string(i) +
                                      " is not canonical (empty, or same class as the one before)");
        if (table.size() + length > cells)
            return at(run_offset, "runs cover more than the " + std::to_string(cells) + " cells");
        table.insert(table.end(), length, ClassId(cls));
        previous = int(cls);
    }
    if (table.size() != cells)
        return at(off(), "runs cover " + std::to_string(table.size()) + " of " +
                             std::to_string(cells) + " cells");
    if (r.remaining() != 0)
        return at(off(), std::to_string(r.remaining()) + " unexpected bytes after the runs");

    ColourLut lut;
    lut.m_classes = std::move(*classes);
    lut.m_bits = int(bits);
    lut.m_cells = std::move(table);
    lut.m_cells_uvy.resize(lut.m_cells.size());
    for (std::size_t i = 0; i < lut.m_cells.size(); ++i)
        lut.m_cells_uvy[lut.uvyIndexOf(i)] = lut.m_cells[i];
    return lut;
}

Status ColourLut::save(const std::string &path) const
{
    namespace fs = std::filesystem;
    const std::vector<std::uint8_t> bytes = encode();
    // Temporary file beside the target (same file system, so the rename is atomic), flushed to
    // disk before the rename: a crash leaves the old table or the new one, never half of one.
    const fs::path target(path);
    const fs::path temp = target.parent_path() / (target.filename().string() + ".tmp");
    std::FILE *f = std::fopen(temp.c_str(), "wb");
    if (!f)
        return makeError(path + ": cannot create " + temp.string() + ": " + std::strerror(errno));
    const bool written = std::fwrite(bytes.data(), 1, bytes.size(), f) == bytes.size() &&
                         std::fflush(f) == 0 && ::fsync(::fileno(f)) == 0;
    const int write_errno = errno;
    const bool closed = std::fclose(f) == 0;
    if (!written || !closed) {
        std::error_code ignored;
        fs::remove(temp, ignored);
        return makeError(path + ": cannot write the colour table: " + std::strerror(write_errno));
    }
    std::error_code ec;
    fs::rename(temp, target, ec);
    if (ec) {
        std::error_code ignored;
        fs::remove(temp, ignored);
        return makeError(path + ": cannot replace the colour table: " + ec.message());
    }
    return Status::success();
}

Result<ColourLut> ColourLut::load(const std::string &path)
{
    std::ifstream in(path, std::ios::binary);
    if (!in)
        return makeError(path + ": cannot open the colour table");
    const std::vector<std::uint8_t> bytes((std::istreambuf_iterator<char>(in)),
                                          std::istreambuf_iterator<char>());
    if (in.bad())
        return makeError(path + ": read error");
    return decode(bytes.data(), bytes.size(), path);
}

} // namespace hm
