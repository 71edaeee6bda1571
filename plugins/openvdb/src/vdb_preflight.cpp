// Preflight of VDB files: every byte OpenVDB 10's reader will trust is walked first, in the order
// it reads them, and every size, count and mask checked against the bytes present and against
// what the layout implies, so that OpenVDB only ever reads a file whose lengths are true.
//
// What OpenVDB trusts (io/Archive, MetaMap, Transform, tree/RootNode, InternalNode, LeafNode,
// io/Compression): string and metadata lengths (it allocates them), the tile and child counts of
// the root (it loops over them whatever the stream holds), child masks (each bit is a node it
// allocates and reads), and the compressed chunks of node values: a chunk's 64-bit size is
// allocated as is, a negative ("stored raw") size is read into a buffer of the node's size
// whatever it says (the heap overflow of tests/fuzz/openvdb_findings), and a blosc chunk's own
// header says how many bytes blosc reads from it. So here: sizes fit the bytes left, a raw chunk
// is exactly the node's values, a blosc chunk's header agrees with its size and with the node's
// value count, masks agree between topology and buffers, children do not overlap values, and the
// root's children come in the order OpenVDB reads their buffers (its table's). Only the trees of
// float and double grids are walked: no other grid type is ever read (importLevelSet refuses it
// from its metadata first).

#include "detail.h"

#include <adf/core/error.h>

#include <array>
#include <cstring>
#include <fstream>
#include <set>
#include <string_view>
#include <vector>

namespace adf::vdb::detail {

namespace {

constexpr std::int64_t kMagic = 0x56444220;
// File format versions whose layout is walked here: 222 (per-grid compression, node-mask
// compression) to 224 (OpenVDB 10's). Older files predate OpenVDB 3 (2014).
constexpr std::uint32_t kMinVersion = 222, kMaxVersion = 224;
constexpr std::uint32_t kZip = 0x1, kActiveMask = 0x2, kBlosc = 0x4;
constexpr std::uint64_t kBloscHeader = 16;

/// A cursor over the file's bytes; every read is checked against the end.
class Cursor {
public:
    Cursor(const std::vector<char>& bytes, const std::string& where) : b_(bytes), where_(where) {}

    std::uint64_t pos = 0;
    /// Set while a grid is walked: failures then say the file is corrupt, naming the grid.
    std::string grid;

    std::uint64_t size() const { return b_.size(); }
    std::uint64_t left() const { return size() - pos; }

