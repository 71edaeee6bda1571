// Meshes to level sets (OpenVDB's meshToVolume, Museth 2013's exact closest-primitive distances
// in a band) and the exact extension of a level set's band over the ADF domain.

#include "detail.h"

#include <adf/core/error.h>
#include <adf/io/atomic_file.h>
#include <adf/openvdb/provenance.h>
#include <adf/openvdb/vdb.h>

#include <openvdb/tools/MeshToVolume.h>
#include <openvdb/tools/VolumeToMesh.h>
#include <openvdb/tree/LeafManager.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <sstream>

namespace adf::vdb {

namespace {

using Clock = std::chrono::steady_clock;

struct OvdbMesh {
    std::vector<openvdb::Vec3s> points; // index space
    std::vector<openvdb::Vec3I> triangles;
    std::vector<openvdb::Vec4I> quads;
};

OvdbMesh toIndexSpace(const TriangleMesh& mesh, const openvdb::math::Transform& xform) {
    OvdbMesh m;
    m.points.reserve(mesh.points.size());
    for (const auto& p : mesh.points)
        m.points.push_back(openvdb::Vec3s(xform.worldToIndex(openvdb::Vec3d(p[0], p[1], p[2]))));
    m.triangles.reserve(mesh.triangles.size());
    for (const auto& t : mesh.triangles) m.triangles.emplace_back(t[0], t[1], t[2]);
    return m;
}

/// Band widths (voxels) that reach every voxel of @p box from a surface inside @p surfaceBox.
void bandsFor(const openvdb::CoordBBox& box, const openvdb::CoordBBox& surfaceBox, float& ex,
              float& in) {
    const openvdb::Coord d = box.dim();
    ex = float(std::sqrt(double(d.x()) * d.x() + double(d.y()) * d.y() + double(d.z()) * d.z())) +
         2.f;
    const openvdb::Coord s = surfaceBox.dim();
    in = float(std::max({s.x(), s.y(), s.z()})) * 0.5f + 2.f;
}

/// How a description says the sign was decided.
std::string signPhrase(MeshSign sign) {
    switch (sign) {
    case MeshSign::Winding:
        return "signed by winding numbers";
    case MeshSign::Unsigned:
        return "unsigned distance";
    default:
        return "signed by flood fill";
    }
}

/// The voxel size of a mesh conversion: options.voxelSize, or the longest side of the mesh's
/// bounding box over options.resolution. @p who and @p name start the error messages.
double voxelSizeFor(const TriangleMesh& mesh, const MeshOptions& options, const std::string& who,
                    const std::string& name) {
    if (options.voxelSize > 0.0) return options.voxelSize;
    if (options.resolution < 8 || options.resolution > 4096)
        throw InputError(who + ": resolution " + std::to_string(options.resolution) +
                         " is outside [8, 4096] voxels");
    const double longest = longestSide(mesh);
    if (!(longest > 0.0)) throw InputError(who + ": " + name + " is flat or a point (zero extent)");
    return longest / double(options.resolution);
}

} // namespace

const char* meshSignName(MeshSign sign) {
    switch (sign) {
    case MeshSign::Auto:
        return "auto";
    case MeshSign::Flood:
        return "flood";
    case MeshSign::Winding:
        return "winding";
    case MeshSign::Unsigned:
        return "unsigned";
    }
    return "?";
}

MeshSign parseMeshSign(const std::string& name) {
    for (MeshSign s : {MeshSign::Auto, MeshSign::Flood, MeshSign::Winding, MeshSign::Unsigned})
        if (name == meshSignName(s)) return s;
    throw InputError("unknown sign '" + name + "'; expected auto, flood, winding or unsigned");
}

openvdb::FloatGrid::Ptr meshToLevelSet(const TriangleMesh& mesh, double voxelSize,
                                       double halfWidthVoxels, MeshSign sign) {
    initializeOpenVdb();
    if (!(voxelSize >= 1e-5 && voxelSize <= 1e5)) {
        std::ostringstream s;
        s << "meshToLevelSet: voxel size " << voxelSize << " is outside [1e-5, 1e5]";
        throw InputError(s.str());
    }
    if (!(halfWidthVoxels >= 1.0 && halfWidthVoxels <= 1000.0))
        throw InputError("meshToLevelSet: the half width must be in [1, 1000] voxels");
    if (mesh.triangles.empty()) throw InputError("meshToLevelSet: the mesh has no triangles");
    auto xform = openvdb::math::Transform::createLinearTransform(voxelSize);
    const OvdbMesh m = toIndexSpace(mesh, *xform);
    openvdb::tools::QuadAndTriangleDataAdapter<openvdb::Vec3s, openvdb::Vec3I> adapter(m.points,
                                                                                       m.triangles);
    if (sign == MeshSign::Auto) sign = detail::autoSign(meshTopology(mesh));
    // Flood: OpenVDB signs the band itself. The others start from its unsigned distances.
    const int flags = sign == MeshSign::Flood ? 0 : openvdb::tools::UNSIGNED_DISTANCE_FIELD;
    auto grid = openvdb::tools::meshToVolume<openvdb::FloatGrid>(
        adapter, *xform, float(halfWidthVoxels), float(halfWidthVoxels), flags);
    grid->setGridClass(openvdb::GRID_LEVEL_SET);
    if (sign == MeshSign::Winding) {
        // A winding number counts a triangle that faces the other way negatively: triangles that
        // disagree with their neighbours are turned to agree first (each part keeps the
        // orientation of most of its area).
        if (meshTopology(mesh).misorientedEdges > 0) {
            TriangleMesh coherent = mesh;
            (void)orientCoherently(coherent);
            detail::signByWindingNumbers(*grid, coherent);
        } else {
            detail::signByWindingNumbers(*grid, mesh);
        }
    }
    return grid;
}

namespace detail {

namespace {

/// @p mesh (or, if null, the zero iso-surface of @p band) in the index space of @p xform, quads
/// split into triangles (one adapter type, one instantiation).
OvdbMesh surfaceIn(const openvdb::FloatGrid& band, const TriangleMesh* mesh,
                   const openvdb::math::Transform& xform) {
    OvdbMesh m;
    if (mesh) {
        m = toIndexSpace(*mesh, xform);
    } else {
        // The band's zero iso-surface, in world space, to the index space of xform.
        std::vector<openvdb::Vec3s> points;
        openvdb::tools::volumeToMesh(band, points, m.triangles, m.quads, 0.0, 0.0, true);
        m.points.reserve(points.size());
        for (const auto& p : points) m.points.push_back(openvdb::Vec3s(xform.worldToIndex(p)));
    }
    if (m.triangles.empty() && m.quads.empty())
        throw InputError("importLevelSet: grid '" + band.getName() +
                         "' has no zero crossing; the extension needs a surface");
    for (const auto& q : m.quads) {
        m.triangles.emplace_back(q[0], q[1], q[2]);
        m.triangles.emplace_back(q[0], q[2], q[3]);
    }
    m.quads.clear();
    return m;
}

openvdb::FloatGrid::Ptr distancesTo(const OvdbMesh& m, const openvdb::math::Transform& xform,
                                    float exBand, float inBand, bool isUnsigned) {
    openvdb::tools::QuadAndTriangleDataAdapter<openvdb::Vec3s, openvdb::Vec3I> adapter(m.points,
                                                                                       m.triangles);
    return openvdb::tools::meshToVolume<openvdb::FloatGrid>(
        adapter, xform, exBand, inBand, isUnsigned ? openvdb::tools::UNSIGNED_DISTANCE_FIELD : 0);
}

} // namespace

MeshSign autoSign(const MeshTopology& topology) {
    return topology.isClosed() ? MeshSign::Flood : MeshSign::Winding;
}

openvdb::FloatGrid::Ptr extendExact(const openvdb::FloatGrid& band, const TriangleMesh* mesh,
                                    MeshSign sign, const openvdb::CoordBBox& box) {
    const auto& xform = band.transform();
    const OvdbMesh m = surfaceIn(band, mesh, xform);
    float ex = 0.f, in = 0.f;
    bandsFor(box, band.evalActiveVoxelBoundingBox(), ex, in);
    const bool fromBand = mesh && sign != MeshSign::Flood;
    // The mesh's own flood fill would leak through its holes: unsigned distances, signed as the
    // band is (a winding-signed band is signed everywhere, tiles included).
    openvdb::FloatGrid::Ptr out =
        distancesTo(m, xform, fromBand ? std::max(ex, in) : ex, in, fromBand);
    if (fromBand) {
        openvdb::tree::LeafManager<openvdb::FloatTree> leaves(out->tree());
        leaves.foreach ([&](openvdb::FloatTree::LeafNodeType& leaf, std::size_t) {
            auto acc = band.getConstAccessor();
            for (auto it = leaf.beginValueOn(); it; ++it)
                if (acc.getValue(it.getCoord()) < 0.f) it.setValue(-std::abs(*it));
        });
    }
    if (!mesh) {
        // Keep the source's own band values: the ADF must reproduce them.
        const float bg = band.background();
        auto acc = out->getAccessor();
        for (auto it = band.tree().cbeginValueOn(); it; ++it)
            if (it.isVoxelValue() && std::abs(*it) < bg) acc.setValue(it.getCoord(), *it);
    }
    return out;
}

} // namespace detail

namespace {

/// A mesh read from a file, its narrow-band level set (named after the file) and what a report
/// says of them.
struct MeshBand {
    TriangleMesh mesh;
    openvdb::FloatGrid::Ptr grid;
    MeshReport report;
};

/// Read the mesh at @p path and make its band at the voxel size and with the sign @p options ask.
/// @throw as readMesh; InputError naming @p who if the voxel size is out of range
MeshBand meshBand(const std::string& path, const MeshOptions& options, const std::string& who) {
    MeshBand b;
    b.mesh = readMesh(path);
    const MeshTopology topo = meshTopology(b.mesh);
    const double vs = voxelSizeFor(b.mesh, options, who, detail::baseName(path));
    const MeshSign sign = options.sign == MeshSign::Auto ? detail::autoSign(topo) : options.sign;
    b.grid = meshToLevelSet(b.mesh, vs, options.halfWidthVoxels, sign);
    b.grid->setName(std::filesystem::path(path).stem().string());
    MeshReport& r = b.report;
    r.isMesh = true;
    r.vertices = b.mesh.points.size();
    r.triangles = b.mesh.triangles.size();
    r.boundaryEdges = topo.boundaryEdges;
    r.nonManifoldEdges = topo.nonManifoldEdges;
    r.voxelSize = vs;
    r.sign = sign;
    return b;
}

} // namespace

ImportedField importMesh(const std::string& path, const MeshOptions& options,
                         const ExtendOptions& extend) {
    const auto t0 = Clock::now();
    const MeshBand band = meshBand(path, options, "importMesh");
    const TriangleMesh& mesh = band.mesh;
    const double vs = band.report.voxelSize;
    const MeshSign sign = band.report.sign;
    if (band.grid->tree().activeVoxelCount() == 0)
        throw InputError("importMesh: " + detail::baseName(path) +
                         " gave an empty level set (is the voxel size far larger than the mesh?)");
    const double load = std::chrono::duration<double>(Clock::now() - t0).count();
    ExtendOptions ext = extend;
    // An unsigned distance has no surface at 0 to draw: a shell one voxel thick, unless asked.
    if (sign == MeshSign::Unsigned && ext.isovalue == 0.0) ext.isovalue = vs;
    ImportedField out = detail::makeField(band.grid, ext, detail::baseName(path), &mesh, sign);
    out.loadSeconds = load;
    VdbProvenance provenance = VdbProvenance::readFrom(out.source);
    provenance.sign = meshSignName(sign);
    provenance.writeTo(out.source);
    std::error_code ec;
    out.source.file = std::filesystem::absolute(path, ec).string();
    out.mesh = band.report;
    out.source.description = "mesh " + detail::baseName(path) + " (" +
                             std::to_string(mesh.triangles.size()) + " triangles, " +
                             signPhrase(sign) + "), " + out.source.description;
    return out;
}

MeshReport meshToLevelSet(const std::string& meshPath, const std::string& vdbPath,
                          const MeshOptions& options) {
    initializeOpenVdb();
    if (sameFile(meshPath, vdbPath))
        throw InputError("meshToLevelSet: the output " + vdbPath + " is the input");
    const MeshBand band = meshBand(meshPath, options, "meshToLevelSet");
    band.grid->setSaveFloatAsHalf(false);
    detail::writeGridFile(band.grid, vdbPath, "meshToLevelSet");
    return band.report;
}

} // namespace adf::vdb
