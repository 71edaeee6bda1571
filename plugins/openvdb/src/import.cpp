// Import of VDB level sets: a validated grid (validate.cpp; NanoVDB files are read by
// nanovdb_file.cpp into the same OpenVDB grid first), extended over the ADF's domain cube
// (band_extension.cpp), read as one sparse field (source_field.cpp). The domain is decided here,
// once, and carried by the field to the builder (Bastos & Celes 2008, section 2, build from the
// root cube).

#include "detail.h"

#include <adf/build/builder.h>
#include <adf/core/error.h>
#include <adf/core/memory.h>
#include <adf/openvdb/provenance.h>
#include <adf/openvdb/vdb.h>

#include <adf/gpu/layout.h>

#include <openvdb/tools/Count.h>
#include <openvdb/tools/SignedFloodFill.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <mutex>
#include <sstream>

namespace adf::vdb {

namespace {

using Clock = std::chrono::steady_clock;

double secondsSince(Clock::time_point t0) {
    return std::chrono::duration<double>(Clock::now() - t0).count();
}

/// Index box (voxel centres) covering world box @p b, plus one voxel all around.
openvdb::CoordBBox indexBox(const Box& b, const Lattice& lattice) {
    const Vec3 lo = (b.min - lattice.origin) / lattice.spacing;
    const Vec3 hi = (b.max - lattice.origin) / lattice.spacing;
    auto fl = [](double v) { return int(std::floor(v + 1e-6)) - 1; };
    auto ce = [](double v) { return int(std::ceil(v - 1e-6)) + 1; };
    return openvdb::CoordBBox(openvdb::Coord(fl(lo.x), fl(lo.y), fl(lo.z)),
                              openvdb::Coord(ce(hi.x), ce(hi.y), ce(hi.z)));
}

} // namespace

namespace detail {

std::string baseName(const std::string& path) {
    return std::filesystem::path(path).filename().string();
}

namespace {

/// Refuse only what will not fit, from what the extension will really hold.
/// @throw InputError if extending @p band over @p box needs more memory than is available
void requireExtensionFits(const openvdb::FloatGrid& band, ExtendMethod method, int farSpacing,
                          const openvdb::CoordBBox& box, const std::string& label) {
    const double need = extensionPeakBytes(band, method, farSpacing, box);
    const double available = double(availableMemoryBytes());
    if (available > 0.0 && need > available) {
        std::ostringstream s;
        s << "importLevelSet: extending " << label << " (" << band.tree().activeVoxelCount()
          << " active voxels, domain " << box.dim() << " voxels) with "
          << extensionRecord(method, farSpacing) << " needs about " << formatBytes(need) << ", but "
          << formatBytes(available) << " of memory is available"
          << (farSpacing > 1 ? "; use a coarser grid"
                             : "; use the default two-level extension (--far-spacing 0)");
        throw InputError(s.str());
    }
}

/// @throw InputError if a voxel of @p box has no distance in @p ext (beyond the band with no
///        extension: never build from clamped values)
void requireDomainCovered(const Extension& ext, const openvdb::CoordBBox& box, ExtendMethod method,
                          const std::string& label, double halfWidth) {
    openvdb::Coord first;
    const std::uint64_t bad = countUncovered(ext, box, first);
    if (!bad) return;
    std::ostringstream s;
    if (method == ExtendMethod::None) {
        s << "importLevelSet: " << label << " holds true distances only within its band ("
          << halfWidth << " world units), but the ADF domain has " << bad
          << " voxels beyond it, for example " << first
          << "; refusing to build from clamped values (extend with fast sweeping or exact "
             "distances)";
    } else {
        s << "importLevelSet: the " << extendMethodName(method) << " extension of " << label
          << " left " << bad << " voxels of the domain without a distance, for example " << first;
    }
    throw InputError(s.str());
}

/// The isovalue must name a surface that exists inside the domain.
/// @throw InputError if @p isovalue is outside the distances @p ext holds
void requireSurfaceAt(const Extension& ext, double isovalue, const std::string& label) {
    const auto range = openvdb::tools::minMax(ext.nearGrid->tree());
    float lo = range.min(), hi = range.max();
    for (const float v : ext.far.values) lo = std::min(lo, v), hi = std::max(hi, v);
    for (const MidLattice& mid : ext.mids) {
        const auto midRange = openvdb::tools::minMax(mid.grid->tree());
        lo = std::min(lo, midRange.min()), hi = std::max(hi, midRange.max());
    }
    if (isovalue <= double(lo) || isovalue >= double(hi)) {
        std::ostringstream s;
        s << "importLevelSet: isovalue " << isovalue << " of " << label
          << " names no surface: the extended distances span [" << lo << ", " << hi << "]";
        throw InputError(s.str());
    }
}

} // namespace

ImportedField makeField(openvdb::FloatGrid::Ptr band, const ExtendOptions& extend,
                        const std::string& where, const TriangleMesh* mesh, MeshSign sign) {
    const std::string label = gridLabel(band->getName(), where);
    if (!(extend.marginVoxels >= 0.0) || !std::isfinite(extend.marginVoxels))
        throw InputError("importLevelSet: marginVoxels must be >= 0");
    if (!std::isfinite(extend.isovalue))
        throw InputError("importLevelSet: the isovalue must be finite");
    const auto& xform = band->transform();
    const double vs = checkTransform(xform, label);
    const openvdb::Vec3d o = xform.indexToWorld(openvdb::Vec3d(0.0));
    const Lattice lattice{Vec3(o[0], o[1], o[2]), vs};
    const double halfWidth = double(band->background());

    // Make interior tiles negative whatever the writer did, so new voxels get the right sign
    // (a mesh's band signed by winding numbers or unsigned holds its signs already).
    if (sign == MeshSign::Flood) openvdb::tools::signedFloodFill(band->tree());

    // Bounds: the band's active voxels, the margin, and room for an offset surface outside it.
    const openvdb::CoordBBox active = band->evalActiveVoxelBoundingBox();
    const double grow = extend.marginVoxels * vs + std::max(0.0, extend.isovalue);
    Box bounds;
    bounds.min = lattice.origin + Vec3(active.min().x(), active.min().y(), active.min().z()) * vs -
                 Vec3(grow);
    bounds.max = lattice.origin + Vec3(active.max().x(), active.max().y(), active.max().z()) * vs +
                 Vec3(grow);

    ImportedField out;
    out.source.voxelSize = vs;
    VdbProvenance provenance;
    provenance.gridName = band->getName();
    const openvdb::Mat4d m = xform.baseMap()->getAffineMap()->getMat4();
    provenance.indexToWorld.emplace();
    for (int r = 0; r < 4; ++r)
        for (int c = 0; c < 4; ++c) (*provenance.indexToWorld)[std::size_t(r * 4 + c)] = m(r, c);
    out.method = extend.method;
    out.bandVoxels = band->tree().activeVoxelCount();
    out.bandHalfWidth = halfWidth;
    out.isovalue = extend.isovalue;

    // The domain cube, decided here once: the builder takes it from the field (domain()).
    int depth = int(ADF_MAX_LEVEL);
    const Frame frame = chooseFrame(bounds, lattice, depth, label);
    const openvdb::CoordBBox box = indexBox(frame.box(), lattice);
    const int farSpacing = extend.method == ExtendMethod::FastSweeping
                               ? farSpacingFor(extend.farSpacing, frame.size / vs)
                               : 1;
    out.farSpacing = farSpacing;

    requireExtensionFits(*band, extend.method, farSpacing, box, label);

    const auto t0 = Clock::now();
    const Vec3 at = (frame.origin - lattice.origin) / vs;
    const openvdb::Coord origin(int(std::lround(at.x)), int(std::lround(at.y)),
                                int(std::lround(at.z)));
    Extension ext = extendBand(band, extend, farSpacing, box, origin, mesh, sign);
    requireDomainCovered(ext, box, extend.method, label, halfWidth);
    out.extendSeconds = extend.method == ExtendMethod::None ? 0.0 : secondsSince(t0);
    out.nearVoxels = ext.nearGrid->tree().activeVoxelCount();
    out.farNodes = ext.far.values.size();

    if (extend.isovalue != 0.0) requireSurfaceAt(ext, extend.isovalue, label);

    const openvdb::Vec3d lo = xform.indexToWorld(box.min().asVec3d());
    const openvdb::Vec3d hi = xform.indexToWorld(box.max().asVec3d());
    const Box valid{Vec3(lo[0], lo[1], lo[2]), Vec3(hi[0], hi[1], hi[2])};
    std::ostringstream d;
    d << "level set '" << band->getName() << "'"
      << (where.empty() ? std::string() : " from " + where) << ", voxel " << vs << ", band +-"
      << halfWidth << ", extended by " << extendMethodName(extend.method);
    if (farSpacing > 1) d << " (far field every " << farSpacing << " voxels)";
    out.source.description = d.str();
    provenance.extension = extensionRecord(extend.method, farSpacing);
    provenance.writeTo(out.source);
    auto field = std::make_unique<SourceField>(ext.nearGrid, std::move(ext.mids),
                                               std::move(ext.far), frame, bounds, valid, d.str());
    for (const MidLattice& mid : field->mids()) out.midNodes += mid.grid->tree().activeVoxelCount();
    out.fieldBytes = field->memUsage();
    out.field = std::move(field);
    return out;
}

} // namespace detail

void initializeOpenVdb() {
    static std::once_flag once;
    std::call_once(once, [] { openvdb::initialize(); });
}

ImportedField levelSetField(openvdb::FloatGrid::ConstPtr grid, const ExtendOptions& extend,
                            const std::string& where) {
    initializeOpenVdb();
    return detail::makeField(detail::asFloatLevelSet(grid, where), extend, where, nullptr);
}

ImportedField anyGridField(openvdb::GridBase::ConstPtr grid, const ExtendOptions& extend,
                           const std::string& where) {
    initializeOpenVdb();
    return detail::makeField(detail::asFloatLevelSet(grid, where), extend, where, nullptr);
}

ImportedField importLevelSet(const std::string& path, const std::string& gridName,
                             const ExtendOptions& extend) {
    initializeOpenVdb();
    const auto t0 = Clock::now();
    const std::string where = detail::baseName(path);
    openvdb::FloatGrid::Ptr grid = detail::readLevelSetFile(path, gridName, where);
    const double load = secondsSince(t0);
    ImportedField out = detail::makeField(grid, extend, where, nullptr);
    out.loadSeconds = load;
    std::error_code ec;
    out.source.file = std::filesystem::absolute(path, ec).string();
    return out;
}

} // namespace adf::vdb