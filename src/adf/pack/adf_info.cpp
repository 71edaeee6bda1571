#include <adf/pack/adf_info.h>

#include <adf/pack/content_digest.h>

#include <cstdio>
#include <iomanip>
#include <sstream>

namespace adf {

namespace {

std::string quote(const std::string& s) {
    std::string out = "\"";
    for (unsigned char c : s) {
        if (c == '"' || c == '\\') {
            out += '\\';
            out += char(c);
        } else if (c < 0x20) {
            char buf[8];
            std::snprintf(buf, sizeof buf, "\\u%04x", c);
            out += buf;
        } else {
            out += char(c);
        }
    }
    return out + "\"";
}

std::string num(double v) {
    std::ostringstream os;
    os << std::setprecision(9) << v;
    return os.str();
}

template <typename T> std::string list(const std::vector<T>& v) {
    std::string s = "[";
    for (std::size_t i = 0; i < v.size(); ++i) s += (i ? ", " : "") + std::to_string(v[i]);
    return s + "]";
}

std::string bytesText(std::uint64_t b) {
    std::ostringstream os;
    os << std::fixed << std::setprecision(2);
    if (b >= (1u << 20))
        os << double(b) / double(1u << 20) << " MiB";
    else
        os << double(b) / 1024.0 << " KiB";
    return os.str();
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
    const auto dim = a.texDim();
    const auto perLevel = a.cellsPerLevel();
    const auto leaves = a.leavesPerLevel();
    std::uint64_t leafCount = 0;
    for (auto l : leaves) leafCount += l;
    std::ostringstream os;
    os << "{\n";
    os << "  \"mode\": " << quote(modeName(a.options.mode)) << ",\n";
    os << "  \"error_bound\": " << num(a.bound.absolute) << ",\n";
    os << "  \"relative\": " << num(a.bound.relative) << ",\n";
    os << "  \"exact\": " << (a.bound.exact ? "true" : "false") << ",\n";
    os << "  \"bound_holds\": " << quote(boundStatement(a)) << ",\n";
    os << "  \"capped_leaves\": " << a.bound.cappedLeaves << ",\n";
    os << "  \"max_depth\": " << a.options.maxDepth << ",\n";
    os << "  \"depth\": " << a.depth << ",\n";
    os << "  \"cells\": " << a.cellCount << ",\n";
    os << "  \"leaves\": " << leafCount << ",\n";
    os << "  \"cells_per_level\": " << list(perLevel) << ",\n";
    os << "  \"leaves_per_level\": " << list(leaves) << ",\n";
    os << "  \"bytes\": " << a.totalBytes() << ",\n";
    os << "  \"bytes_per_part\": {\"voxels\": " << a.voxelBytes()
       << ", \"normals\": " << a.normalBytes() << ", \"cells\": " << a.cellBytes()
       << ", \"hash\": " << a.hashBytes() << "},\n";
    os << "  \"texture_dims\": [" << dim[0] << ", " << dim[1] << ", " << dim[2] << "],\n";
    os << "  \"block_dims\": [" << a.blockDim[0] << ", " << a.blockDim[1] << ", " << a.blockDim[2]
       << "],\n";
    os << "  \"blocks\": " << a.blockCount << ",\n";
    os << "  \"unique_voxels\": " << a.uniqueVoxels << ",\n";
    os << "  \"replication_ratio\": " << num(a.replicationRatio()) << ",\n";
    os << "  \"naive_replication_ratio\": "
       << num(a.uniqueVoxels ? 8.0 * double(leafCount) / double(a.uniqueVoxels) : 0.0) << ",\n";
    os << "  \"hash\": {\"table_size\": " << a.cells.size() << ", \"offsets\": " << a.offsets.size()
       << ", \"load\": "
       << num(a.cells.empty() ? 0.0 : double(a.cellCount) / double(a.cells.size())) << "},\n";
    os << "  \"domain\": {\"origin\": [" << num(a.frame.origin.x) << ", " << num(a.frame.origin.y)
       << ", " << num(a.frame.origin.z) << "], \"size\": " << num(a.frame.size)
       << ", \"finest_cell\": " << num(a.frame.cellSize(a.depth)) << "},\n";
    os << "  \"build\": {\"max_error\": " << num(a.options.maxError)
       << ", \"relative\": " << num(a.options.relative)
       << ", \"isovalue\": " << num(a.options.isovalue)
       << ", \"samples_per_axis\": " << a.options.samplesPerAxis
       << ", \"sample_safety\": " << num(a.options.sampleSafety) << "},\n";
    const BuildTimings& t = a.timings;
    os << "  \"timings\": {\"extend\": " << num(t.extend) << ", \"subdivide\": " << num(t.subdivide)
       << ", \"normals\": " << num(t.normals) << ", \"pack\": " << num(t.pack)
       << ", \"hash\": " << num(t.hash) << ", \"total\": " << num(t.total()) << "},\n";
    os << "  \"source\": {\"description\": " << quote(a.source.description)
       << ", \"file\": " << quote(a.source.file) << ", \"grid\": " << quote(a.source.gridName)
       << ", \"voxel_size\": " << num(a.source.voxelSize)
       << ", \"extension\": " << quote(a.source.extension) << "},\n";
    os << "  \"content_digest\": " << quote(digestHex(contentDigest(a))) << "\n";
    os << "}\n";
    return os.str();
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
    os << "domain       origin (" << a.frame.origin.x << ", " << a.frame.origin.y << ", "
       << a.frame.origin.z << "), side " << a.frame.size << ", finest cell "
       << a.frame.cellSize(a.depth) << "\n";
    os << "cells        " << a.cellCount << " in " << (a.depth + 1) << " levels\n";
    os << "voxels       " << dim[0] << " x " << dim[1] << " x " << dim[2] << " texture, "
       << a.blockCount << " blocks, " << a.uniqueVoxels << " distinct positions, replication "
       << std::setprecision(3) << a.replicationRatio() << std::setprecision(6) << "\n";
    os << "bytes        " << bytesText(a.totalBytes()) << " = voxels " << bytesText(a.voxelBytes())
       << " + normals " << bytesText(a.normalBytes()) << " + cells " << bytesText(a.cellBytes())
       << " + hash " << bytesText(a.hashBytes()) << "\n";
    os << "hash         " << a.cells.size() << " slots (load " << std::setprecision(3)
       << (a.cells.empty() ? 0.0 : double(a.cellCount) / double(a.cells.size())) << "), "
       << a.offsets.size() << " offsets\n";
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