    [[noreturn]] void fail(const std::string& what) const {
        const std::string at = " at byte " + std::to_string(pos) + " of " + std::to_string(size());
        if (grid.empty())
            throw FormatError("importLevelSet: " + where_ + " is not a VDB file or is truncated (" +
                              what + at + ")");
        throw FormatError("importLevelSet: " + where_ + " is corrupt (grid '" + grid +
                          "': " + what + at + ")");
    }
    void need(std::uint64_t n, std::string_view what) const {
        if (n > left())
            fail(std::string(what) + " needs " + std::to_string(n) + " bytes, " +
                 std::to_string(left()) + " left");
    }
    const char* take(std::uint64_t n, std::string_view what) {
        need(n, what);
        const char* p = b_.data() + pos;
        pos += n;
        return p;
    }
    template <typename T> T read(std::string_view what) {
        T v;
        std::memcpy(&v, take(sizeof(T), what), sizeof(T));
        return v;
    }
    std::string string(std::string_view what) {
        const auto n = read<std::uint32_t>(what);
        return std::string(take(n, what), n);
    }

private:
    const std::vector<char>& b_;
    const std::string& where_;
};

/// Bytes of OpenVDB's registered metadata types of fixed size (TypedMetadata reads that many
/// whatever the stored size says, so a stored size must agree); 0 for others.
std::uint64_t fixedMetadataBytes(const std::string& type) {
    static const std::pair<const char*, std::uint64_t> sizes[] = {
        {"bool", 1},    {"int32", 4},   {"int64", 8},   {"float", 4},       {"double", 8},
        {"vec2i", 8},   {"vec2s", 8},   {"vec2d", 16},  {"vec3i", 12},      {"vec3s", 12},
        {"vec3d", 24},  {"vec4i", 16},  {"vec4s", 16},  {"vec4d", 32},      {"mat4s", 64},
        {"mat4d", 128}, {"ptidx32", 4}, {"ptidx64", 8}, {"ptdataidx32", 4}, {"ptdataidx64", 8}};
    for (const auto& [name, bytes] : sizes)
        if (type == name) return bytes;
    return 0;
}

/// What a metadata map says that the tree's reading depends on.
struct MetaFacts {
    bool halfFloat = false;             ///< "is_saved_as_half_float": values stored as halves
    std::uint64_t delayedLoadCount = 0; ///< entries of "__delayedload" metadata (one per leaf)
};

/// The blosc chunk of @p n bytes at @p p must be read by blosc exactly (its header's compressed
/// size is what blosc reads) and expand to @p expect bytes (or, with @p padded, to the 128 bytes
/// OpenVDB pads smaller arrays of its point and delayed-load data to).
void checkBlosc(const Cursor& c, const char* p, std::uint64_t n, std::uint64_t expect,
                std::string_view what, bool padded = false) {
    if (n < kBloscHeader)
        c.fail(std::string(what) + ": a blosc chunk of " + std::to_string(n) + " bytes");
    std::uint32_t nbytes, cbytes;
    std::memcpy(&nbytes, p + 4, 4);
    std::memcpy(&cbytes, p + 12, 4);
    if (cbytes != n)
        c.fail(std::string(what) + ": blosc header says " + std::to_string(cbytes) +
               " compressed bytes, the " + "chunk holds " + std::to_string(n));
    constexpr std::uint64_t kPadBytes = 128;
    if (nbytes != expect && !(padded && nbytes == kPadBytes && expect <= kPadBytes))
        c.fail(std::string(what) + ": blosc chunk expands to " + std::to_string(nbytes) +
               " bytes, expected " + std::to_string(expect));
}

/// DelayedLoadMetadata's value (OpenVDB parses and allocates it even when not delay-loading):
/// a count, a mask array and a compressed-size array, each raw or blosc-compressed.
std::uint64_t walkDelayedLoad(Cursor& c, std::uint64_t bytes) {
    if (bytes == 0) return 0;
    const std::uint64_t end = c.pos + bytes;
    const auto count = c.read<std::uint32_t>("delayed-load count");
    auto array = [&](std::uint32_t stored, std::uint64_t elementBytes, const char* what) {
        if (stored > 0) {
            const char* p = c.take(stored, what);
            checkBlosc(c, p, stored, count * elementBytes, what, /*padded=*/true);
        } else {
            c.take(count * elementBytes, what);
        }
    };
    array(c.read<std::uint32_t>("delayed-load mask size"), 1, "delayed-load mask");
    const auto sizes = c.read<std::uint32_t>("delayed-load sizes size");
    if (sizes != 0xffffffffu) array(sizes, 8, "delayed-load sizes");
    if (c.pos > end) c.fail("delayed-load metadata longer than its stored size");
    c.pos = end;
    return count;
}

/// MetaMap::readMeta's layout: a count, then name, type name, size and value of each.
MetaFacts walkMetadata(Cursor& c) {
    MetaFacts facts;
    const auto count = c.read<std::uint32_t>("metadata count");
    if (count > c.left() / 12) c.fail("metadata count " + std::to_string(count));
    for (std::uint32_t i = 0; i < count; ++i) {
        const std::string name = c.string("metadata name");
        const std::string type = c.string("metadata type");
        const auto bytes = c.read<std::uint32_t>("metadata size");
        c.need(bytes, "metadata '" + name + "'");
        const std::uint64_t fixed = fixedMetadataBytes(type);
        if (fixed && bytes != fixed)
            c.fail("metadata '" + name + "' of type " + type + " has " + std::to_string(bytes) +
                   " bytes, expected " + std::to_string(fixed));
        if (name == "is_saved_as_half_float") {
            if (type != "bool") c.fail("metadata 'is_saved_as_half_float' of type " + type);
            facts.halfFloat = c.take(1, name)[0] != 0;
        } else if (type == "__delayedload") {
            facts.delayedLoadCount = walkDelayedLoad(c, bytes);
        } else {
            c.take(bytes, "metadata '" + name + "'");
        }
    }
    return facts;
}

/// Transform::read: a map type name and that map's fixed-size fields (a frustum map holds a
/// linear map of its own).
void walkTransform(Cursor& c, bool nested = false) {
    const std::string type = c.string("transform type");
    static const std::pair<const char*, std::uint64_t> maps[] = {{"AffineMap", 128},
                                                                 {"UnitaryMap", 128},
                                                                 {"ScaleMap", 120},
                                                                 {"UniformScaleMap", 120},
                                                                 {"TranslationMap", 24},
                                                                 {"ScaleTranslateMap", 144},
                                                                 {"UniformScaleTranslateMap", 144}};
    for (const auto& [name, bytes] : maps)
        if (type == name) {
            c.take(bytes, "transform");
            return;
        }
    if (type == "NonlinearFrustumMap" && !nested) {
        c.take(48 + 16, "frustum transform");
        walkTransform(c, true);
        return;
    }
    c.fail("unknown transform type '" + type + "'");
}

/// A node mask of 2^(3 log2) bits.
struct Mask {
    std::vector<std::uint64_t> words;
    bool on(std::uint64_t i) const { return (words[i >> 6] >> (i & 63)) & 1u; }
    std::uint64_t count() const {
        std::uint64_t n = 0;
        for (const std::uint64_t w : words) n += std::uint64_t(__builtin_popcountll(w));
        return n;
    }
};

/// The topology and buffers of a Tree_{float,double}_5_4_3 (RootNode, InternalNode, LeafNode
/// readTopology and readBuffers, io::readCompressedValues).
class TreeWalk {
public:
    TreeWalk(Cursor& c, std::uint64_t valueBytes, bool halfFloat, std::uint32_t compression)
        : c_(c), valueBytes_(valueBytes), half_(halfFloat), compression_(compression) {}

