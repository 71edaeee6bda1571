// VDB level sets as the core's DistanceField: validation, band extension, import from files.
//
// A narrow-band level set (OpenVDB) holds true signed distances only within its band; the
// top-down builder of Frisken et al. 2000 / Bastos & Celes 2008 (section 2) samples the whole
// domain cube, so the band is first extended over that cube (OpenVDB's sparse fast sweeping,
// Zhao 2005 / Museth's FastSweeping.h, or exact distances, see mesh_to_volume.cpp). The extended
// grid, read with trilinear interpolation between voxel centres, is the field the ADF is built
// from: it is piecewise trilinear on the voxel lattice, so the builder's bound is exact for it.

#include "detail.h"

#include <adf/build/builder.h>
#include <adf/core/error.h>
#include <adf/openvdb/vdb.h>

#include <openvdb/io/File.h>
#include <openvdb/tools/Count.h>
#include <openvdb/tools/FastSweeping.h>
#include <openvdb/tools/Interpolation.h>
#include <openvdb/tools/SignedFloodFill.h>
#include <openvdb/tree/LeafManager.h>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/parallel_reduce.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <limits>
#include <mutex>
#include <optional>
#include <sstream>

namespace adf::vdb {

namespace {

using Clock = std::chrono::steady_clock;

double secondsSince(Clock::time_point t0) {
    return std::chrono::duration<double>(Clock::now() - t0).count();
}

constexpr double kMinVoxel = 1e-5;
constexpr double kMaxVoxel = 1e5;
// Largest extended grid we agree to allocate: 1040^3 floats (4.5 GB), room for a 1024^3 cube.
constexpr int kMaxExtendedSide = 1040;
constexpr double kMaxExtendedVoxels =
    double(kMaxExtendedSide) * kMaxExtendedSide * kMaxExtendedSide;
// Automatic far-field spacing: at most this many far-field nodes along the cube's edge.
constexpr double kFarNodesPerEdge = 128.0;

std::string inQuotes(const std::string& s) {
    return "'" + s + "'";
}

std::string gridLabel(const std::string& name, const std::string& where) {
    return "grid " + inQuotes(name) + " in " + (where.empty() ? std::string("memory") : where);
}

/// Reads the extended grid by trilinear interpolation between voxel centres (BoxSampler), which
/// is what the Lattice promises.
class VdbSampler final : public FieldSampler {
public:
    VdbSampler(const openvdb::FloatGrid& grid, const Lattice& lattice)
        : mAcc(grid.getConstAccessor()), mLattice(lattice) {}
    double distance(const Vec3& p) override {
        const Vec3 u = (p - mLattice.origin) / mLattice.spacing;
        return double(openvdb::tools::BoxSampler::sample(mAcc, openvdb::Vec3R(u.x, u.y, u.z)));
    }
    double node(std::int64_t i, std::int64_t j, std::int64_t k) override {
        return double(mAcc.getValue(openvdb::Coord(int(i), int(j), int(k))));
    }

private:
    openvdb::FloatGrid::ConstAccessor mAcc;
    Lattice mLattice;
};

class VdbField final : public DistanceField {
public:
    VdbField(openvdb::FloatGrid::ConstPtr grid, Box bounds, Box valid, Lattice lattice,
             std::string description)
        : mGrid(std::move(grid)), mBounds(bounds), mValid(valid), mLattice(lattice),
          mDescription(std::move(description)) {}
    Box bounds() const override { return mBounds; }
    std::unique_ptr<FieldSampler> sampler() const override {
        return std::make_unique<VdbSampler>(*mGrid, mLattice);
    }
    std::optional<Lattice> lattice() const override { return mLattice; }
    Box validBox() const override { return mValid; }
    std::string describe() const override { return mDescription; }
    const openvdb::FloatGrid::ConstPtr& grid() const { return mGrid; }

private:
    openvdb::FloatGrid::ConstPtr mGrid;
    Box mBounds, mValid;
    Lattice mLattice;
    std::string mDescription;
};

/// Bounds and lattice only: what chooseFrame needs, before the field exists.
class FrameProbe final : public DistanceField {
public:
    FrameProbe(Box bounds, Lattice lattice) : mBounds(bounds), mLattice(lattice) {}
    Box bounds() const override { return mBounds; }
    std::unique_ptr<FieldSampler> sampler() const override {
        throw std::logic_error("FrameProbe has no sampler");
    }
    std::optional<Lattice> lattice() const override { return mLattice; }
    std::string describe() const override { return "frame probe"; }

private:
    Box mBounds;
    Lattice mLattice;
};

/// Voxel size of a transform that is linear, uniform, unrotated and unmirrored; throws otherwise.
double checkTransform(const openvdb::math::Transform& xform, const std::string& label) {
    if (!xform.isLinear())
        throw InputError("importLevelSet: " + label + " has a non-linear (" + xform.mapType() +
                         ") transform; expected a linear transform with uniform voxels");
    if (!xform.hasUniformScale()) {
        const openvdb::Vec3d v = xform.voxelSize();
        std::ostringstream s;
        s << "importLevelSet: " << label << " has non-uniform voxels (" << v[0] << " x " << v[1]
          << " x " << v[2] << "); expected cubic voxels";
        throw InputError(s.str());
    }
    const openvdb::Mat4d m = xform.baseMap()->getAffineMap()->getMat4();
    const double vs = xform.voxelSize()[0];
    for (int r = 0; r < 3; ++r)
        for (int c = 0; c < 3; ++c) {
            const double want = r == c ? vs : 0.0;
            if (std::abs(m(r, c) - want) > 1e-9 * std::abs(vs))
                throw InputError("importLevelSet: " + label +
                                 " has a rotated or mirrored transform; expected voxels aligned "
                                 "with the world axes");
        }
    if (!(vs >= kMinVoxel && vs <= kMaxVoxel)) {
        std::ostringstream s;
        s << "importLevelSet: " << label << " has voxel size " << vs
          << "; expected one in [1e-5, 1e5] world units";
        throw InputError(s.str());
    }
    return vs;
}

/// The checks every level set passes before it is used (the grid is float by now).
void validateLevelSet(const openvdb::FloatGrid& grid, const std::string& label) {
    if (grid.getGridClass() != openvdb::GRID_LEVEL_SET) {
        const std::string cls =
            grid.getGridClass() == openvdb::GRID_FOG_VOLUME
                ? std::string("a fog volume")
                : "of class '" + openvdb::GridBase::gridClassToString(grid.getGridClass()) + "'";
        throw InputError("importLevelSet: " + label + " is " + cls + "; expected a level set");
    }
    checkTransform(grid.transform(), label);
    if (grid.tree().activeVoxelCount() == 0)
        throw InputError("importLevelSet: " + label + " is empty (no active voxels)");
    const float bg = grid.background();
    if (!std::isfinite(bg) || !(bg > 0.f)) {
        std::ostringstream s;
        s << "importLevelSet: " << label << " has background " << bg
          << "; expected a positive finite half width";
        throw InputError(s.str());
    }
    for (auto it = grid.tree().cbeginValueAll(); it; ++it) {
        if (!std::isfinite(*it)) {
            std::ostringstream s;
            s << "importLevelSet: " << label << " holds a non-finite value (" << *it
              << ") at voxel " << it.getCoord();
            throw InputError(s.str());
        }
    }
}

/// Converts a grid of any type to a validated float level set, or says why it cannot.
openvdb::FloatGrid::Ptr asFloatLevelSet(const openvdb::GridBase::ConstPtr& base,
                                        const std::string& where) {
    if (!base) throw InputError("importLevelSet: null grid");
    const std::string label = gridLabel(base->getName(), where);
    openvdb::FloatGrid::Ptr grid;
    if (auto f = openvdb::GridBase::constGrid<openvdb::FloatGrid>(base)) {
        grid = f->deepCopy();
    } else if (auto d = openvdb::GridBase::constGrid<openvdb::DoubleGrid>(base)) {
        const double bg = d->background();
        if (!std::isfinite(bg) || std::abs(bg) > double(std::numeric_limits<float>::max()))
            throw InputError("importLevelSet: " + label + " has a background beyond float range");
        // Tree's converting copy: every value and tile becomes float (out-of-range values become
        // infinite and are rejected by validateLevelSet below).
        auto tree = std::make_shared<openvdb::FloatTree>(d->tree());
        grid = openvdb::FloatGrid::create(tree);
        grid->setTransform(d->transform().copy());
        grid->setName(d->getName());
        grid->setGridClass(d->getGridClass());
    } else {
        throw InputError("importLevelSet: " + label + " holds " + base->valueType() +
                         " values; expected a float or double level set");
    }
    validateLevelSet(*grid, label);
    return grid;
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

/// Counts voxels of @p box that are inactive, non-finite or still "unknown" after extension.
std::uint64_t countUncovered(const openvdb::FloatGrid& grid, const openvdb::CoordBBox& box,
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

int floorDiv(int a, int b) {
    return a >= 0 ? a / b : -((-a + b - 1) / b);
}

/// Far field of the two-level extension: signed distances at the nodes origin + s * c (c in
/// @p farBox) to the surface points the band knows. Each band voxel within a voxel and a half of
/// the surface gives the surface point p - d * grad d / |grad d| (central differences); the
/// closest of them is carried to every node by sweeping the lattice in its 8 diagonal directions
/// (Danielsson's vector distance transform), and the sign is the band's (signed flood fill).
/// Unlike an eikonal solver on a coarse lattice, its error does not grow with the spacing.
openvdb::FloatGrid::Ptr closestPointField(const openvdb::FloatGrid& band,
                                          const openvdb::CoordBBox& farBox,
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
        Coord c;
        for (int a = 0; a < 3; ++a)
            c[a] = int(std::lround(float(ijk[a] - origin[a]) / float(s))) - farBox.min()[a];
        if (c.x() < 0 || c.y() < 0 || c.z() < 0 || c.x() >= dim.x() || c.y() >= dim.y() ||
            c.z() >= dim.z())
            continue;
        const std::size_t x = std::size_t(c.x()), y = std::size_t(c.y()), z = std::size_t(c.z());
        offer(index(x, y, z), nodePos(x, y, z), cp);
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

    auto far = openvdb::FloatGrid::create(band.background());
    auto xform = openvdb::math::Transform::createLinearTransform(double(vs) * s);
    xform->postTranslate(band.indexToWorld(origin));
    far->setTransform(xform);
    auto farAcc = far->getAccessor();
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
                const Coord c = farBox.min() + Coord(int(x), int(y), int(z));
                farAcc.setValueOn(c, sign * vs * std::sqrt(dist2[i]));
            }
    return far;
}

/// Two-level fast sweeping (ExtendOptions::farSpacing = @p s > 1). Near field: the band widened by
/// @p s voxels at full resolution (tools::dilateSdf, the eikonal solver). Far field: distances at
/// the lattice origin + s * c to the band's surface points (closestPointField). Every other voxel
/// of @p box gets the far field's trilinear interpolation, so the result holds a distance at every
/// voxel of the box, the band's own values unchanged.
openvdb::FloatGrid::Ptr extendTwoLevel(const openvdb::FloatGrid& band,
                                       const openvdb::CoordBBox& box, const openvdb::Coord& origin,
                                       int s, int sweeps) {
    using openvdb::Coord;
    const int iterations = std::max(1, sweeps);
    const openvdb::FloatGrid::Ptr nearField =
        openvdb::tools::dilateSdf(band, s, openvdb::tools::NN_FACE_EDGE_VERTEX, iterations);

    const openvdb::CoordBBox farBox(
        Coord(floorDiv(box.min().x() - origin.x(), s), floorDiv(box.min().y() - origin.y(), s),
              floorDiv(box.min().z() - origin.z(), s)),
        Coord(-floorDiv(origin.x() - box.max().x(), s), -floorDiv(origin.y() - box.max().y(), s),
              -floorDiv(origin.z() - box.max().z(), s)));
    const openvdb::FloatGrid::Ptr farField = closestPointField(band, farBox, origin, s);

    openvdb::FloatGrid::Ptr out = nearField->deepCopy();
    openvdb::MaskGrid boxMask;
    boxMask.tree().sparseFill(box, true, true);
    out->tree().topologyUnion(boxMask.tree());
    out->tree().voxelizeActiveTiles();
    openvdb::tree::LeafManager<openvdb::FloatTree> leaves(out->tree());
    // Trilinear interpolation of the far field, a leaf at a time: the few far nodes a leaf spans
    // are fetched once, and each axis's node and weight are the same along a leaf's rows.
    constexpr int kDim = int(openvdb::FloatTree::LeafNodeType::DIM);
    tbb::parallel_for(leaves.leafRange(), [&](const auto& range) {
        auto nearAcc = nearField->getConstAccessor();
        auto farAcc = farField->getConstAccessor();
        int node[3][kDim];
        float weight[3][kDim];
        std::vector<float> block;
        for (auto leaf = range.begin(); leaf; ++leaf) {
            const Coord o = leaf->origin();
            const auto* nearLeaf = nearAcc.probeConstLeaf(o);
            if (!nearLeaf && nearAcc.isValueOn(o)) continue; // an active near tile
            int n[3];
            for (int a = 0; a < 3; ++a) {
                for (int i = 0; i < kDim; ++i) {
                    const int rel = o[a] + i - origin[a];
                    const int c = floorDiv(rel, s);
                    node[a][i] = c - floorDiv(o[a] - origin[a], s);
                    weight[a][i] = float(rel - c * s) / float(s);
                }
                n[a] = node[a][kDim - 1] + 2;
            }
            const Coord first(floorDiv(o.x() - origin.x(), s), floorDiv(o.y() - origin.y(), s),
                              floorDiv(o.z() - origin.z(), s));
            block.resize(std::size_t(n[0] * n[1] * n[2]));
            for (int z = 0; z < n[2]; ++z)
                for (int y = 0; y < n[1]; ++y)
                    for (int x = 0; x < n[0]; ++x)
                        block[std::size_t((z * n[1] + y) * n[0] + x)] =
                            farAcc.getValue(first + Coord(x, y, z));
            auto at = [&](int x, int y, int z) {
                return block[std::size_t((z * n[1] + y) * n[0] + x)];
            };
            for (auto it = leaf->beginValueOn(); it; ++it) {
                if (nearLeaf && nearLeaf->isValueOn(it.pos())) continue;
                const Coord l = it.getCoord() - o;
                const int x = node[0][l.x()], y = node[1][l.y()], z = node[2][l.z()];
                const float wx = weight[0][l.x()], wy = weight[1][l.y()], wz = weight[2][l.z()];
                auto lerp = [](float p, float q, float t) { return p + (q - p) * t; };
                const float c00 = lerp(at(x, y, z), at(x + 1, y, z), wx);
                const float c10 = lerp(at(x, y + 1, z), at(x + 1, y + 1, z), wx);
                const float c01 = lerp(at(x, y, z + 1), at(x + 1, y, z + 1), wx);
                const float c11 = lerp(at(x, y + 1, z + 1), at(x + 1, y + 1, z + 1), wx);
                it.setValue(lerp(lerp(c00, c10, wy), lerp(c01, c11, wy), wz));
            }
        }
    });
    return out;
}

/// Walks the header, file metadata and grid descriptors of a VDB file (layout of OpenVDB's
/// Archive::readHeader, MetaMap::readMeta and GridDescriptor::read) checking every size against
/// the bytes present, so that a truncated or corrupt file is rejected before OpenVDB reads a
/// garbage length and allocates gigabytes for it. Throws FormatError; returns quietly for layouts
/// it does not know (OpenVDB then has the last word).
void preflightVdb(const std::string& path, const std::string& where) {
    std::ifstream in(path, std::ios::binary);
    std::vector<char> b((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    const std::uint64_t size = b.size();
    std::uint64_t o = 0;
    auto fail = [&](const std::string& what) {
        throw FormatError("importLevelSet: " + where + " is not a VDB file or is truncated (" +
                          what + " at byte " + std::to_string(o) + " of " + std::to_string(size) +
                          ")");
    };
    auto need = [&](std::uint64_t n, const char* what) {
        if (n > size || o > size - n) fail(std::string("truncated ") + what);
    };
    auto u32 = [&](const char* what) {
        need(4, what);
        std::uint32_t v;
        std::memcpy(&v, b.data() + o, 4);
        o += 4;
        return v;
    };
    auto i64 = [&](const char* what) {
        need(8, what);
        std::int64_t v;
        std::memcpy(&v, b.data() + o, 8);
        o += 8;
        return v;
    };
    auto skipString = [&](const char* what) {
        const std::uint32_t n = u32(what);
        need(n, what);
        o += n;
    };
    if (i64("magic") != 0x56444220) fail("no VDB magic number");
    const std::uint32_t version = u32("file version");
    if (version < 222 || version > 1000) return; // older layouts: leave them to OpenVDB
    u32("library version");
    u32("library version");
    need(1, "header");
    const bool hasOffsets = b[o] != 0;
    o += 1;
    need(36, "uuid");
    o += 36;
    const std::uint32_t metas = u32("metadata count");
    if (metas > size) fail("bad metadata count");
    for (std::uint32_t i = 0; i < metas; ++i) {
        skipString("metadata name");
        skipString("metadata type");
        skipString("metadata value");
    }
    if (!hasOffsets) return;
    const std::uint32_t grids = u32("grid count");
    if (grids == 0) fail("no grids");
    if (grids > size) fail("bad grid count");
    for (std::uint32_t g = 0; g < grids; ++g) {
        skipString("grid name");
        skipString("grid type");
        skipString("grid instance parent");
        const std::int64_t gridPos = i64("grid offsets"), blockPos = i64("grid offsets"),
                           endPos = i64("grid offsets");
        if (!(gridPos >= std::int64_t(o) && gridPos <= blockPos && blockPos <= endPos))
            fail("inconsistent offsets of grid " + std::to_string(g));
        if (std::uint64_t(endPos) > size)
            fail("grid " + std::to_string(g) + " ends at byte " + std::to_string(endPos) +
                 ", beyond the end of the file; truncated");
        o = std::uint64_t(endPos);
    }
}

} // namespace

namespace detail {

std::string baseName(const std::string& path) {
    return std::filesystem::path(path).filename().string();
}

ImportedField makeField(openvdb::FloatGrid::Ptr band, const ExtendOptions& extend,
                        const std::string& where, const TriangleMesh* mesh) {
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

    // Make interior tiles negative whatever the writer did, so new voxels get the right sign.
    openvdb::tools::signedFloodFill(band->tree());

    // Bounds: the band's active voxels, the margin, and room for an offset surface outside it.
    const openvdb::CoordBBox active = band->evalActiveVoxelBoundingBox();
    const double grow = extend.marginVoxels * vs + std::max(0.0, extend.isovalue);
    Box bounds;
    bounds.min = lattice.origin + Vec3(active.min().x(), active.min().y(), active.min().z()) * vs -
                 Vec3(grow);
    bounds.max = lattice.origin + Vec3(active.max().x(), active.max().y(), active.max().z()) * vs +
                 Vec3(grow);

    ImportedField out;
    out.source.gridName = band->getName();
    out.source.voxelSize = vs;
    const openvdb::Mat4d m = xform.baseMap()->getAffineMap()->getMat4();
    for (int r = 0; r < 4; ++r)
        for (int c = 0; c < 4; ++c) out.source.indexToWorld[std::size_t(r * 4 + c)] = m(r, c);
    out.method = extend.method;
    out.bandVoxels = band->tree().activeVoxelCount();
    out.bandHalfWidth = halfWidth;

    int depth = int(ADF_MAX_LEVEL);
    out.frame = chooseFrame(FrameProbe(bounds, lattice), depth);
    const openvdb::CoordBBox box = indexBox(out.frame.box(), lattice);
    const double boxVoxels = double(box.volume());
    if (boxVoxels > kMaxExtendedVoxels) {
        std::ostringstream s;
        s << "importLevelSet: the domain cube of " << label << " spans " << box.dim()
          << " voxels, too many to extend (at most " << kMaxExtendedSide << "^3, "
          << kMaxExtendedVoxels * 4.0 / double(1 << 30) << " GiB of floats); use a coarser grid";
        throw InputError(s.str());
    }
    const int farSpacing = extend.method == ExtendMethod::FastSweeping
                               ? farSpacingFor(extend.farSpacing, out.frame.size / vs)
                               : 1;
    out.farSpacing = farSpacing;

    const auto t0 = Clock::now();
    openvdb::FloatGrid::Ptr extended;
    switch (extend.method) {
    case ExtendMethod::FastSweeping:
        if (farSpacing == 1) {
            extended = extendFastSweeping(*band, box, extend.sweeps);
        } else {
            const Vec3 at = (out.frame.origin - lattice.origin) / vs;
            const openvdb::Coord origin(int(std::lround(at.x)), int(std::lround(at.y)),
                                        int(std::lround(at.z)));
            extended = extendTwoLevel(*band, box, origin, farSpacing, extend.sweeps);
        }
        break;
    case ExtendMethod::Exact:
        extended = extendExact(*band, mesh, box);
        break;
    case ExtendMethod::None:
        extended = band;
        break;
    }
    openvdb::Coord first;
    const std::uint64_t bad = countUncovered(*extended, box, first);
    if (bad) {
        std::ostringstream s;
        if (extend.method == ExtendMethod::None) {
            s << "importLevelSet: " << label << " holds true distances only within its band ("
              << halfWidth << " world units), but the ADF domain has " << bad
              << " voxels beyond it, for example " << first
              << "; refusing to build from clamped values (extend with fast sweeping or exact "
                 "distances)";
        } else {
            s << "importLevelSet: the " << extendMethodName(extend.method) << " extension of "
              << label << " left " << bad
              << " voxels of the domain without a distance, for example " << first;
        }
        throw InputError(s.str());
    }
    out.extendSeconds = extend.method == ExtendMethod::None ? 0.0 : secondsSince(t0);
    out.extendedVoxels = extended->tree().activeVoxelCount();
    extended->setName(band->getName());
    extended->setGridClass(openvdb::GRID_LEVEL_SET);

    // The isovalue must name a surface that exists inside the domain.
    if (extend.isovalue != 0.0) {
        const auto range = openvdb::tools::minMax(extended->tree());
        const float lo = range.min(), hi = range.max();
        if (extend.isovalue <= double(lo) || extend.isovalue >= double(hi)) {
            std::ostringstream s;
            s << "importLevelSet: isovalue " << extend.isovalue << " of " << label
              << " names no surface: the extended distances span [" << lo << ", " << hi << "]";
            throw InputError(s.str());
        }
    }

    const openvdb::Vec3d lo = xform.indexToWorld(box.min().asVec3d());
    const openvdb::Vec3d hi = xform.indexToWorld(box.max().asVec3d());
    const Box valid{Vec3(lo[0], lo[1], lo[2]), Vec3(hi[0], hi[1], hi[2])};
    std::ostringstream d;
    d << "level set '" << band->getName() << "'"
      << (where.empty() ? std::string() : " from " + where) << ", voxel " << vs << ", band +-"
      << halfWidth << ", extended by " << extendMethodName(extend.method);
    if (farSpacing > 1) d << " (far field every " << farSpacing << " voxels)";
    out.source.description = d.str();
    out.source.extension = extensionRecord(extend.method, farSpacing);
    out.field = std::make_unique<VdbField>(extended, bounds, valid, lattice, d.str());
    return out;
}

} // namespace detail

void initializeOpenVdb() {
    static std::once_flag once;
    std::call_once(once, [] { openvdb::initialize(); });
}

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
    (void)farSpacingFor(options.farSpacing, 1.0); // validates it
}

ImportedField levelSetField(openvdb::FloatGrid::ConstPtr grid, const ExtendOptions& extend,
                            const std::string& where) {
    initializeOpenVdb();
    return detail::makeField(asFloatLevelSet(grid, where), extend, where, nullptr);
}

ImportedField anyGridField(openvdb::GridBase::ConstPtr grid, const ExtendOptions& extend,
                           const std::string& where) {
    initializeOpenVdb();
    return detail::makeField(asFloatLevelSet(grid, where), extend, where, nullptr);
}

openvdb::FloatGrid::ConstPtr extendedGrid(const DistanceField& field) {
    if (auto* f = dynamic_cast<const VdbField*>(&field)) return f->grid();
    return nullptr;
}

ImportedField importLevelSet(const std::string& path, const std::string& gridName,
                             const ExtendOptions& extend) {
    initializeOpenVdb();
    const auto t0 = Clock::now();
    const std::string where = detail::baseName(path);
    std::error_code ec;
    if (!std::filesystem::is_regular_file(path, ec))
        throw IoError("importLevelSet: cannot open '" + path + "': " +
                      (std::filesystem::exists(path, ec) ? "not a regular file" : "no such file"));
    preflightVdb(path, where);
    openvdb::GridBase::Ptr base;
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
        auto join = [](const std::vector<std::string>& v) {
            std::string s;
            for (const auto& x : v) s += (s.empty() ? "" : ", ") + x;
            return s.empty() ? std::string("none") : s;
        };
        if (metas->empty())
            throw FormatError("importLevelSet: " + where +
                              " holds no grids (an empty or truncated VDB file)");
        if (chosen.empty()) {
            if (levelSets.empty())
                throw InputError("importLevelSet: " + where +
                                 " holds no level set (grids: " + join(all) + ")");
            if (levelSets.size() > 1)
                throw InputError("importLevelSet: " + where + " holds " +
                                 std::to_string(levelSets.size()) + " level sets (" +
                                 join(levelSets) + "); name the one to read (--grid)");
            chosen = levelSets.front().substr(1, levelSets.front().size() - 2);
        } else if (!file.hasGrid(chosen)) {
            throw InputError("importLevelSet: " + where + " has no grid " + inQuotes(chosen) +
                             " (level sets present: " + join(levelSets) + ")");
        }
        base = file.readGrid(chosen);
        file.close();
    } catch (const openvdb::Exception& e) {
        throw FormatError("importLevelSet: " + where + " is not a VDB file or is truncated (" +
                          e.what() + ")");
    } catch (const std::ios_base::failure& e) {
        throw FormatError("importLevelSet: " + where + " is truncated or unreadable (" + e.what() +
                          ")");
    }
    if (!base)
        throw FormatError("importLevelSet: " + where + ": grid '" + chosen + "' is unreadable");
    openvdb::FloatGrid::Ptr grid = asFloatLevelSet(base, where);
    const double load = secondsSince(t0);
    ImportedField out = detail::makeField(grid, extend, where, nullptr);
    out.loadSeconds = load;
    out.source.file = std::filesystem::absolute(path, ec).string();
    return out;
}

} // namespace adf::vdb
