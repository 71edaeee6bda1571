// The native .adf file. Decoding happens into locals, every field is validated, and only then is
// the result returned, so a bad file can never produce an Adf that crashes a query.
//
// Format versions (ADF_FORMAT_VERSION is the one written; every version below is read):
//   1  the first layout. From commit 268ca68 on, files still marked 1 carry one more META string,
//      the extension record, after the source voxel size. Both kinds are read: without the record
//      exactly the transform, depth and counts follow the voxel size, with it at least 4 more
//      bytes (the string's length), so the META size tells them apart.
//   2  the extension record is always present (the layout of 268ca68, under its own number).
//   3  the cell table holds one slot per cell that has children (its children's block and flags,
//      layout.h), HASH gains the root's flags after the table sizes, and the normals are 16-bit
//      octahedral instead of 32-bit RGB10_A2. Versions 1 and 2 are converted on load
//      (legacy_format.cpp): their tables are validated as they were, then the cells with
//      children are hashed anew and the normals re-encoded. META's source is the description,
//      the file, the voxel size and a provenance record (a kind and key/value strings) instead of
//      the grid name, extension record and transform of versions 1 and 2, which are read into an
//      "openvdb" record.
//   4  META gains a byte after the sample safety: whether the build constrained T-junctions
//      (BuildOptions::crackFree). Older files read as not crack-free, which they are not.
//   5  voxels may be 8- or 16-bit codes with a decode per block (layout.h): META gains the
//      requested bits (BuildOptions::voxelBits, an int32) after the crack-free byte, and TEXR a
//      uint32 of the bits stored after the block count, then, for codes, the decode table (an
//      offset and a step, two floats, per block of the tiling) and the codes (1 or 2 bytes a
//      texel) in place of the floats. Older files read as floats requested and stored.
//   6  the normal texture may be absent (a distance-only ADF, NormalSource::Field): TEXR gains a
//      uint32 after the voxel bits, the normals' encoding (ADF_NORMALS_OCT16 or ADF_NORMALS_NONE),
//      and holds the normals only for ADF_NORMALS_OCT16. Older files all hold normals.
// tests/data holds a golden file of each, and tests/core/test_io.cpp a digest of the layout that
// fails when the bytes change without a new version.

#include <adf/io/adf_file.h>

#include <adf/core/error.h>
#include <adf/detail/meta_fields.h>
#include <adf/io/atomic_file.h>
#include <adf/io/detail/codec.h>
#include <adf/pack/perfect_hash.h>

#include <adf/gpu/layout.h>

#include <array>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <type_traits>