    void topology() {
        c_.read<std::int32_t>("buffer count");
        c_.take(valueBytes_, "background");
        const auto tiles = c_.read<std::uint32_t>("tile count");
        const auto children = c_.read<std::uint32_t>("child count");
        c_.need(std::uint64_t(tiles) * (12 + valueBytes_ + 1), std::to_string(tiles) + " tiles");
        c_.need(std::uint64_t(children) * (12 + 2 * 4096),
                std::to_string(children) + " root children");
        std::set<std::array<std::int32_t, 3>> tileKeys;
        for (std::uint32_t i = 0; i < tiles; ++i) {
            tileKeys.insert(origin("root tile"));
            c_.take(valueBytes_ + 1, "root tile");
        }
        std::array<std::int32_t, 3> last{};
        for (std::uint32_t i = 0; i < children; ++i) {
            const auto o = origin("root child");
            // OpenVDB reads the buffers in its table's (sorted) order: the file must agree.
            if (i > 0 && !(last < o)) c_.fail("root children out of order or repeated");
            if (tileKeys.count(o)) c_.fail("a root child where a tile is");
            last = o;
            internal(5);
        }
    }

    void buffers() {
        for (std::uint64_t i = 0; i < leafMasks_.size(); ++i) {
            const Mask m = mask(3, "leaf value mask");
            if (m.words != leafMasks_[i].words)
                c_.fail("leaf " + std::to_string(i) + "'s value mask differs from its topology's");
            values(512, leafMasks_[i]);
        }
    }

    std::uint64_t leaves() const { return leafMasks_.size(); }

    /// Bytes OpenVDB allocates for the nodes (their value tables, masks and leaf buffers).
    std::uint64_t nodeBytes() const {
        return internal5_ * (32768 * 8 + 2 * 4096) + internal4_ * (4096 * 8 + 2 * 512) +
               leaves() * (512 * valueBytes_ + 2 * 64);
    }

private:
    std::array<std::int32_t, 3> origin(const char* what) {
        std::array<std::int32_t, 3> o;
        for (auto& v : o) {
            v = c_.read<std::int32_t>(what);
            if (v & 4095) c_.fail(std::string(what) + " origin not a multiple of 4096");
        }
        return o;
    }

