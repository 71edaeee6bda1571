// Preflight of VDB files: the header, file metadata and grid descriptors walked and every length
// checked against the bytes present before OpenVDB reads them (OpenVDB trusts them and allocates
// what a garbage length says).

#include "detail.h"

#include <adf/core/error.h>

#include <cstring>
#include <fstream>
#include <iterator>
#include <vector>

namespace adf::vdb::detail {

/// Walks the header, file metadata and grid descriptors of a VDB file (layout of OpenVDB's
/// Archive::readHeader, MetaMap::readMeta and GridDescriptor::read) checking every size against
/// the bytes present, so that a truncated or corrupt file is rejected before OpenVDB reads a
/// garbage length and allocates gigabytes for it. Throws FormatError; returns quietly for layouts
/// it does not know (OpenVDB then has the last word).
void preflightVdb(const std::string& path, const std::string& where) {
    std::ifstream in(path, std::ios::binary);
    std::vector<char> b((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    const std::uint64_t size = b.size();
    std::uint64_t o = 0;
    auto fail = [&](const std::string& what) {
        throw FormatError("importLevelSet: " + where + " is not a VDB file or is truncated (" +
                          what + " at byte " + std::to_string(o) + " of " + std::to_string(size) +
                          ")");
    };
    auto need = [&](std::uint64_t n, const char* what) {
        if (n > size || o > size - n) fail(std::string("truncated ") + what);
    };
    auto u32 = [&](const char* what) {
        need(4, what);
        std::uint32_t v;
        std::memcpy(&v, b.data() + o, 4);
        o += 4;
        return v;
    };
    auto i64 = [&](const char* what) {
        need(8, what);
        std::int64_t v;
        std::memcpy(&v, b.data() + o, 8);
        o += 8;
        return v;
    };
    auto skipString = [&](const char* what) {
        const std::uint32_t n = u32(what);
        need(n, what);
        o += n;
    };
    if (i64("magic") != 0x56444220) fail("no VDB magic number");
    const std::uint32_t version = u32("file version");
    if (version < 222 || version > 1000) return; // older layouts: leave them to OpenVDB
    u32("library version");
    u32("library version");
    need(1, "header");
    const bool hasOffsets = b[o] != 0;
    o += 1;
    need(36, "uuid");
    o += 36;
    const std::uint32_t metas = u32("metadata count");
    if (metas > size) fail("bad metadata count");
    for (std::uint32_t i = 0; i < metas; ++i) {
        skipString("metadata name");
        skipString("metadata type");
        skipString("metadata value");
    }
    if (!hasOffsets) return;
    const std::uint32_t grids = u32("grid count");
    if (grids == 0) fail("no grids");
    if (grids > size) fail("bad grid count");
    for (std::uint32_t g = 0; g < grids; ++g) {
        skipString("grid name");
        skipString("grid type");
        skipString("grid instance parent");
        const std::int64_t gridPos = i64("grid offsets"), blockPos = i64("grid offsets"),
                           endPos = i64("grid offsets");
        if (!(gridPos >= std::int64_t(o) && gridPos <= blockPos && blockPos <= endPos))
            fail("inconsistent offsets of grid " + std::to_string(g));
        if (std::uint64_t(endPos) > size)
            fail("grid " + std::to_string(g) + " ends at byte " + std::to_string(endPos) +
                 ", beyond the end of the file; truncated");
        o = std::uint64_t(endPos);
    }
}

} // namespace adf::vdb::detail