namespace adf {

namespace {

using detail::Reader;

static_assert(sizeof(float) == 4 && sizeof(double) == 8, "IEEE floats expected");

constexpr char kMagic[8] = {'A', 'D', 'F', 'F', 'I', 'E', 'L', 'D'};
constexpr std::uint32_t kEndianTag = 0x01020304u;
constexpr std::size_t kHeaderBytes = 24; // magic, version, endian, count, table crc
constexpr std::size_t kEntryBytes = 24;  // tag, crc, offset, size
constexpr std::array<const char*, 3> kSections = {"META", "HASH", "TEXR"};
constexpr std::uint32_t kOldestVersion = 1; // the oldest format version still read

class Writer {
public:
    template <typename T> void put(const T& v) {
        static_assert(std::is_trivially_copyable_v<T>);
        const auto* p = reinterpret_cast<const std::uint8_t*>(&v);
        bytes.insert(bytes.end(), p, p + sizeof(T));
    }
    void putString(const std::string& s) {
        put(std::uint32_t(s.size()));
        bytes.insert(bytes.end(), s.begin(), s.end());
    }
    template <typename T> void putArray(const std::vector<T>& v) {
        const auto* p = reinterpret_cast<const std::uint8_t*>(v.data());
        bytes.insert(bytes.end(), p, p + v.size() * sizeof(T));
    }
    std::vector<std::uint8_t> bytes;
};

bool finite(double v) {
    return std::isfinite(v);
}

void encodeMeta(Writer& w, const Adf& a) {
    detail::forEachMetaField(a, [&w](const char*, detail::MetaRole, const auto& field) {
        detail::putMetaField(w, field);
    });
}

void decodeMeta(Reader& r, Adf& a, std::uint32_t version) {
    a.frame.origin.x = r.get<double>(), a.frame.origin.y = r.get<double>();
    a.frame.origin.z = r.get<double>(), a.frame.size = r.get<double>();
    const auto mode = r.get<std::uint8_t>();
    if (mode > 1) r.fail("unknown mode " + std::to_string(mode));
    BuildOptions& o = a.options;
    o.mode = Mode(mode);
    o.maxError = r.get<double>(), o.relative = r.get<double>(), o.maxDepth = r.get<std::int32_t>();
    o.isovalue = r.get<double>(), o.samplesPerAxis = r.get<std::int32_t>();
    o.sampleSafety = r.get<double>();
    o.crackFree = false;
    if (version >= 4) {
        const auto crackFree = r.get<std::uint8_t>();
        if (crackFree > 1) r.fail("bad crack-free flag " + std::to_string(crackFree));
        o.crackFree = crackFree != 0;
    }
    o.voxelBits = version >= 5 ? r.get<std::int32_t>() : int(ADF_VOXEL_BITS_FLOAT);
    if (o.voxelBits != 0 && o.voxelBits != int(ADF_VOXEL_BITS_8) &&
        o.voxelBits != int(ADF_VOXEL_BITS_16) && o.voxelBits != int(ADF_VOXEL_BITS_FLOAT))
        r.fail("bad requested voxel bits " + std::to_string(o.voxelBits));
    a.bound.absolute = r.get<double>(), a.bound.relative = r.get<double>();
    a.bound.exact = r.get<std::uint8_t>() != 0;
    a.bound.cappedLeaves = r.get<std::uint64_t>(), a.bound.how = r.getString();
    BuildTimings& t = a.timings;
    t.extend = r.get<double>(), t.subdivide = r.get<double>(), t.normals = r.get<double>();
    t.pack = r.get<double>(), t.hash = r.get<double>();
    a.source.description = r.getString(), a.source.file = r.getString();
    if (version >= 3) {
        a.source.voxelSize = r.get<double>();
        Provenance& p = a.source.provenance;
        p.kind = r.getString();
        const auto count = r.get<std::uint32_t>();
        if (count > r.remaining() / 8)
            r.fail("provenance record of " + std::to_string(count) + " fields");
        for (std::uint32_t i = 0; i < count; ++i) {
            std::string key = r.getString(), value = r.getString();
            if (key.empty() || Provenance::isReservedKey(key) || p.find(key))
                r.fail("bad provenance key '" + key + "'");
            p.fields.emplace_back(std::move(key), std::move(value));
        }
        if (p.kind.empty() && count) r.fail("provenance fields without a kind");
    } else {
        detail::decodeLegacySource(r, a.source, version);
    }
    a.depth = r.get<std::int32_t>(), a.cellCount = r.get<std::uint64_t>();
    a.uniqueVoxels = r.get<std::uint64_t>();
    r.expectEnd();

    if (!finite(a.frame.origin.x) || !finite(a.frame.origin.y) || !finite(a.frame.origin.z) ||
        !(finite(a.frame.size) && a.frame.size > 0))
        r.fail("the domain is not a finite cube");
    if (!(finite(o.maxError) && o.maxError > 0)) r.fail("max error is not positive");
    if (!(finite(o.relative) && o.relative >= 0 && o.relative < 1))
        r.fail("relative is not in [0, 1)");
    if (o.maxDepth < 1 || o.maxDepth > int(ADF_MAX_LEVEL)) r.fail("max depth out of range");
    if (a.depth < 0 || a.depth > o.maxDepth) r.fail("depth out of range");
    if (!finite(o.isovalue)) r.fail("isovalue is not finite");
    if (!(finite(a.bound.absolute) && a.bound.absolute >= 0) ||
        !(finite(a.bound.relative) && a.bound.relative >= 0 && a.bound.relative < 1))
        r.fail("the error bound is not finite");
    if (!(finite(a.source.voxelSize) && a.source.voxelSize >= 0)) r.fail("bad source voxel size");
}

void encodeHash(Writer& w, const Adf& a) {
    w.put(a.seed0), w.put(a.seed1), w.put(std::uint32_t(a.cells.size()));
    w.put(std::uint32_t(a.offsets.size())), w.put(a.rootFlags);
    w.putArray(a.cells), w.putArray(a.offsets);
}

void decodeHash(Reader& r, Adf& a, std::uint32_t version) {
    a.seed0 = r.get<std::uint32_t>(), a.seed1 = r.get<std::uint32_t>();
    const auto m = r.get<std::uint32_t>(), n = r.get<std::uint32_t>();
    if (m == 0 || m > (1u << 31))
        r.fail("cell table size " + std::to_string(m) + " is out of range");
    if (n == 0 || n > 4 * std::uint64_t(m) + 64)
        r.fail("offset table size " + std::to_string(n) + " is out of range");
    if (version >= 3) {
        a.rootFlags = r.get<std::uint32_t>();
        if (a.rootFlags & ~std::uint32_t(ADF_CELL_LEAF | ADF_CELL_SURFACE | ADF_CELL_CAPPED))
            r.fail("the root's flags have unknown bits");
    }
    a.cells = r.getArray<gpu::AdfCell>(m);
    a.offsets = r.getArray<std::uint32_t>(n);
    r.expectEnd();
}

void encodeTexture(Writer& w, const Adf& a) {
    for (auto d : a.blockDim) w.put(d);
    w.put(a.blockCount);
    w.put(std::uint32_t(a.voxelBits));
    w.put(a.hasNormalTexture() ? ADF_NORMALS_OCT16 : ADF_NORMALS_NONE);
    if (a.voxelBits == int(ADF_VOXEL_BITS_FLOAT)) {
        w.putArray(a.voxels);
    } else {
        w.putArray(a.decode);
        const std::vector<std::uint16_t> codes = a.voxelCodes();
        if (a.voxelBits == int(ADF_VOXEL_BITS_16))
            w.putArray(codes);
        else
            for (const std::uint16_t c : codes) w.put(std::uint8_t(c));
    }
    w.putArray(a.normals);
}

/// The voxels of a TEXR section of version 5 on after its block count: the bits, from version 6
/// the normals' encoding (into @p normalBits), then floats, or a decode table and codes
/// (layout.h), decoded.
void decodeVoxelTexture(Reader& r, Adf& a, std::uint64_t texels, std::uint32_t version,
                        std::uint32_t& normalBits) {
    const auto bits = r.get<std::uint32_t>();
    if (bits != ADF_VOXEL_BITS_8 && bits != ADF_VOXEL_BITS_16 && bits != ADF_VOXEL_BITS_FLOAT)
        r.fail("voxels of " + std::to_string(bits) + " bits (expected 8, 16 or 32)");
    a.voxelBits = int(bits);
    normalBits = version >= 6 ? r.get<std::uint32_t>() : ADF_NORMALS_OCT16;
    if (normalBits != ADF_NORMALS_OCT16 && normalBits != ADF_NORMALS_NONE)
        r.fail("normals of " + std::to_string(normalBits) +
               " bits (expected 16, or 0 for a distance-only ADF)");
    if (bits == ADF_VOXEL_BITS_FLOAT) {
        a.voxels = r.getArray<float>(texels);
        return;
    }
    a.decode = r.getArray<gpu::AdfBlockDecode>(texels / 27);
    for (const gpu::AdfBlockDecode& d : a.decode)
        if (!(std::isfinite(d.offset) && std::isfinite(d.step) && d.step > 0.f))
            r.fail("a voxel block's decode is not a finite offset and a positive step");
    std::vector<std::uint16_t> codes;
    if (bits == ADF_VOXEL_BITS_16) {
        codes = r.getArray<std::uint16_t>(texels);
    } else {
        const auto bytes = r.getArray<std::uint8_t>(texels);
        codes.assign(bytes.begin(), bytes.end());
    }
    a.voxels = decodeVoxels(a, codes);
}

void decodeTexture(Reader& r, Adf& a, std::uint32_t version) {
    for (auto& d : a.blockDim) {
        d = r.get<std::uint32_t>();
        if (d == 0 || d > ADF_MAX_TEXTURE_SIDE / ADF_BLOCK_SIDE)
            r.fail("block grid side " + std::to_string(d) + " is out of range");
    }
    a.blockCount = r.get<std::uint32_t>();
    const auto dim = a.texDim();
    const std::uint64_t texels = std::uint64_t(dim[0]) * dim[1] * dim[2];
    if (a.blockCount == 0 || a.blockCount > texels / 27) r.fail("block count is out of range");
    std::uint32_t normalBits = ADF_NORMALS_OCT16;
    if (version >= 5)
        decodeVoxelTexture(r, a, texels, version, normalBits);
    else
        a.voxels = r.getArray<float>(texels);
    if (normalBits == ADF_NORMALS_OCT16)
        a.normals = version >= 3 ? r.getArray<std::uint16_t>(texels)
                                 : detail::decodeLegacyNormals(r, texels);
    r.expectEnd();
    for (float v : a.voxels)
        if (!std::isfinite(v)) r.fail("a voxel is not finite");
}

/// Cross-section checks of a cell table: every slot sits where the hash puts it, holds a cell
/// above the deepest level whose key matches its level and whose children are in a block in use
/// other than the root's; a child marked as having children has a slot, a slot's cell is a child
/// of a slot so marked (or the root), and the root's flags agree; the cells add up.
void validateCells(const Adf& a, const std::string& name) {
    auto fail = [&](const std::string& what) { throw FormatError(name + ": " + what); };
    const auto m = std::uint32_t(a.cells.size());
    for (std::uint32_t off : a.offsets)
        if (off >= m) fail("an offset points outside the cell table");
    const gpu::AdfHashView view = a.hashView();
    std::uint64_t slots = 0;
    bool rootHasChildren = false;
    for (std::uint32_t s = 0; s < m; ++s) {
        const gpu::AdfCell& c = a.cells[s];
        if (gpu::adf_isEmptySlot(c)) continue;
        ++slots;
        if (c.flags >> (ADF_CELL_LEVEL_SHIFT + 5)) fail("a cell has unknown flag bits");
        const std::uint32_t level = gpu::adf_cellLevel(c.flags);
        if (int(level) >= a.depth) fail("a cell with children is at the deepest level or below");
        if (c.block == 0 || c.block >= a.blockCount)
            fail("a cell's children point at a voxel block that does not exist");
        const std::uint32_t lo = 1u << level, hi = 2u << level;
        std::array<std::uint32_t, 3> k{};
        gpu::adf_keyXYZ(c.keyLo, c.keyHi, k[0], k[1], k[2]);
        for (std::uint32_t comp : k)
            if (comp < lo || comp >= hi) fail("a cell key does not match its level");
        std::uint32_t where = 0;
        if (!detail::findSlot(view, std::uint64_t(c.keyLo) | (std::uint64_t(c.keyHi) << 32),
                              where) ||
            where != s)
            fail("a cell is not where the hash puts it");
        for (std::uint32_t o = 0; o < 8; ++o) {
            const bool leaf = (c.flags >> (ADF_CHILD_LEAF_SHIFT + o)) & 1u;
            std::uint32_t child = 0;
            if (leaf == detail::findSlot(view, detail::childKey(k, o), child))
                fail(leaf ? "a leaf has children" : "a cell with children has no slot");
        }
        if (level == 0) {
            rootHasChildren = true;
        } else {
            std::uint32_t parent = 0;
            const std::array<std::uint32_t, 3> up = {k[0] >> 1, k[1] >> 1, k[2] >> 1};
            if (!detail::findSlot(view, cellKey(up[0], up[1], up[2]), parent))
                fail("a cell with children has no parent");
        }
    }
    if (bool(a.rootFlags & ADF_CELL_LEAF) == rootHasChildren)
        fail("the root's leaf flag does not match the cell table");
    if (1 + 8 * slots != a.cellCount) fail("the cell count does not match the cell table");
}

} // namespace

std::uint32_t crc32(const std::uint8_t* data, std::size_t size) {
    static const auto table = [] {
        std::array<std::uint32_t, 256> t{};
        for (std::uint32_t i = 0; i < 256; ++i) {
            std::uint32_t c = i;
            for (int k = 0; k < 8; ++k) c = (c & 1) ? 0xEDB88320u ^ (c >> 1) : c >> 1;
            t[i] = c;
        }
        return t;
    }();
    std::uint32_t c = 0xFFFFFFFFu;
    for (std::size_t i = 0; i < size; ++i) c = table[(c ^ data[i]) & 0xFF] ^ (c >> 8);
    return c ^ 0xFFFFFFFFu;
}

std::vector<std::uint8_t> encodeAdf(const Adf& adf) {
    Writer sections[3];
    encodeMeta(sections[0], adf);
    encodeHash(sections[1], adf);
    encodeTexture(sections[2], adf);

    Writer table;
    std::uint64_t offset = kHeaderBytes + kEntryBytes * kSections.size();
    for (std::size_t i = 0; i < kSections.size(); ++i) {
        const auto& b = sections[i].bytes;
        for (int c = 0; c < 4; ++c) table.put(kSections[i][c]);
        table.put(crc32(b.data(), b.size())), table.put(offset), table.put(std::uint64_t(b.size()));
        offset += b.size();
    }
    Writer out;
    for (char c : kMagic) out.put(c);
    out.put(ADF_FORMAT_VERSION), out.put(kEndianTag), out.put(std::uint32_t(kSections.size()));
    out.put(crc32(table.bytes.data(), table.bytes.size()));
    out.bytes.insert(out.bytes.end(), table.bytes.begin(), table.bytes.end());
    for (auto& s : sections) out.bytes.insert(out.bytes.end(), s.bytes.begin(), s.bytes.end());
    return std::move(out.bytes);
}

Adf decodeAdf(const std::vector<std::uint8_t>& bytes, const std::string& name) {
    Reader header(bytes.data(), bytes.size(), name);
    if (bytes.size() < kHeaderBytes) {
        if (bytes.size() >= 8 && std::memcmp(bytes.data(), kMagic, 8) != 0)
            header.fail("not an .adf file (bad magic)");
        header.fail("truncated (" + std::to_string(bytes.size()) + " bytes, header needs " +
                    std::to_string(kHeaderBytes) + ")");
    }
    if (std::memcmp(bytes.data(), kMagic, 8) != 0) header.fail("not an .adf file (bad magic)");
    (void)header.get<std::array<char, 8>>();
    const auto version = header.get<std::uint32_t>();
    const auto endian = header.get<std::uint32_t>();
    if (endian != kEndianTag) {
        if (endian == 0x04030201u) header.fail("written on a big-endian machine (unsupported)");
        header.fail("bad endianness tag");
    }
    if (version < kOldestVersion || version > ADF_FORMAT_VERSION)
        header.fail("format version " + std::to_string(version) +
                    " is not supported (this build reads versions " +
                    std::to_string(kOldestVersion) + " to " + std::to_string(ADF_FORMAT_VERSION) +
                    (version > ADF_FORMAT_VERSION ? "; a newer adf wrote it)" : ")"));
    const auto count = header.get<std::uint32_t>();
    const auto tableCrc = header.get<std::uint32_t>();
    if (count != kSections.size())
        header.fail("expected " + std::to_string(kSections.size()) + " sections, found " +
                    std::to_string(count));
    if (bytes.size() < kHeaderBytes + kEntryBytes * count) header.fail("truncated section table");
    if (crc32(bytes.data() + kHeaderBytes, kEntryBytes * count) != tableCrc)
        header.fail("section table checksum mismatch (corrupt file)");

    Adf adf;
    std::uint64_t expectedOffset = kHeaderBytes + kEntryBytes * count;
    for (std::size_t i = 0; i < count; ++i) {
        const auto tag = header.get<std::array<char, 4>>();
        const auto crc = header.get<std::uint32_t>();
        const auto offset = header.get<std::uint64_t>();
        const auto size = header.get<std::uint64_t>();
        const std::string tagName(tag.data(), 4);
        if (tagName != kSections[i])
            header.fail("section " + std::to_string(i) + " is '" + tagName + "', expected '" +
                        kSections[i] + "'");
        if (offset != expectedOffset) header.fail("section " + tagName + " is misplaced");
        if (size > bytes.size() || offset > bytes.size() - size)
            header.fail("truncated: section " + tagName + " needs " +
                        std::to_string(offset + size) + " bytes, the file has " +
                        std::to_string(bytes.size()));
        if (crc32(bytes.data() + offset, std::size_t(size)) != crc)
            header.fail("section " + tagName + " checksum mismatch (corrupt file)");
        Reader r(bytes.data() + offset, std::size_t(size), name + ": section " + tagName);
        if (i == 0) decodeMeta(r, adf, version);
        if (i == 1) decodeHash(r, adf, version);
        if (i == 2) decodeTexture(r, adf, version);
        expectedOffset = offset + size;
    }
    if (expectedOffset != bytes.size())
        header.fail(std::to_string(bytes.size() - expectedOffset) +
                    " trailing bytes after the last "
                    "section");
    if (adf.hasNormalTexture() && adf.normals.size() != adf.voxels.size())
        header.fail("normal and voxel textures differ");
    if (version < 3) detail::convertLegacyCellTable(adf, name);
    validateCells(adf, name);
    return adf;
}

void writeFileAtomic(const std::string& path, const std::vector<std::uint8_t>& bytes) {
    AtomicFile file(path);
    std::FILE* f = std::fopen(file.tempPath().c_str(), "wb");
    if (!f) throw IoError("cannot write '" + path + "': " + std::strerror(errno));
    const bool ok = std::fwrite(bytes.data(), 1, bytes.size(), f) == bytes.size();
    const int err = errno;
    if (std::fclose(f) != 0 || !ok)
        throw IoError("cannot write '" + path + "': " + std::strerror(ok ? errno : err));
    file.commit();
}

void saveAdf(const Adf& adf, const std::string& path) {
    writeFileAtomic(path, encodeAdf(adf));
}

Adf loadAdf(const std::string& path) {
    std::FILE* f = std::fopen(path.c_str(), "rb");
    if (!f) throw IoError("cannot open '" + path + "': " + std::strerror(errno));
    std::vector<std::uint8_t> bytes;
    std::uint8_t buf[1 << 16];
    std::size_t n;
    while ((n = std::fread(buf, 1, sizeof buf, f)) > 0) bytes.insert(bytes.end(), buf, buf + n);
    const bool failed = std::ferror(f) != 0;
    std::fclose(f);
    if (failed) throw IoError("cannot read '" + path + "'");
    return decodeAdf(bytes, path);
}

} // namespace adf