    Mask mask(int log2, const char* what) {
        Mask m;
        m.words.resize((std::uint64_t(1) << (3 * log2)) / 64);
        std::memcpy(m.words.data(), c_.take(m.words.size() * 8, what), m.words.size() * 8);
        return m;
    }

    void internal(int log2) {
        (log2 == 5 ? internal5_ : internal4_) += 1;
        const Mask child = mask(log2, "child mask");
        const Mask value = mask(log2, "value mask");
        for (std::size_t w = 0; w < child.words.size(); ++w)
            if (child.words[w] & value.words[w]) c_.fail("a child where an active tile is");
        values(std::uint64_t(1) << (3 * log2), value);
        const std::uint64_t n = std::uint64_t(1) << (3 * log2);
        for (std::uint64_t i = 0; i < n; ++i) {
            if (!child.on(i)) continue;
            if (log2 == 5)
                internal(4);
            else
                leafMasks_.push_back(mask(3, "leaf topology mask"));
        }
    }

    /// io::readCompressedValues of a node of @p count values whose active ones @p active selects.
    void values(std::uint64_t count, const Mask& active) {
        const auto flag = c_.read<std::int8_t>("value compression flag");
        if (flag < 0 || flag > 6) c_.fail("value compression flag " + std::to_string(flag));
        if (flag == 2 || flag == 4 || flag == 5)
            c_.take(valueBytes_ * (flag == 5 ? 2 : 1), "inactive values");
        if (flag == 3 || flag == 4 || flag == 5) c_.take(count / 8, "selection mask");
        const std::uint64_t stored =
            (compression_ & kActiveMask) && flag != 6 ? active.count() : count;
        if (half_ && stored == 0) return; // HalfReader reads nothing, not even a chunk size
        const std::uint64_t bytes = stored * (half_ ? 2 : valueBytes_);
        if (!(compression_ & (kBlosc | kZip))) {
            c_.take(bytes, "node values");
            return;
        }
        const auto n = c_.read<std::int64_t>("chunk size");
        if (n <= 0) {
            if (n == INT64_MIN || std::uint64_t(-n) != bytes)
                c_.fail("an uncompressed chunk of " + std::to_string(n == INT64_MIN ? 0 : -n) +
                        " bytes for " + std::to_string(bytes) + " bytes of values");
            c_.take(bytes, "node values");
            return;
        }
        const char* p = c_.take(std::uint64_t(n), "compressed chunk");
        if (compression_ & kBlosc) checkBlosc(c_, p, std::uint64_t(n), bytes, "node values");
    }

