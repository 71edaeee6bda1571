// Band extension (Bastos & Celes 2008 build from a distance field over the whole domain; a level
// set holds one only in its narrow band). The default is two-level: the band widened by s voxels
// with OpenVDB's sparse fast sweeping (Zhao 2005; tools::dilateSdf) as the near field, and
// distances to the band's surface points on a lattice s voxels apart as the far field
// (Danielsson 1980's vector distance transform). Nothing is resampled at every voxel of the
// domain: the two are read together through SourceField (source_field.h). The methods that do
// compute every voxel (`--far-spacing 1`, `--extend exact`) are kept for small domains.

#include "detail.h"

#include <adf/core/error.h>

#include <openvdb/tools/FastSweeping.h>
#include <openvdb/tree/LeafManager.h>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/parallel_reduce.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <limits>
#include <optional>
#include <sstream>
#include <vector>

namespace adf::vdb {

namespace {

// Automatic far-field spacing: at most this many far-field nodes along the cube's edge.
constexpr double kFarNodesPerEdge = 128.0;
// Voxels between the nodes of the mid lattice, used where the far lattice is coarser.
constexpr int kMidSpacing = 4;

/// Mid lattice half width, in its nodes, for far spacing @p s: every far cell that the surface
/// crosses lies within s * sqrt(3) voxels of it, and is covered.
int midHalfWidth(int s) {
    return int(std::ceil(double(s) * std::sqrt(3.0) / kMidSpacing)) + 1;
}

/// The mid lattice (source_field.h, rule 2): exact distances to the surface (the mesh the band
/// was made from, else the band's zero iso-surface) every kMidSpacing voxels from @p origin,
/// within midHalfWidth(s) nodes of it; each value takes the band's sign at its voxel, so that the
/// three levels agree on inside and outside.
MidLattice midLattice(const openvdb::FloatGrid& band, const TriangleMesh* mesh,
                      const openvdb::Coord& origin, int s) {
    MidLattice mid;
    mid.origin = origin;
    mid.spacing = kMidSpacing;
    auto xform = openvdb::math::Transform::createLinearTransform(band.voxelSize()[0] * kMidSpacing);
    xform->postTranslate(band.indexToWorld(origin));
    mid.grid = detail::surfaceDistanceBand(band, mesh, *xform, float(midHalfWidth(s)));
    openvdb::tree::LeafManager<openvdb::FloatTree> leaves(mid.grid->tree());
    tbb::parallel_for(leaves.leafRange(), [&](const auto& range) {
        auto acc = band.getConstAccessor();
        for (auto leaf = range.begin(); leaf; ++leaf)
            for (auto it = leaf->beginValueOn(); it; ++it) {
                const openvdb::Coord c = it.getCoord();
                const openvdb::Coord v(origin.x() + c.x() * kMidSpacing,
                                       origin.y() + c.y() * kMidSpacing,
                                       origin.z() + c.z() * kMidSpacing);
                const float d = std::abs(*it); // world units, like the band's
                it.setValue(acc.getValue(v) < 0.f ? -d : d);
            }
    });
    return mid;
}

/// Sparse fast sweeping over the whole box: the band's active values are kept as the boundary
/// condition (FastSweeping's MaskKernel only sweeps voxels that held +-background).
openvdb::FloatGrid::Ptr extendFastSweeping(const openvdb::FloatGrid& band,
                                           const openvdb::CoordBBox& box, int sweeps) {
    openvdb::MaskGrid mask;
    mask.setTransform(band.transform().copy());
    mask.tree().sparseFill(box, true, true);
    mask.tree().voxelizeActiveTiles(); // the sweeps run over leaf voxels only
    return openvdb::tools::maskSdf(band, mask, /*ignoreActiveTiles=*/false, std::max(1, sweeps));
}

/// Far field of the two-level extension: signed distances at the nodes origin + s * c (c in
/// @p farBox) to the surface points the band knows. Each band voxel within a voxel and a half of
/// the surface gives the surface point p - d * grad d / |grad d| (central differences); the
/// closest of them is carried to every node by sweeping the lattice in its 8 diagonal directions
/// (Danielsson's vector distance transform), and the sign is the band's (signed flood fill).
/// Unlike an eikonal solver on a coarse lattice, its error does not grow with the spacing.
FarLattice closestPointField(const openvdb::FloatGrid& band, const openvdb::CoordBBox& farBox,
                             const openvdb::Coord& origin, int s) {
    using openvdb::Coord;
    using P = openvdb::Vec3f;
    const Coord dim = farBox.dim();
    const std::size_t nx = std::size_t(dim.x()), ny = std::size_t(dim.y()),
                      nz = std::size_t(dim.z());
    auto index = [&](std::size_t x, std::size_t y, std::size_t z) { return (z * ny + y) * nx + x; };
    // Index of node (x, y, z) if it lies in the far box, else none.
    auto indexIfInside = [&](std::ptrdiff_t x, std::ptrdiff_t y,
                             std::ptrdiff_t z) -> std::optional<std::size_t> {
        if (x < 0 || y < 0 || z < 0 || x >= std::ptrdiff_t(nx) || y >= std::ptrdiff_t(ny) ||
            z >= std::ptrdiff_t(nz))
            return std::nullopt;
        return index(std::size_t(x), std::size_t(y), std::size_t(z));
    };
    // Fine-index position of node (x, y, z) of the far box.
    auto nodePos = [&](std::size_t x, std::size_t y, std::size_t z) {
        return P(float(origin.x() + (farBox.min().x() + int(x)) * s),
                 float(origin.y() + (farBox.min().y() + int(y)) * s),
                 float(origin.z() + (farBox.min().z() + int(z)) * s));
    };
    const float unknown = std::numeric_limits<float>::max();
    std::vector<P> closest(nx * ny * nz, P(0.f));
    std::vector<float> dist2(nx * ny * nz, unknown);
    auto offer = [&](std::size_t i, const P& node, const P& cp) {
        const float d2 = (node - cp).lengthSqr();
        if (d2 < dist2[i]) dist2[i] = d2, closest[i] = cp;
    };

    // Seeds: surface points from the band, offered to the far node nearest each band voxel.
    const float vs = float(band.voxelSize()[0]);
    auto acc = band.getConstAccessor();
    for (auto it = band.tree().cbeginValueOn(); it; ++it) {
        const float d = *it / vs; // in voxels
        if (std::abs(d) > 1.5f) continue;
        const Coord ijk = it.getCoord();
        // Central differences; a neighbour beyond a thin band reads the +-background it was
        // clamped to, which still points the right way.
        P g(0.f);
        for (int a = 0; a < 3; ++a) {
            Coord lo = ijk, hi = ijk;
            lo[a] -= 1, hi[a] += 1;
            g[a] = (acc.getValue(hi) - acc.getValue(lo)) / (2.f * vs);
        }
        if (g.lengthSqr() < 1e-12f) continue;
        const P cp = ijk.asVec3s() - d * g.unitSafe();
        // Offered to the 4^3 nodes around the voxel, not only the nearest: a node within two
        // spacings of the surface then holds its closest seed, which the sweeps below (that
        // carry each node's own closest point, not its neighbours') would miss by up to
        // (s/2)^2 / (2 d) voxels at distance d.
        Coord c;
        for (int a = 0; a < 3; ++a)
            c[a] = int(detail::floorDiv(ijk[a] - origin[a], s)) - farBox.min()[a] - 1;
        for (int dz = 0; dz < 4; ++dz)
            for (int dy = 0; dy < 4; ++dy)
                for (int dx = 0; dx < 4; ++dx)
                    if (const auto i = indexIfInside(c.x() + dx, c.y() + dy, c.z() + dz))
                        offer(*i,
                              nodePos(std::size_t(c.x() + dx), std::size_t(c.y() + dy),
                                      std::size_t(c.z() + dz)),
                              cp);
    }

    // Eight diagonal sweeps, twice: each node takes the closest point of its 7 upwind neighbours.
    for (int pass = 0; pass < 2; ++pass)
        for (int dir = 0; dir < 8; ++dir) {
            const int sx = dir & 1 ? -1 : 1, sy = dir & 2 ? -1 : 1, sz = dir & 4 ? -1 : 1;
            for (std::size_t kz = 0; kz < nz; ++kz) {
                const std::size_t z = sz > 0 ? kz : nz - 1 - kz;
                for (std::size_t ky = 0; ky < ny; ++ky) {
                    const std::size_t y = sy > 0 ? ky : ny - 1 - ky;
                    for (std::size_t kx = 0; kx < nx; ++kx) {
                        const std::size_t x = sx > 0 ? kx : nx - 1 - kx;
                        const std::size_t i = index(x, y, z);
                        const P node = nodePos(x, y, z);
                        for (int n = 1; n < 8; ++n) {
                            const auto j = indexIfInside(std::ptrdiff_t(x) - (n & 1 ? sx : 0),
                                                         std::ptrdiff_t(y) - (n & 2 ? sy : 0),
                                                         std::ptrdiff_t(z) - (n & 4 ? sz : 0));
                            if (j && dist2[*j] != unknown) offer(i, node, closest[*j]);
                        }
                    }
                }
            }
        }

    // Polish: the closest of the points held within two nodes (Danielsson's 7-neighbour sweeps
    // leave errors of up to ~0.3 node spacings; a wider look-up removes most of them).
    std::vector<float> best(dist2);
    tbb::parallel_for(std::size_t(0), nz, [&](std::size_t z) {
        for (std::size_t y = 0; y < ny; ++y)
            for (std::size_t x = 0; x < nx; ++x) {
                const P node = nodePos(x, y, z);
                float b = dist2[index(x, y, z)];
                for (std::ptrdiff_t dz = -2; dz <= 2; ++dz)
                    for (std::ptrdiff_t dy = -2; dy <= 2; ++dy)
                        for (std::ptrdiff_t dx = -2; dx <= 2; ++dx) {
                            const auto j =
                                indexIfInside(std::ptrdiff_t(x) + dx, std::ptrdiff_t(y) + dy,
                                              std::ptrdiff_t(z) + dz);
                            if (j && dist2[*j] != unknown)
                                b = std::min(b, (node - closest[*j]).lengthSqr());
                        }
                best[index(x, y, z)] = b;
            }
    });
    dist2.swap(best);

    FarLattice far;
    far.origin =
        origin + openvdb::Coord(farBox.min().x() * s, farBox.min().y() * s, farBox.min().z() * s);
    far.spacing = s;
    far.dim = dim;
    far.values.resize(nx * ny * nz);
    for (std::size_t z = 0; z < nz; ++z)
        for (std::size_t y = 0; y < ny; ++y)
            for (std::size_t x = 0; x < nx; ++x) {
                const std::size_t i = index(x, y, z);
                if (dist2[i] == unknown)
                    throw InputError("importLevelSet: the band has no surface point to extend "
                                     "from (is it empty or thinner than 3 voxels?)");
                const P node = nodePos(x, y, z);
                const Coord f(int(node.x()), int(node.y()), int(node.z()));
                const float sign = acc.getValue(f) < 0.f ? -1.f : 1.f;
                far.values[i] = sign * vs * std::sqrt(dist2[i]);
            }
    return far;
}

/// Counts voxels of @p box that are inactive, non-finite or still "unknown" after extension.
std::uint64_t countUncoveredVoxels(const openvdb::FloatGrid& grid, const openvdb::CoordBBox& box,
                                   openvdb::Coord& first) {
    struct Result {
        std::uint64_t bad = 0;
        openvdb::Coord first;
    };
    const Result r = tbb::parallel_reduce(
        tbb::blocked_range<int>(box.min().z(), box.max().z() + 1), Result{},
        [&](const tbb::blocked_range<int>& zs, Result acc) {
            auto a = grid.getConstAccessor();
            float v = 0.f;
            for (int z = zs.begin(); z != zs.end(); ++z)
                for (int y = box.min().y(); y <= box.max().y(); ++y)
                    for (int x = box.min().x(); x <= box.max().x(); ++x) {
                        const openvdb::Coord ijk(x, y, z);
                        const bool on = a.probeValue(ijk, v);
                        if (!on || !std::isfinite(v) || std::abs(v) > 1e30f) {
                            if (acc.bad++ == 0) acc.first = ijk;
                        }
                    }
            return acc;
        },
        [](Result a, const Result& b) {
            if (a.bad == 0) a.first = b.first;
            a.bad += b.bad;
            return a;
        });
    first = r.first;
    return r.bad;
}

} // namespace

namespace detail {

std::uint64_t countUncovered(const Extension& e, const openvdb::CoordBBox& box,
                             openvdb::Coord& first) {
    if (e.far.empty()) return countUncoveredVoxels(*e.nearGrid, box, first);
    // Two-level: the near grid is the validated band, and every far node holds a distance
    // (closestPointField refuses otherwise), so only mid values can be bad; checking them costs
    // the mid lattice, not the box.
    std::uint64_t bad = 0;
    if (e.mid.grid)
        for (auto it = e.mid.grid->tree().cbeginValueOn(); it; ++it)
            if (!std::isfinite(*it) || std::abs(*it) > 1e30f)
                if (bad++ == 0)
                    first = openvdb::Coord(e.mid.origin.asVec3i() +
                                           it.getCoord().asVec3i() * e.mid.spacing);
    return bad;
}

/// ExtendOptions::farSpacing for a cube @p cubeVoxels on a side; @throw InputError on a bad
/// request.
int farSpacingFor(int requested, double cubeVoxels) {
    if (requested < 0 || requested > 64 || (requested & (requested - 1)) != 0)
        throw InputError("importLevelSet: the far-field spacing must be a power of two in [1, 64] "
                         "voxels (or 0 for automatic), not " +
                         std::to_string(requested));
    if (requested > 0) return requested;
    int s = 2;
    while (cubeVoxels / s > kFarNodesPerEdge) s *= 2;
    return s;
}

double extensionPeakBytes(const openvdb::FloatGrid& band, ExtendMethod method, int s,
                          const openvdb::CoordBBox& box) {
    // Bytes a voxel of a float tree costs with its masks and node headers, and the copies a
    // sweep or meshToVolume holds at once (the output, its mask and index grids).
    constexpr double kTreeBytesPerVoxel = 4.5;
    constexpr double kWorkingCopies = 3.0;
    if (method == ExtendMethod::None) return 0.0;
    if (method == ExtendMethod::FastSweeping && s > 1) {
        // The band is shared, not copied. The surface's area in voxels is about the band's
        // active voxels over its thickness; the mid lattice spans 2 * midHalfWidth nodes across
        // it, every kMidSpacing voxels; the iso-surface mesh of a VDB band holds about 2
        // triangles (36 bytes with its points) per voxel of area.
        const double halfWidth = std::max(1.0, double(band.background()) / band.voxelSize()[0]);
        const double area = double(band.activeVoxelCount()) / (2.0 * halfWidth);
        const double midNodes = s > kMidSpacing ? area / double(kMidSpacing * kMidSpacing) * 2.0 *
                                                      double(midHalfWidth(s))
                                                : 0.0;
        const double mesh = s > kMidSpacing ? area * 72.0 : 0.0;
        const openvdb::Coord d = box.dim();
        const double farNodes =
            double(d.x() / s + 2) * double(d.y() / s + 2) * double(d.z() / s + 2);
        // closestPointField: a closest point, a squared distance and its copy per far node.
        return midNodes * kTreeBytesPerVoxel * kWorkingCopies + mesh + farNodes * 24.0;
    }
    return double(box.volume()) * kTreeBytesPerVoxel * kWorkingCopies;
}

Extension extendBand(const openvdb::FloatGrid::Ptr& bandPtr, const ExtendOptions& options, int s,
                     const openvdb::CoordBBox& box, const openvdb::Coord& origin,
                     const TriangleMesh* mesh) {
    const openvdb::FloatGrid& band = *bandPtr;
    Extension out;
    switch (options.method) {
    case ExtendMethod::FastSweeping:
        if (s > 1) {
            out.nearGrid = bandPtr; // the band itself, shared, never copied
            const openvdb::CoordBBox farBox(
                openvdb::Coord(int(floorDiv(box.min().x() - origin.x(), s)),
                               int(floorDiv(box.min().y() - origin.y(), s)),
                               int(floorDiv(box.min().z() - origin.z(), s))),
                openvdb::Coord(int(-floorDiv(origin.x() - box.max().x(), s)),
                               int(-floorDiv(origin.y() - box.max().y(), s)),
                               int(-floorDiv(origin.z() - box.max().z(), s))));
            out.far = closestPointField(band, farBox, origin, s);
            if (s > kMidSpacing) out.mid = midLattice(band, mesh, origin, s);
        } else {
            out.nearGrid = extendFastSweeping(band, box, options.sweeps);
        }
        break;
    case ExtendMethod::Exact:
        out.nearGrid = extendExact(band, mesh, box);
        break;
    case ExtendMethod::None:
        out.nearGrid = bandPtr; // the band itself: refused below unless it covers the box
        break;
    }
    return out;
}

} // namespace detail

const char* extendMethodName(ExtendMethod method) {
    switch (method) {
    case ExtendMethod::FastSweeping:
        return "fast-sweeping";
    case ExtendMethod::Exact:
        return "exact";
    case ExtendMethod::None:
        return "none";
    }
    return "?";
}

ExtendMethod parseExtendMethod(const std::string& name) {
    for (ExtendMethod m : {ExtendMethod::FastSweeping, ExtendMethod::Exact, ExtendMethod::None})
        if (name == extendMethodName(m)) return m;
    throw InputError("unknown extension method '" + name +
                     "'; expected fast-sweeping, exact or none");
}

std::string extensionRecord(ExtendMethod method, int farSpacing) {
    std::string r = extendMethodName(method);
    if (method == ExtendMethod::FastSweeping) r += ":" + std::to_string(farSpacing);
    return r;
}

void parseExtensionRecord(const std::string& record, ExtendOptions& options) {
    const std::size_t colon = record.find(':');
    options.method = parseExtendMethod(record.substr(0, colon));
    if (options.method != ExtendMethod::FastSweeping) {
        if (colon != std::string::npos)
            throw InputError("unknown extension record '" + record + "'");
        return;
    }
    if (colon == std::string::npos) {
        options.farSpacing = 1;
        return;
    }
    const std::string digits = record.substr(colon + 1);
    if (digits.empty() || digits.size() > 2 ||
        digits.find_first_not_of("0123456789") != std::string::npos)
        throw InputError("unknown extension record '" + record +
                         "'; expected fast-sweeping:<spacing>");
    options.farSpacing = std::stoi(digits);
    (void)detail::farSpacingFor(options.farSpacing, 1.0); // validates it
}

} // namespace adf::vdb
