// Surface meshes of one level set: `adf mesh`'s contourAdf on the ADF of it against OpenVDB's
// volumeToMesh on the level set itself, in one process. For each method and adaptivity: triangles
// (volumeToMesh's quads count as two), vertices, the median wall time of several runs (both
// spread over every core by TBB), whether the mesh is a closed 2-manifold, and its distance to
// the source's own zero iso-surface: |phi| sampled trilinearly from the source grid at every
// vertex and every triangle's centroid, max and mean, in voxels. volumeToMesh runs at adaptivity 0
// and 0.5, contourAdf at 0 and 1 and with a tolerance of volumeToMesh 0.5's max error.
//
// Usage: adf_mesh_extract SOURCE.vdb FIELD.adf [RUNS] ; prints one JSON object per line.

#include "bench_common.h"

#include <adf/adf.h>
#include <adf/mesh/contour.h>

#include <openvdb/io/File.h>
#include <openvdb/openvdb.h>
#include <openvdb/tools/Interpolation.h>
#include <openvdb/tools/VolumeToMesh.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <functional>
#include <optional>
#include <string>
#include <vector>

namespace {

double medianSeconds(int runs, const std::function<void()>& f) {
    std::vector<double> t;
    for (int i = 0; i < runs; ++i) {
        const auto t0 = adf::bench::Clock::now();
        f();
        t.push_back(adf::bench::secondsSince(t0));
    }
    return adf::bench::median(t);
}

struct Deviation {
    double max = 0.0, mean = 0.0; ///< voxels
};

/// |phi| of the source at @p mesh's vertices and centroids, trilinear, in voxels.
Deviation deviation(const openvdb::FloatGrid& grid, const adf::TriangleMesh& mesh) {
    openvdb::tools::GridSampler<openvdb::FloatGrid, openvdb::tools::BoxSampler> sampler(grid);
    const double voxel = grid.voxelSize()[0];
    Deviation d;
    std::size_t n = 0;
    const auto at = [&](const adf::Vec3& p) {
        const double v = std::abs(double(sampler.wsSample(openvdb::Vec3d(p.x, p.y, p.z)))) / voxel;
        d.max = std::max(d.max, v);
        d.mean += v;
        ++n;
    };
    for (const adf::Vec3& p : mesh.points) at(p);
    for (const auto& t : mesh.triangles)
        at((mesh.points[t[0]] + mesh.points[t[1]] + mesh.points[t[2]]) / 3.0);
    d.mean /= double(std::max<std::size_t>(n, 1));
    return d;
}

/// One JSON line; the deviation measured.
Deviation print(const char* method, double adaptivity, double toleranceVoxels,
                const adf::TriangleMesh& mesh, double seconds, const openvdb::FloatGrid& grid) {
    const Deviation d = deviation(grid, mesh);
    const adf::MeshTopology topo = adf::meshTopology(mesh);
    std::printf("{\"method\": \"%s\", \"adaptivity\": %g, \"tolerance_voxels\": %.6f, "
                "\"triangles\": %zu, \"vertices\": %zu, "
                "\"seconds\": %.6f, \"max_voxels\": %.6f, \"mean_voxels\": %.6f, "
                "\"closed_manifold\": %s, \"problem\": \"%s\"}\n",
                method, adaptivity, toleranceVoxels, mesh.triangles.size(), mesh.points.size(),
                seconds, d.max, d.mean, topo.isClosedManifold() ? "true" : "false",
                topo.problem().c_str());
    std::fflush(stdout);
    return d;
}

} // namespace

int main(int argc, char** argv) {
    if (argc < 3) {
        std::fprintf(stderr, "usage: adf_mesh_extract SOURCE.vdb FIELD.adf [RUNS]\n");
        return 1;
    }
    openvdb::initialize();
    const int runs = argc > 3 ? std::max(1, std::atoi(argv[3])) : 3;
    openvdb::io::File file(argv[1]);
    file.open(false);
    const auto grid =
        openvdb::gridPtrCast<openvdb::FloatGrid>(file.readGrid(file.beginName().gridName()));
    file.close();
    if (!grid) {
        std::fprintf(stderr, "adf_mesh_extract: %s holds no float grid\n", argv[1]);
        return 2;
    }
    const adf::Adf field = adf::loadAdf(argv[2]);

    // volumeToMesh first: its max error at 0.5 is the tolerance adf simplifies to.
    double vdbMaxVoxels = 0.0;
    for (const double a : {0.0, 0.5}) {
        std::vector<openvdb::Vec3s> points;
        std::vector<openvdb::Vec3I> tris;
        std::vector<openvdb::Vec4I> quads;
        const double s = medianSeconds(runs, [&] {
            points.clear(), tris.clear(), quads.clear();
            openvdb::tools::volumeToMesh(*grid, points, tris, quads, 0.0, a);
        });
        adf::TriangleMesh mesh;
        for (const auto& p : points) mesh.points.emplace_back(p[0], p[1], p[2]);
        for (const auto& t : tris) mesh.triangles.push_back({t[0], t[1], t[2]});
        for (const auto& q : quads) {
            mesh.triangles.push_back({q[0], q[1], q[2]});
            mesh.triangles.push_back({q[0], q[2], q[3]});
        }
        if (adf::enclosedVolume(mesh) < 0) // faced outward like contourAdf's, for the topology
            for (auto& t : mesh.triangles) std::swap(t[1], t[2]);
        const Deviation d = print("volumeToMesh", a, 0.0, mesh, s, *grid);
        if (a == 0.5) vdbMaxVoxels = d.max;
    }
    const double voxel = grid->voxelSize()[0];
    const auto contour = [&](std::optional<double> adaptivity, double toleranceVoxels) {
        adf::ContourOptions options;
        options.adaptivity = adaptivity;
        options.isovalue = 0.0;
        if (toleranceVoxels > 0) options.tolerance = toleranceVoxels * voxel;
        adf::TriangleMesh mesh;
        const double s = medianSeconds(runs, [&] { mesh = adf::contourAdf(field, options); });
        print("adf", adaptivity.value_or(1.0), toleranceVoxels, mesh, s, *grid);
    };
    contour(0.0, 0.0);
    contour(1.0, 0.0);
    // At volumeToMesh 0.5's max error, when the ADF's bound leaves room for it.
    if (vdbMaxVoxels * voxel >= field.bound.absolute) contour(std::nullopt, vdbMaxVoxels);
    return 0;
}