    Cursor& c_;
    std::uint64_t valueBytes_;
    bool half_;
    std::uint32_t compression_;
    std::vector<Mask> leafMasks_;
    std::uint64_t internal5_ = 0, internal4_ = 0;
};

/// Value bytes of the grid types whose trees are walked (and read); 0 for others.
std::uint64_t treeValueBytes(const std::string& type) {
    if (type == "Tree_float_5_4_3" || type == "Tree_float_5_4_3_HalfFloat") return 4;
    if (type == "Tree_double_5_4_3" || type == "Tree_double_5_4_3_HalfFloat") return 8;
    return 0;
}

/// Archive::readGrid from @p g's grid position: compression flags, metadata, transform, then for
/// float and double trees the topology and the buffers, which must end where the descriptor says.
void walkGrid(Cursor& c, PreflightGrid& g) {
    c.grid = g.name;
    c.pos = g.gridPos;
    const auto compression = c.read<std::uint32_t>("compression flags");
    const MetaFacts facts = walkMetadata(c);
    walkTransform(c);
    // One delayed-load entry per leaf, and a leaf takes at least its 64-byte mask: OpenVDB
    // allocates the arrays from the count before it decompresses them.
    if (facts.delayedLoadCount > (g.endPos - g.gridPos) / 64)
        c.fail("delayed-load metadata for " + std::to_string(facts.delayedLoadCount) +
               " leaves in " + std::to_string(g.endPos - g.gridPos) + " bytes");
    const std::uint64_t valueBytes = treeValueBytes(g.type);
    if (!g.instanceOf.empty() || valueBytes == 0) {
        if (c.pos > g.endPos) c.fail("grid data past its end");
        return;
    }
    TreeWalk tree(c, valueBytes, facts.halfFloat, compression);
    tree.topology();
    if (c.pos != g.blockPos)
        c.fail("topology ends at byte " + std::to_string(c.pos) + ", the descriptor says " +
               std::to_string(g.blockPos));
    tree.buffers();
    if (c.pos != g.endPos)
        c.fail("buffers end at byte " + std::to_string(c.pos) + ", the descriptor says " +
               std::to_string(g.endPos));
    if (facts.delayedLoadCount > tree.leaves())
        c.fail("delayed-load metadata for " + std::to_string(facts.delayedLoadCount) +
               " leaves, the tree has " + std::to_string(tree.leaves()));
    g.nodeBytes = tree.nodeBytes();
    c.grid.clear();
}

} // namespace

/// Walks the header, file metadata and grid descriptors of a VDB file (Archive::readHeader,
/// MetaMap::readMeta, GridDescriptor::read), then each grid (walkGrid).
std::vector<PreflightGrid> preflightVdb(const std::string& path, const std::string& where) {
    std::ifstream in(path, std::ios::binary | std::ios::ate);
    std::vector<char> bytes(in ? std::size_t(in.tellg()) : 0);
    in.seekg(0);
    if (!in.read(bytes.data(), std::streamsize(bytes.size())))
        throw IoError("importLevelSet: cannot read '" + path + "'");
    Cursor c(bytes, where);
    if (c.read<std::int64_t>("magic") != kMagic) c.fail("no VDB magic number");
    const auto version = c.read<std::uint32_t>("file version");
    if (version < kMinVersion || version > kMaxVersion)
        c.fail("file format version " + std::to_string(version) + "; versions " +
               std::to_string(kMinVersion) + " to " + std::to_string(kMaxVersion) +
               " (OpenVDB 3 to 10) are read");
    c.take(8, "library version");
    const bool hasOffsets = c.take(1, "header")[0] != 0;
    // The uuid is 36 characters of hexadecimal digits and dashes (read by boost's operator>>).
    const char* uuid = c.take(36, "uuid");
    for (int i = 0; i < 36; ++i) {
        const bool dash = i == 8 || i == 13 || i == 18 || i == 23;
        const char ch = uuid[i];
        const bool hex =
            (ch >= '0' && ch <= '9') || (ch >= 'a' && ch <= 'f') || (ch >= 'A' && ch <= 'F');
        if (dash ? ch != '-' : !hex) c.fail("malformed uuid");
    }
    walkMetadata(c);
    if (!hasOffsets) c.fail("no grid offsets (a VDB stream, not a file)");
    const auto count = c.read<std::uint32_t>("grid count");
    if (count == 0) c.fail("no grids");
    if (count > c.left() / 36) c.fail("bad grid count");
    std::vector<PreflightGrid> grids(count);
    for (std::uint32_t i = 0; i < count; ++i) {
        PreflightGrid& g = grids[i];
        g.name = c.string("grid name");
        g.type = c.string("grid type");
        g.instanceOf = c.string("grid instance parent");
        const auto gridPos = c.read<std::int64_t>("grid offsets");
        const auto blockPos = c.read<std::int64_t>("grid offsets");
        const auto endPos = c.read<std::int64_t>("grid offsets");
        if (!(gridPos >= std::int64_t(c.pos) && gridPos <= blockPos && blockPos <= endPos))
            c.fail("inconsistent offsets of grid " + std::to_string(i));
        if (std::uint64_t(endPos) > c.size())
            c.fail("grid " + std::to_string(i) + " ends at byte " + std::to_string(endPos) +
                   ", beyond the end of the file; truncated");
        g.gridPos = std::uint64_t(gridPos);
        g.blockPos = std::uint64_t(blockPos);
        g.endPos = std::uint64_t(endPos);
        c.pos = g.endPos;
    }
    for (PreflightGrid& g : grids) walkGrid(c, g);
    return grids;
}

} // namespace adf::vdb::detail
