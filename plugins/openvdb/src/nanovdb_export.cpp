// Level sets out as NanoVDB files: the grid the OpenVDB export samples (export.cpp), or a level set
// read from a file, encoded by NanoVDB's own converter (nanovdb::OpenToNanoVDB, the class behind
// openToNanoVDB, used directly so that FpN's oracle can be set) with its full checksum, and
// written through nanovdb::io to a temporary file renamed into place.
//
// The Fp codecs quantise each 8^3 leaf between its minimum and maximum. Without dithering the
// converter rounds to the nearest code, so a value moves by at most half a quantum,
// (max - min) / (2 (2^bits - 1)); the quantum of every leaf is stored in the grid, which is how the
// bound of the file written is measured (quantisationOf). FpN picks per leaf the fewest bits whose
// rounded values the AbsDiff oracle accepts, decoding them as the reader does.

#include "detail.h"

#include <adf/core/error.h>
#include <adf/io/atomic_file.h>
#include <adf/openvdb/vdb.h>

#include <nanovdb/util/GridChecksum.h>
#include <nanovdb/util/IO.h>
#include <nanovdb/util/OpenToNanoVDB.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <type_traits>

namespace adf::vdb {

namespace {

using Clock = std::chrono::steady_clock;

/// The largest |stored - encoded| of any value of @p grid: half the largest leaf quantum for the
/// fixed-width codecs; for FpN, @p tolerance for the leaves the oracle accepted and half the
/// quantum of the 16-bit ones (16 bits is NanoVDB's last resort, taken without the oracle).
template <typename BuildT>
double quantisationOf(const nanovdb::NanoGrid<BuildT>& grid, float tolerance) {
    double q = 0.0;
    for (auto upper = grid.tree().root().beginChild(); upper; ++upper)
        for (auto lower = upper->beginChild(); lower; ++lower)
            for (auto leaf = lower->beginChild(); leaf; ++leaf) {
                const double half = 0.5 * double(leaf->data()->mQuantum);
                if constexpr (std::is_same_v<BuildT, nanovdb::FpN>)
                    q = std::max(q, leaf->data()->bitWidth() < 16
                                        ? std::min(half, double(tolerance))
                                        : half);
                else
                    q = std::max(q, half);
            }
    return q;
}

template <typename BuildT>
nanovdb::GridHandle<> encode(const openvdb::FloatGrid& grid, float tolerance,
                             double& quantisation) {
    nanovdb::OpenToNanoVDB<float, BuildT, nanovdb::AbsDiff> converter;
    if constexpr (std::is_same_v<BuildT, nanovdb::FpN>) converter.oracle().setTolerance(tolerance);
    converter.enableDithering(false); // round to the nearest code: the bound above holds
    // The default checksum is partial (headers only); the full one covers every node.
    nanovdb::GridHandle<> handle =
        converter(grid, nanovdb::StatsMode::Default, nanovdb::ChecksumMode::Full, 0);
    quantisation = 0.0;
    if constexpr (!std::is_same_v<BuildT, float>)
        quantisation = quantisationOf(*handle.grid<BuildT>(), tolerance);
    return handle;
}

/// Encode @p grid with @p codec and write it to @p outPath atomically; fills the NanoReport
/// fields after `grid`.
void writeNano(const openvdb::FloatGrid& grid, const std::string& outPath, NanoCodec codec,
               double tolerance, NanoReport& report) {
    if (grid.tree().activeVoxelCount() == 0)
        throw InputError("exportNanoVdb: the level set has no active voxels; nothing to write");
    const auto tol = float(tolerance);
    double q = 0.0;
    nanovdb::GridHandle<> handle;
    switch (codec) {
    case NanoCodec::Float:
        handle = encode<float>(grid, tol, q);
        break;
    case NanoCodec::Fp16:
        handle = encode<nanovdb::Fp16>(grid, tol, q);
        break;
    case NanoCodec::Fp8:
        handle = encode<nanovdb::Fp8>(grid, tol, q);
        break;
    case NanoCodec::Fp4:
        handle = encode<nanovdb::Fp4>(grid, tol, q);
        break;
    case NanoCodec::FpN:
        handle = encode<nanovdb::FpN>(grid, tol, q);
        break;
    }
    report.codec = codec;
    report.tolerance = codec == NanoCodec::FpN ? double(tol) : 0.0;
    report.quantisationWorld = q;
    report.gridBytes = handle.size();
    AtomicFile file(outPath);
    try {
        nanovdb::io::writeGrid(file.tempPath(), handle, nanovdb::io::Codec::NONE);
    } catch (const std::exception& e) {
        throw IoError("exportNanoVdb: cannot write " + outPath + ": " + e.what());
    }
    std::error_code ec;
    report.fileBytes = std::filesystem::file_size(file.tempPath(), ec);
    file.commit();
}

double checkedTolerance(const NanoOptions& nano, const char* fn) {
    if (!std::isfinite(nano.tolerance) || nano.tolerance < 0.0)
        throw InputError(std::string(fn) + ": the tolerance must be a finite number >= 0");
    if (nano.tolerance > 0.0 && nano.codec != NanoCodec::FpN)
        throw InputError(std::string(fn) + ": a tolerance is for the fpn codec, not " +
                         nanoCodecName(nano.codec));
    return nano.tolerance;
}

} // namespace

const char* nanoCodecName(NanoCodec codec) {
    switch (codec) {
    case NanoCodec::Float:
        return "float";
    case NanoCodec::Fp16:
        return "fp16";
    case NanoCodec::Fp8:
        return "fp8";
    case NanoCodec::Fp4:
        return "fp4";
    case NanoCodec::FpN:
        return "fpn";
    }
    return "?";
}

NanoCodec parseNanoCodec(const std::string& name) {
    std::string n = name;
    for (char& c : n) c = char(std::tolower(static_cast<unsigned char>(c)));
    for (const NanoCodec c :
         {NanoCodec::Float, NanoCodec::Fp16, NanoCodec::Fp8, NanoCodec::Fp4, NanoCodec::FpN})
        if (n == nanoCodecName(c)) return c;
    throw InputError("unknown NanoVDB codec '" + name + "'; expected float, fp16, fp8, fp4 or fpn");
}

NanoReport exportNanoVdb(const Adf& adf, const std::string& outPath, const ExportOptions& options,
                         const NanoOptions& nano) {
    double tolerance = checkedTolerance(nano, "exportNanoVdb");
    NanoReport report;
    auto grid = toLevelSet(adf, options, &report.grid);
    const auto t0 = Clock::now();
    if (nano.codec == NanoCodec::FpN && tolerance == 0.0)
        tolerance =
            adf.bound.absolute > 0.0 ? 0.5 * adf.bound.absolute : 0.25 * report.grid.voxelSize;
    writeNano(*grid, outPath, nano.codec, tolerance, report);
    report.grid.seconds += std::chrono::duration<double>(Clock::now() - t0).count();
    return report;
}

NanoReport levelSetToNanoVdb(const std::string& inPath, const std::string& outPath,
                             const std::string& gridName, const NanoOptions& nano) {
    double tolerance = checkedTolerance(nano, "levelSetToNanoVdb");
    initializeOpenVdb();
    const auto t0 = Clock::now();
    const std::string where = detail::baseName(inPath);
    const openvdb::FloatGrid::Ptr grid = detail::readLevelSetFile(inPath, gridName, where);
    const double vs = grid->transform().voxelSize()[0];
    if (nano.codec == NanoCodec::FpN && tolerance == 0.0) tolerance = 0.25 * vs;
    NanoReport report;
    report.grid.gridName = grid->getName();
    report.grid.voxelSize = vs;
    report.grid.activeVoxels = grid->tree().activeVoxelCount();
    writeNano(*grid, outPath, nano.codec, tolerance, report);
    report.grid.seconds = std::chrono::duration<double>(Clock::now() - t0).count();
    return report;
}

} // namespace adf::vdb
