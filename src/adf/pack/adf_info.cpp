#include <adf/pack/adf_info.h>

#include <adf/pack/content_digest.h>
#include <adf/pack/pack.h>
#include <adf/query/continuity.h>

#include <nlohmann/json.hpp>

#include <iomanip>
#include <sstream>

namespace adf {

namespace {

std::string bytesText(std::uint64_t b) {
    std::ostringstream os;
    os << std::fixed << std::setprecision(2);
    if (b >= (1u << 20))
        os << double(b) / double(1u << 20) << " MiB";
    else
        os << double(b) / 1024.0 << " KiB";
    return os.str();
}

/// Occupied slots of the cell table over its size: a slot per cell that has children, which is
/// one cell in 8 but the root (layout.h).
double hashLoad(const Adf& a) {
    if (a.cells.empty() || a.cellCount == 0) return 0.0;
    return double((a.cellCount - 1) / 8) / double(a.cells.size());
}

} // namespace

std::string boundStatement(const Adf& a) {
    std::ostringstream os;
    os << std::setprecision(6);
    if (a.options.mode == Mode::Complete)
        os << "|error| <= " << a.bound.absolute << " everywhere in the domain";
    else
        os << "|error| <= " << a.bound.absolute << " in cells meeting the iso-surface "
           << a.options.isovalue << ", and <= max(" << a.bound.absolute << ", " << a.bound.relative
           << " * |d - " << a.options.isovalue << "|) elsewhere in the domain";
    os << (a.bound.exact ? " (exact: " : " (") << a.bound.how << ")";
    return os.str();
}

std::string infoJson(const Adf& a) {
    using Json = nlohmann::ordered_json; // keys in the order written
    const auto leaves = a.leavesPerLevel();
    std::uint64_t leafCount = 0;
    for (auto l : leaves) leafCount += l;
    const BuildTimings& t = a.timings;
    Json j;
    j["mode"] = modeName(a.options.mode);
    j["error_bound"] = a.bound.absolute;
    j["relative"] = a.bound.relative;
    j["exact"] = a.bound.exact;
    j["bound_holds"] = boundStatement(a);
    j["capped_leaves"] = a.bound.cappedLeaves;
    const Continuity cont = measureContinuity(a);
    j["crack_free"] = a.options.crackFree;
    j["continuity"] = {{"largest_jump", cont.largestJump},
                       {"largest_excess", cont.largestExcess},
                       {"junctions", cont.junctions},
                       {"cracked", cont.cracked}};
    j["max_depth"] = a.options.maxDepth;
    j["depth"] = a.depth;
    j["cells"] = a.cellCount;
    j["leaves"] = leafCount;
    j["cells_per_level"] = a.cellsPerLevel();
    j["leaves_per_level"] = leaves;
    j["bytes"] = a.totalBytes();
    j["bytes_per_part"] = {{"voxels", a.voxelBytes()},
                           {"normals", a.normalBytes()},
                           {"cells", a.cellBytes()},
                           {"hash", a.hashBytes()}};
    j["texture_dims"] = a.texDim();
    j["block_dims"] = a.blockDim;
    j["blocks"] = a.blockCount;
    j["voxel_bits"] = a.voxelBits;
    j["normals"] =
        normalSourceName(a.hasNormalTexture() ? NormalSource::Stored : NormalSource::Field);
    j["unique_voxels"] = a.uniqueVoxels;
    j["replication_ratio"] = a.replicationRatio();
    j["naive_replication_ratio"] =
        a.uniqueVoxels ? 8.0 * double(leafCount) / double(a.uniqueVoxels) : 0.0;
    j["hash"] = {
        {"table_size", a.cells.size()}, {"offsets", a.offsets.size()}, {"load", hashLoad(a)}};
    j["domain"] = {{"origin", {a.frame.origin.x, a.frame.origin.y, a.frame.origin.z}},
                   {"size", a.frame.size},
                   {"finest_cell", a.frame.cellSize(a.depth)}};
    j["build"] = {{"max_error", a.options.maxError},
                  {"relative", a.options.relative},
                  {"isovalue", a.options.isovalue},
                  {"samples_per_axis", a.options.samplesPerAxis},
                  {"sample_safety", a.options.sampleSafety}};
    j["timings"] = {{"extend", t.extend}, {"subdivide", t.subdivide}, {"normals", t.normals},
                    {"pack", t.pack},     {"hash", t.hash},           {"total", t.total()}};
    j["source"] = {{"description", a.source.description},
                   {"file", a.source.file},
                   {"voxel_size", a.source.voxelSize}};
    // The provenance record's fields beside SourceInfo's own (its keys never collide with them).
    if (!a.source.provenance.kind.empty()) j["source"]["provenance"] = a.source.provenance.kind;
    for (const auto& [key, value] : a.source.provenance.fields) j["source"][key] = value;
    j["content_digest"] = digestHex(contentDigest(a));
    // Invalid UTF-8 in a source path becomes U+FFFD rather than an exception.
    return j.dump(2, ' ', false, Json::error_handler_t::replace) + "\n";
}

std::string infoText(const Adf& a) {
    const auto dim = a.texDim();
    const auto perLevel = a.cellsPerLevel();
    const auto leaves = a.leavesPerLevel();
    std::ostringstream os;
    os << std::setprecision(6);
    os << "source       " << a.source.description;
    if (!a.source.file.empty()) os << " (" << a.source.file << ")";
    os << "\nmode         " << modeName(a.options.mode) << ", max error " << a.options.maxError;
    if (a.options.mode == Mode::Superficial)
        os << ", relative " << a.options.relative << ", isovalue " << a.options.isovalue;
    os << ", max depth " << a.options.maxDepth << "\n";
    os << "bound        " << boundStatement(a) << "\n";
    const Continuity cont = measureContinuity(a);
    if (a.options.crackFree)
        os << "continuity   crack-free: T-junctions constrained at build; largest jump "
           << cont.largestJump
           << (cont.largestExcess <= 0.0 ? " (rounding)" : " (MORE than rounding)") << " over "
           << cont.junctions << " junctions\n";
    else
        os << "continuity   not crack-free: largest jump " << cont.largestJump << ", at "
           << cont.cracked << " of " << cont.junctions
           << " junctions (where leaves of different sizes meet; convert with --crack-free)\n";
    os << "domain       origin (" << a.frame.origin.x << ", " << a.frame.origin.y << ", "
       << a.frame.origin.z << "), side " << a.frame.size << ", finest cell "
       << a.frame.cellSize(a.depth) << "\n";
    os << "cells        " << a.cellCount << " in " << (a.depth + 1) << " levels\n";
    os << "voxels       " << dim[0] << " x " << dim[1] << " x " << dim[2] << " texture, "
       << a.blockCount << " blocks, "
       << (a.voxelBits == int(ADF_VOXEL_BITS_FLOAT) ? std::string("float")
                                                    : std::to_string(a.voxelBits) + "-bit codes")
       << ", " << a.uniqueVoxels << " distinct positions, replication " << std::setprecision(3)
       << a.replicationRatio() << std::setprecision(6) << "\n";
    os << "normals      "
       << (a.hasNormalTexture() ? "stored: 16-bit octahedral texture of the source's normals"
                                : "field: none stored (distance-only), shaded from the voxels")
       << "\n";
    os << "bytes        " << bytesText(a.totalBytes()) << " = voxels " << bytesText(a.voxelBytes())
       << " + normals " << bytesText(a.normalBytes()) << " + cells " << bytesText(a.cellBytes())
       << " + hash " << bytesText(a.hashBytes()) << "\n";
    os << "hash         " << a.cells.size() << " slots (load " << std::setprecision(3)
       << hashLoad(a) << "), " << a.offsets.size() << " offsets\n";
    os << "digest       " << digestHex(contentDigest(a)) << " (content digest, FNV-1a 64)\n";
    const BuildTimings& t = a.timings;
    os << std::fixed << std::setprecision(3);
    os << "build time   " << t.total() << " s = extend " << t.extend << " + subdivide "
       << t.subdivide << " + normals " << t.normals << " + pack " << t.pack << " + hash " << t.hash
       << "\n";
    os << "level        cells     leaves\n";
    for (std::size_t l = 0; l < perLevel.size(); ++l)
        os << std::setw(5) << l << std::setw(12) << perLevel[l] << std::setw(11) << leaves[l]
           << "\n";
    return os.str();
}

} // namespace adf
