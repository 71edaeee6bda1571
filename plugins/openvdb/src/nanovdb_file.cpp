// Reading one level set of an untrusted NanoVDB file. nanovdb::io trusts every size it reads (a
// grid name of any length, a buffer of any size) and NanoVDB's validator follows node offsets
// before it checks them, so the file's segment headers are parsed here, each size checked against
// the bytes present, and the grid's buffer walked once, root to leaves, checking that every node
// lies inside it, before NanoVDB's own checks (nanovdb::isValid with its detailed checks: the
// stored checksum, full or partial as written, and the node pointers) and nanoToOpenVDB see it.
// The OpenVDB grid that comes out goes through the same validation as a grid read from a .vdb.

#include "detail.h"

#include <adf/core/error.h>
#include <adf/core/memory.h>

#include <nanovdb/util/GridValidator.h>
#include <nanovdb/util/HostBuffer.h>
#include <nanovdb/util/IO.h>
#include <nanovdb/util/NanoToOpenVDB.h>

#include <algorithm>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <new>
#include <sstream>

namespace adf::vdb::detail {

namespace {

/// A grid of the file as its segment header describes it.
struct NanoEntry {
    nanovdb::io::MetaData meta;
    std::string name;
    std::uint64_t dataPos = 0; ///< where its buffer starts in the file
};

bool isFloatKind(nanovdb::GridType t) {
    using T = nanovdb::GridType;
    return t == T::Float || t == T::Double || t == T::Fp4 || t == T::Fp8 || t == T::Fp16 ||
           t == T::FpN;
}

bool isLevelSet(const NanoEntry& e) {
    return e.meta.gridClass == nanovdb::GridClass::LevelSet && isFloatKind(e.meta.gridType);
}

std::string typeName(nanovdb::GridType t) {
    return t < nanovdb::GridType::End ? nanovdb::toStr(t) : "unknown type";
}

/// "level set", "fog volume", or "class 'MAC'" (NanoVDB's short names) for the others.
std::string className(nanovdb::GridClass c) {
    if (c == nanovdb::GridClass::LevelSet) return "level set";
    if (c == nanovdb::GridClass::FogVolume) return "fog volume";
    return std::string("class '") + (c < nanovdb::GridClass::End ? nanovdb::toStr(c) : "?") + "'";
}

/// The segment headers of the file: every grid's metadata and where its bytes are.
std::vector<NanoEntry> readDirectory(std::ifstream& in, std::uint64_t fileSize,
                                     const std::string& where) {
    auto truncated = [&](const std::string& what) {
        return FormatError("importLevelSet: " + where + " is truncated (" + what + ")");
    };
    std::vector<NanoEntry> entries;
    std::uint64_t pos = 0;
    while (pos < fileSize) {
        nanovdb::io::Header header;
        if (fileSize - pos < sizeof(header)) throw truncated("a segment header is cut short");
        in.seekg(std::streamoff(pos));
        in.read(reinterpret_cast<char*>(&header), sizeof(header));
        if (!in) throw truncated("a segment header is unreadable");
        pos += sizeof(header);
        if (header.magic != NANOVDB_MAGIC_NUMBER) {
            if (header.magic == nanovdb::io::reverseEndianness(NANOVDB_MAGIC_NUMBER))
                throw FormatError("importLevelSet: " + where +
                                  " is a NanoVDB file of the other byte order");
            throw FormatError("importLevelSet: " + where +
                              (entries.empty() ? " is not a NanoVDB file (wrong magic number)"
                                               : " is corrupt (a segment has a wrong magic "
                                                 "number)"));
        }
        if (header.version.getMajor() != NANOVDB_MAJOR_VERSION_NUMBER)
            throw FormatError("importLevelSet: " + where + " is NanoVDB format " +
                              std::to_string(header.version.getMajor()) +
                              "; this build reads format " +
                              std::to_string(NANOVDB_MAJOR_VERSION_NUMBER));
        if (header.codec != nanovdb::io::Codec::NONE)
            throw FormatError("importLevelSet: " + where + " is compressed (" +
                              (header.codec < nanovdb::io::Codec::END
                                   ? nanovdb::io::toStr(header.codec)
                                   : "unknown codec") +
                              "), which this build does not read; write it uncompressed");
        std::vector<NanoEntry> segment(header.gridCount);
        for (NanoEntry& e : segment) {
            if (fileSize - pos < sizeof(e.meta)) throw truncated("a grid's metadata is cut short");
            in.read(reinterpret_cast<char*>(&e.meta), sizeof(e.meta));
            if (!in) throw truncated("a grid's metadata is unreadable");
            pos += sizeof(e.meta);
            const std::uint32_t n = e.meta.nameSize;
            if (n == 0 || n > fileSize - pos)
                throw FormatError("importLevelSet: " + where +
                                  " is corrupt or truncated (a grid name of " + std::to_string(n) +
                                  " bytes)");
            std::string name(n, '\0');
            in.read(name.data(), std::streamsize(n));
            if (!in) throw truncated("a grid name is unreadable");
            pos += n;
            if (name.back() != '\0')
                throw FormatError("importLevelSet: " + where +
                                  " is corrupt (a grid name is not terminated)");
            e.name = name.c_str();
        }
        for (NanoEntry& e : segment) {
            if (e.meta.fileSize != e.meta.gridSize)
                throw FormatError("importLevelSet: " + where + " is corrupt (grid " +
                                  inQuotes(e.name) + " has " + std::to_string(e.meta.fileSize) +
                                  " bytes on disk for a buffer of " +
                                  std::to_string(e.meta.gridSize) + ")");
            if (e.meta.gridSize > fileSize - pos)
                throw truncated("grid " + inQuotes(e.name) + " needs " +
                                std::to_string(e.meta.gridSize) + " bytes, " +
                                std::to_string(fileSize - pos) + " are left");
            e.dataPos = pos;
            pos += e.meta.gridSize;
            entries.push_back(std::move(e));
        }
    }
    return entries;
}

/// Why the buffer of @p size bytes at @p base is not a well-formed grid of BuildT (every node
/// inside the buffer, 32-byte aligned, as many as the tree says), or empty if it is.
template <typename BuildT> std::string layoutError(const std::uint8_t* base, std::uint64_t size) {
    using GridT = nanovdb::NanoGrid<BuildT>;
    using TreeT = typename GridT::TreeType;
    using RootT = typename TreeT::RootType;
    using UpperT = typename RootT::ChildNodeType;
    using LowerT = typename UpperT::ChildNodeType;
    using LeafT = typename LowerT::ChildNodeType;
    constexpr std::uint64_t kGrid = sizeof(nanovdb::GridData);
    constexpr std::uint64_t kTree = sizeof(typename TreeT::DataType);
    if (size < kGrid + kTree) return "the grid is smaller than its header";
    const auto* grid = reinterpret_cast<const nanovdb::GridData*>(base);
    if (grid->mMagic != NANOVDB_MAGIC_NUMBER) return "the grid has a wrong magic number";
    if (grid->mGridSize != size) return "the grid's size disagrees with the file's";
    if (std::find(grid->mGridName, grid->mGridName + nanovdb::GridData::MaxNameSize, '\0') ==
        grid->mGridName + nanovdb::GridData::MaxNameSize)
        return "the grid name is not terminated";
    // A node of @p bytes at offset @p off: inside the buffer and aligned.
    auto fits = [&](std::int64_t off, std::uint64_t bytes) {
        return off >= 0 && std::uint64_t(off) <= size && bytes <= size - std::uint64_t(off) &&
               std::uint64_t(off) % NANOVDB_DATA_ALIGNMENT == 0;
    };
    if (grid->mFlags & std::uint32_t(nanovdb::GridFlags::HasLongGridName)) {
        // The name is the last blind data's (GridData::gridName).
        const std::uint64_t count = grid->mBlindMetadataCount;
        const std::int64_t metaOff = grid->mBlindMetadataOffset;
        if (count == 0 || count > size / sizeof(nanovdb::GridBlindMetaData) ||
            !fits(metaOff, count * sizeof(nanovdb::GridBlindMetaData)))
            return "the grid's long name lies outside the grid";
        const auto* meta =
            reinterpret_cast<const nanovdb::GridBlindMetaData*>(base + metaOff) + (count - 1);
        const std::int64_t nameOff =
            metaOff + std::int64_t((count - 1) * sizeof(*meta)) + meta->mByteOffset;
        if (meta->mElementCount == 0 || !fits(nameOff, 0) ||
            meta->mElementCount > size - std::uint64_t(nameOff) ||
            base[std::uint64_t(nameOff) + meta->mElementCount - 1] != '\0')
            return "the grid's long name lies outside the grid";
    }
    const auto* tree = reinterpret_cast<const typename TreeT::DataType*>(base + kGrid);
    if (tree->mNodeOffset[3] > size - kGrid) return "the root lies outside the grid";
    const std::int64_t rootOff = std::int64_t(kGrid + tree->mNodeOffset[3]);
    if (!fits(rootOff, sizeof(typename RootT::DataType))) return "the root lies outside the grid";
    const auto* root = reinterpret_cast<const typename RootT::DataType*>(base + rootOff);
    using Tile = typename RootT::DataType::Tile;
    const std::uint64_t tableBytes = std::uint64_t(root->mTableSize) * sizeof(Tile);
    if (!fits(rootOff, sizeof(*root) + tableBytes) ||
        kGrid + kTree + sizeof(*root) + tableBytes > size)
        return "the root's table lies outside the grid";
    // Linear layouts index the node arrays by count (NodeManager, getFirstNode).
    const std::uint64_t fixedBytes[3] = {LeafT::DataType::FIXED_SIZE ? sizeof(LeafT) : 0,
                                         sizeof(LowerT), sizeof(UpperT)};
    for (int level = 0; level < 3; ++level) {
        const std::uint64_t count = tree->mNodeCount[level];
        if (count == 0) continue;
        if (tree->mNodeOffset[level] > size - kGrid) return "a node array lies outside the grid";
        const std::uint64_t stride = std::max<std::uint64_t>(fixedBytes[level], 32);
        if (count > size / stride ||
            !fits(std::int64_t(kGrid + tree->mNodeOffset[level]), count * fixedBytes[level]))
            return "a node array lies outside the grid";
    }
    std::uint64_t found[3] = {0, 0, 0};
    auto childOffset = [](std::int64_t node, std::int64_t rel, bool& ok) {
        std::int64_t out = 0;
        ok = !__builtin_add_overflow(node, rel, &out);
        return out;
    };
    for (std::uint32_t t = 0; t < root->mTableSize; ++t) {
        const Tile* tile = root->tile(t);
        if (!tile->isChild()) continue;
        bool ok = true;
        const std::int64_t upperOff = childOffset(rootOff, tile->child, ok);
        if (!ok || !fits(upperOff, sizeof(UpperT))) return "an upper node lies outside the grid";
        if (++found[2] > tree->mNodeCount[2]) return "the tree has more upper nodes than it says";
        const auto* upper = reinterpret_cast<const UpperT*>(base + upperOff);
        for (auto it = upper->childMask().beginOn(); it; ++it) {
            const std::int64_t lowerOff =
                childOffset(upperOff, upper->data()->mTable[*it].child, ok);
            if (!ok || !fits(lowerOff, sizeof(LowerT))) return "a lower node lies outside the grid";
            if (++found[1] > tree->mNodeCount[1])
                return "the tree has more lower nodes than it says";
            const auto* lower = reinterpret_cast<const LowerT*>(base + lowerOff);
            for (auto jt = lower->childMask().beginOn(); jt; ++jt) {
                const std::int64_t leafOff =
                    childOffset(lowerOff, lower->data()->mTable[*jt].child, ok);
                if (!ok || !fits(leafOff, sizeof(typename LeafT::DataType)))
                    return "a leaf lies outside the grid";
                if constexpr (std::is_same_v<BuildT, nanovdb::FpN>) {
                    const auto* leaf = reinterpret_cast<const LeafT*>(base + leafOff);
                    if ((leaf->data()->mFlags >> 5) > 4u) return "a leaf has an unknown bit width";
                    if (!fits(leafOff, leaf->data()->memUsage()))
                        return "a leaf lies outside the grid";
                }
                if (++found[0] > tree->mNodeCount[0])
                    return "the tree has more leaves than it says";
            }
        }
    }
    if (found[0] != tree->mNodeCount[0] || found[1] != tree->mNodeCount[1] ||
        found[2] != tree->mNodeCount[2])
        return "the tree has fewer nodes than it says";
    return {};
}

template <typename BuildT>
openvdb::GridBase::Ptr toOpenVdb(const nanovdb::GridHandle<>& handle, const std::string& label,
                                 const std::string& where) {
    const std::string layout = layoutError<BuildT>(handle.data(), handle.size());
    if (!layout.empty())
        throw FormatError("importLevelSet: " + where + " is corrupt (" + label + ": " + layout +
                          ")");
    const nanovdb::NanoGrid<BuildT>* grid = handle.grid<BuildT>();
    if (!grid)
        throw FormatError("importLevelSet: " + where + " is corrupt (" + label +
                          ": its header disagrees with the file's)");
    const std::string problem = nanovdb::GridValidator<BuildT>::check(*grid, /*detailed=*/true);
    if (!problem.empty())
        throw FormatError("importLevelSet: " + where + " is corrupt (" + label + ": " + problem +
                          ")");
    try {
        return nanovdb::nanoToOpenVDB(*grid);
    } catch (const std::bad_alloc&) {
        throw;
    } catch (const std::exception& e) {
        throw FormatError("importLevelSet: " + where + " is corrupt (" + label + ": " + e.what() +
                          ")");
    }
}

} // namespace

openvdb::GridBase::Ptr readNanoGridFile(const std::string& path, const std::string& gridName,
                                        const std::string& where) {
    requireRegularFile(path);
    std::error_code ec;
    const std::uint64_t fileSize = std::filesystem::file_size(path, ec);
    std::ifstream in(path, std::ios::binary);
    if (ec || !in) throw IoError("importLevelSet: cannot open '" + path + "'");
    const std::vector<NanoEntry> entries = readDirectory(in, fileSize, where);
    if (entries.empty())
        throw FormatError("importLevelSet: " + where +
                          " holds no grids (an empty or truncated NanoVDB file)");
    std::vector<std::string> levelSets, all;
    for (const NanoEntry& e : entries) {
        if (isLevelSet(e)) levelSets.push_back(inQuotes(e.name));
        all.push_back(inQuotes(e.name) + " (" + typeName(e.meta.gridType) + ", " +
                      className(e.meta.gridClass) + ")");
    }
    const NanoEntry* chosen = nullptr;
    if (gridName.empty()) {
        requireOneLevelSet(where, levelSets, all);
        for (const NanoEntry& e : entries)
            if (isLevelSet(e)) chosen = &e;
    } else {
        for (const NanoEntry& e : entries)
            if (e.name == gridName && !chosen) chosen = &e;
        if (!chosen) throw noSuchGrid(where, gridName, levelSets);
    }
    const std::string label = gridLabel(chosen->name, where);
    if (chosen->meta.gridClass != nanovdb::GridClass::LevelSet)
        throw InputError("importLevelSet: " + label + " is " +
                         (chosen->meta.gridClass == nanovdb::GridClass::FogVolume ? "a " : "of ") +
                         className(chosen->meta.gridClass) + "; expected a level set");
    if (!isFloatKind(chosen->meta.gridType))
        throw InputError("importLevelSet: " + label + " holds " + typeName(chosen->meta.gridType) +
                         " values; expected float, double, Fp4, Fp8, Fp16 or FpN");
    const double need = double(chosen->meta.gridSize) * 2.0; // the buffer, then the OpenVDB tree
    const double available = double(availableMemoryBytes());
    if (available > 0.0 && need > available)
        throw InputError("importLevelSet: reading " + label + " needs about " + formatBytes(need) +
                         ", but " + formatBytes(available) + " of memory is available");

    try {
        nanovdb::HostBuffer buffer = nanovdb::HostBuffer::create(chosen->meta.gridSize);
        in.seekg(std::streamoff(chosen->dataPos));
        in.read(reinterpret_cast<char*>(buffer.data()), std::streamsize(chosen->meta.gridSize));
        if (!in || std::uint64_t(in.gcount()) != chosen->meta.gridSize)
            throw FormatError("importLevelSet: " + where + " is truncated or unreadable");
        nanovdb::GridHandle<> handle(std::move(buffer));
        const auto* data = reinterpret_cast<const nanovdb::GridData*>(handle.data());
        if (chosen->meta.gridSize < sizeof(nanovdb::GridData) ||
            data->mGridType != chosen->meta.gridType || data->mGridClass != chosen->meta.gridClass)
            throw FormatError("importLevelSet: " + where + " is corrupt (" + label +
                              ": its header disagrees with the file's)");
        switch (chosen->meta.gridType) {
        case nanovdb::GridType::Fp4:
            return toOpenVdb<nanovdb::Fp4>(handle, label, where);
        case nanovdb::GridType::Fp8:
            return toOpenVdb<nanovdb::Fp8>(handle, label, where);
        case nanovdb::GridType::Fp16:
            return toOpenVdb<nanovdb::Fp16>(handle, label, where);
        case nanovdb::GridType::FpN:
            return toOpenVdb<nanovdb::FpN>(handle, label, where);
        case nanovdb::GridType::Double:
            return toOpenVdb<double>(handle, label, where);
        default:
            return toOpenVdb<float>(handle, label, where);
        }
    } catch (const std::bad_alloc&) {
        throw InputError("importLevelSet: reading " + where +
                         " ran out of memory (a corrupt file, or a grid too large for this "
                         "machine)");
    }
}

} // namespace adf::vdb::detail
