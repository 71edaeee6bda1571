// Reading one grid of an untrusted VDB file: preflighted (vdb_preflight.cpp), chosen from the
// file's grid metadata, refused from its metadata unless OpenVDB reads it as a float or double
// tree, checked against the memory available, and only then read by OpenVDB.
//
// Why no child process: the preflight walks every length, count and mask that OpenVDB's reader
// trusts, so OpenVDB only reads files whose sizes are true, and blosc decompresses chunks whose
// headers agree with their sizes (the contract c-blosc is fuzzed under). The library is also used
// in-process from Python and from TBB-threaded programs, where fork() is unsafe. The fuzz_vdb
// harness (tests/fuzz) reads mutated files through this path under ASan in CI.

#include "detail.h"

#include <adf/core/error.h>
#include <adf/core/memory.h>
#include <adf/io/atomic_file.h>
#include <adf/io/file_extension.h>

#include <openvdb/io/File.h>

#include <algorithm>
#include <filesystem>
#include <new>
#include <utility>

namespace adf::vdb::detail {

namespace {

/// Bytes OpenVDB will allocate for the tree of grid @p name (the largest, if names repeat; an
/// instance's parent's).
std::uint64_t treeBytes(const std::vector<PreflightGrid>& grids, const std::string& name) {
    auto stripped = [](const std::string& s) { return s.substr(0, s.find('\x1e')); };
    std::uint64_t bytes = 0;
    for (const PreflightGrid& g : grids) {
        if (stripped(g.name) != name) continue;
        bytes = std::max(bytes, g.nodeBytes);
        if (!g.instanceOf.empty())
            bytes = std::max(bytes, treeBytes(grids, stripped(g.instanceOf)));
    }
    return bytes;
}

} // namespace

std::string joinNames(const std::vector<std::string>& names) {
    std::string s;
    for (const auto& x : names) s += (s.empty() ? "" : ", ") + x;
    return s.empty() ? std::string("none") : s;
}

InputError noSuchGrid(const std::string& where, const std::string& gridName,
                      const std::vector<std::string>& levelSets) {
    return InputError("importLevelSet: " + where + " has no grid " + inQuotes(gridName) +
                      " (level sets present: " + joinNames(levelSets) + ")");
}

void requireOneLevelSet(const std::string& where, const std::vector<std::string>& levelSets,
                        const std::vector<std::string>& grids) {
    if (levelSets.empty())
        throw InputError("importLevelSet: " + where +
                         " holds no level set (grids: " + joinNames(grids) + ")");
    if (levelSets.size() > 1)
        throw InputError("importLevelSet: " + where + " holds " + std::to_string(levelSets.size()) +
                         " level sets (" + joinNames(levelSets) +
                         "); name the one to read (--grid)");
}

void requireRegularFile(const std::string& path) {
    std::error_code ec;
    if (!std::filesystem::is_regular_file(path, ec))
        throw IoError("importLevelSet: cannot open '" + path + "': " +
                      (std::filesystem::exists(path, ec) ? "not a regular file" : "no such file"));
}

openvdb::GridBase::Ptr readGridFile(const std::string& path, const std::string& gridName,
                                    const std::string& where) {
    requireRegularFile(path);
    const std::vector<PreflightGrid> grids = preflightVdb(path, where);
    std::string chosen = gridName;
    try {
        openvdb::io::File file(path);
        file.open(/*delayLoad=*/false);
        const openvdb::GridPtrVecPtr metas = file.readAllGridMetadata();
        std::vector<std::string> levelSets, all;
        for (const auto& g : *metas) {
            const bool isLs = g->getGridClass() == openvdb::GRID_LEVEL_SET &&
                              (g->isType<openvdb::FloatGrid>() || g->isType<openvdb::DoubleGrid>());
            if (isLs) levelSets.push_back(inQuotes(g->getName()));
            all.push_back(inQuotes(g->getName()) + " (" + g->valueType() + ", " +
                          openvdb::GridBase::gridClassToString(g->getGridClass()) + ")");
        }
        if (metas->empty())
            throw FormatError("importLevelSet: " + where +
                              " holds no grids (an empty or truncated VDB file)");
        if (chosen.empty()) {
            requireOneLevelSet(where, levelSets, all);
            chosen = levelSets.front().substr(1, levelSets.front().size() - 2);
        } else if (!file.hasGrid(chosen)) {
            throw noSuchGrid(where, chosen, levelSets);
        }
        // Only float and double trees are preflighted: any other is refused before it is read.
        requireFloatOrDouble(*file.readGridMetadata(chosen), where);
        const double need = double(treeBytes(grids, chosen));
        const double available = double(availableMemoryBytes());
        if (available > 0.0 && need > available)
            throw InputError("importLevelSet: reading " + gridLabel(chosen, where) +
                             " needs about " + formatBytes(need) + ", but " +
                             formatBytes(available) + " of memory is available");
        openvdb::GridBase::Ptr base = file.readGrid(chosen);
        file.close();
        if (!base)
            throw FormatError("importLevelSet: " + where + ": grid '" + chosen + "' is unreadable");
        return base;
    } catch (const openvdb::Exception& e) {
        throw FormatError("importLevelSet: " + where + " is not a VDB file or is truncated (" +
                          e.what() + ")");
    } catch (const std::ios_base::failure& e) {
        throw FormatError("importLevelSet: " + where + " is truncated or unreadable (" + e.what() +
                          ")");
    } catch (const std::bad_alloc&) {
        throw InputError("importLevelSet: reading " + where +
                         " ran out of memory (a corrupt file, or a grid too large for this "
                         "machine)");
    }
}

openvdb::FloatGrid::Ptr readLevelSetFile(const std::string& path, const std::string& gridName,
                                         const std::string& where) {
    // The grid read is this function's alone: handed over, it becomes the band without a copy.
    openvdb::GridBase::Ptr grid = isNanoVdbPath(path) ? readNanoGridFile(path, gridName, where)
                                                      : readGridFile(path, gridName, where);
    return asFloatLevelSet(std::move(grid), where);
}

void writeGridFile(const openvdb::GridBase::Ptr& grid, const std::string& path,
                   const std::string& who) {
    AtomicFile file(path);
    try {
        openvdb::io::File f(file.tempPath());
        f.write({grid});
        f.close();
    } catch (const openvdb::Exception& e) {
        throw IoError(who + ": cannot write " + path + ": " + e.what());
    }
    file.commit();
}

} // namespace adf::vdb::detail

namespace adf::vdb {

bool isVdbPath(const std::string& path) {
    return lowerExtension(path) == ".vdb";
}

bool isNanoVdbPath(const std::string& path) {
    return lowerExtension(path) == ".nvdb";
}

} // namespace adf::vdb
