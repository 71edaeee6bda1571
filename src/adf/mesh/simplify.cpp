// Error-bounded quadric edge collapse on an ADF's iso-surface (Garland & Heckbert 1997, "Surface
// Simplification Using Quadric Error Metrics").
//
// Why it stays a closed, oriented 2-manifold. Collapsing the edge uv of a closed 2-manifold into
// one vertex keeps it one iff the links agree, Lk(u) ∩ Lk(v) = Lk(uv) (Dey, Edelsbrunner, Guha &
// Nekhayev 1999). Lk(uv) is the two vertices a, b opposite the edge. If u and v have no other
// common neighbour, the only simplex the links could still share is the edge ab, which needs the
// triangles uab and vab, so u and v of degree 3 and the component a tetrahedron: that is refused
// too. The two triangles of uv vanish; every other triangle of u or v keeps its vertex order with
// v renamed u, so each edge is still run opposite ways by its two triangles. No triangle is made
// degenerate (zero area) or turned by more than 60 degrees: a fold or a flipped normal would
// otherwise be an orientation the mesh's edges do not show. Nor may a triangle it changes cross
// a triangle it leaves (an edge of one, not through a vertex they share, through the inside of the
// other; a uniform grid of the triangles finds the candidates), so collapses introduce no
// self-intersection of that kind; coplanar overlaps are not looked for.
//
// What is certified. The ADF's reconstruction f differs from the field phi it was built from by at
// most its absolute bound b. A collapse is taken only if, on every triangle it makes, f is within
// tolerance - b of the isovalue at the sample points (the vertices, the centroid, and a barycentric
// lattice no coarser than the sample spacing), so |phi - isovalue| <= tolerance there. Between
// sample points nothing is proven: the reconstruction's slope is near 1, so the error there is
// larger by about the distance to the nearest sample point at most (the tests measure it).
// Order. Edges are taken cheapest first by the sum of their ends' quadrics (the squared distances
// to the planes of the input triangles around them, weighed by area) at the point that minimises
// it, so planes meeting at a crease pin a vertex to the crease and collapses along it come before
// collapses across it.

#include <adf/mesh/simplify.h>

#include "detail/leaf_query.h"
#include "detail/option_checks.h"

#include <adf/core/error.h>
#include <adf/mesh/triangle_grid.h>

#include <glm/geometric.hpp>
#include <tbb/combinable.h>
#include <tbb/enumerable_thread_specific.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <queue>
#include <string>

namespace adf {

namespace {

/// No triangle is turned by more than acos of this (60 degrees) in one collapse.
constexpr double kMinNormalCos = 0.5;
/// The self-intersection grid's cells, in sample spacings a side, at least.
constexpr double kGridCellSpacings = 4.0;
/// Newton steps that may move a collapse's vertex onto the iso-surface when it is too far off.
constexpr int kNewtonSteps = 3;

using Triangle = std::array<std::uint32_t, 3>;

/// Symmetric 4x4 quadric: x^T A x + 2 b.x + c.
struct Quadric {
    double a[6] = {}; ///< xx xy xz yy yz zz
    double b[3] = {};
    double c = 0.0;

    void addPlane(const Vec3& n, double d, double w) {
        a[0] += w * n.x * n.x, a[1] += w * n.x * n.y, a[2] += w * n.x * n.z;
        a[3] += w * n.y * n.y, a[4] += w * n.y * n.z, a[5] += w * n.z * n.z;
        for (int k = 0; k < 3; ++k) b[k] += w * d * n[k];
        c += w * d * d;
    }
    Quadric& operator+=(const Quadric& o) {
        for (int k = 0; k < 6; ++k) a[k] += o.a[k];
        for (int k = 0; k < 3; ++k) b[k] += o.b[k];
        c += o.c;
        return *this;
    }
    [[nodiscard]] double error(const Vec3& x) const {
        const double ax = a[0] * x.x + a[1] * x.y + a[2] * x.z;
        const double ay = a[1] * x.x + a[3] * x.y + a[4] * x.z;
        const double az = a[2] * x.x + a[4] * x.y + a[5] * x.z;
        return x.x * ax + x.y * ay + x.z * az + 2.0 * (b[0] * x.x + b[1] * x.y + b[2] * x.z) + c;
    }
    /// The minimiser, if A is well conditioned (Cramer's rule).
    [[nodiscard]] bool minimiser(Vec3& x) const {
        const double m00 = a[3] * a[5] - a[4] * a[4], m01 = a[2] * a[4] - a[1] * a[5],
                     m02 = a[1] * a[4] - a[2] * a[3];
        const double det = a[0] * m00 + a[1] * m01 + a[2] * m02;
        const double scale = a[0] + a[3] + a[5];
        if (!(std::abs(det) > 1e-6 * scale * scale * scale)) return false;
        const double m11 = a[0] * a[5] - a[2] * a[2], m12 = a[1] * a[2] - a[0] * a[4],
                     m22 = a[0] * a[3] - a[1] * a[1];
        x = -Vec3(m00 * b[0] + m01 * b[1] + m02 * b[2], m01 * b[0] + m11 * b[1] + m12 * b[2],
                  m02 * b[0] + m12 * b[1] + m22 * b[2]) /
            det;
        return std::isfinite(x.x + x.y + x.z);
    }
};

Vec3 faceNormal(const Vec3& a, const Vec3& b, const Vec3& c) {
    return glm::cross(b - a, c - a);
}

/// Calls @p at on triangle (a, b, c)'s sample points (its vertices, its centroid and the
/// barycentric lattice of n divisions, n the longest side over @p spacing rounded up) until it
/// returns false; false then.
template <class F>
bool forEachSample(const Vec3& a, const Vec3& b, const Vec3& c, double spacing, F&& at) {
    if (!at((a + b + c) / 3.0)) return false;
    const double longest = std::max({glm::length(b - a), glm::length(c - b), glm::length(a - c)});
    const int n = std::max(1, int(std::ceil(longest / spacing)));
    for (int i = 0; i <= n; ++i)
        for (int j = 0; i + j <= n; ++j)
            if (!at(a + (double(i) / n) * (b - a) + (double(j) / n) * (c - a))) return false;
    return true;
}

class Simplifier {
public:
    Simplifier(const TriangleMesh& mesh, const Adf& adf, const SimplifyOptions& options,
               double spacing)
        : mQuery(adf), mIso(options.isovalue), mLimit(options.tolerance - adf.bound.absolute),
          mSpacing(spacing), mTris(mesh.triangles), mFaceAlive(mesh.triangles.size(), 1),
          mVerts(mesh.points.size()), mAliveFaces(mesh.triangles.size()), mGrid(0.0),
          mSeen(mesh.triangles.size(), 0) {
        for (std::size_t v = 0; v < mesh.points.size(); ++v) mVerts[v].p = mesh.points[v];
        for (std::uint32_t f = 0; f < mTris.size(); ++f) {
            const Triangle& t = mTris[f];
            const Vec3 m = faceNormal(mVerts[t[0]].p, mVerts[t[1]].p, mVerts[t[2]].p);
            const double area2 = glm::length(m);
            for (const std::uint32_t v : t) {
                if (area2 > 0)
                    mVerts[v].q.addPlane(m / area2, -glm::dot(m, mVerts[t[0]].p) / area2,
                                         0.5 * area2);
                mVerts[v].faces.push_back(f);
            }
        }
    }

    std::uint64_t run() {
        for (std::uint32_t f = 0; f < mTris.size(); ++f)
            for (int k = 0; k < 3; ++k) {
                const std::uint32_t a = mTris[f][std::size_t(k)],
                                    b = mTris[f][std::size_t((k + 1) % 3)];
                if (a < b) push(a, b);
            }
        fitGrid();
        std::uint64_t collapses = 0;
        std::size_t fitted = mAliveFaces; // the faces when the grid was last fitted
        while (!mHeap.empty() && mAliveFaces > 4) {
            const Candidate c = mHeap.top();
            mHeap.pop();
            if (!mVerts[c.u].alive || !mVerts[c.v].alive || mVerts[c.u].stamp != c.stampU ||
                mVerts[c.v].stamp != c.stampV)
                continue;
            if (!tryCollapse(c.u, c.v, c.p)) continue;
            ++collapses;
            if (2 * mAliveFaces < fitted) fitGrid(), fitted = mAliveFaces;
        }
        return collapses;
    }

    [[nodiscard]] TriangleMesh result() const {
        TriangleMesh out;
        std::vector<std::uint32_t> index(mVerts.size(), ~std::uint32_t(0));
        for (std::uint32_t f = 0; f < mTris.size(); ++f) {
            if (!mFaceAlive[f]) continue;
            Triangle t;
            for (int k = 0; k < 3; ++k) {
                std::uint32_t& i = index[mTris[f][std::size_t(k)]];
                if (i == ~std::uint32_t(0)) {
                    i = std::uint32_t(out.points.size());
                    out.points.push_back(mVerts[mTris[f][std::size_t(k)]].p);
                }
                t[std::size_t(k)] = i;
            }
            out.triangles.push_back(t);
        }
        return out;
    }

private:
    struct Vertex {
        Vec3 p{0.0};
        Quadric q;
        std::vector<std::uint32_t> faces; ///< may hold dead faces, skipped
        std::uint32_t stamp = 0;          ///< bumped whenever it moves
        bool alive = true;
    };
    struct Candidate {
        double cost;
        std::uint32_t u, v, stampU, stampV;
        Vec3 p;
        bool operator<(const Candidate& o) const { return cost > o.cost; } // least on top
    };

    /// Queue edge uv at the point minimising its quadric (else the best of its ends and middle).
    void push(std::uint32_t u, std::uint32_t v) {
        Quadric q = mVerts[u].q;
        q += mVerts[v].q;
        const Vec3 pu = mVerts[u].p, pv = mVerts[v].p, mid = 0.5 * (pu + pv);
        Vec3 best = mid;
        double cost = q.error(mid);
        Vec3 x;
        // The minimiser, unless it lies farther from the edge's middle than the edge is long
        // (a nearly flat neighbourhood, where it is ill defined along the surface).
        if (q.minimiser(x) && glm::length(x - mid) <= glm::length(pv - pu)) {
            best = x, cost = q.error(x);
        } else {
            for (const Vec3& e : {pu, pv})
                if (const double ce = q.error(e); ce < cost) best = e, cost = ce;
        }
        mHeap.push({std::max(cost, 0.0), u, v, mVerts[u].stamp, mVerts[v].stamp, best});
    }

    void neighbours(std::uint32_t u, std::vector<std::uint32_t>& out) const {
        out.clear();
        for (const std::uint32_t f : mVerts[u].faces)
            if (mFaceAlive[f])
                for (const std::uint32_t w : mTris[f])
                    if (w != u) out.push_back(w);
        std::sort(out.begin(), out.end());
        out.erase(std::unique(out.begin(), out.end()), out.end());
    }

    [[nodiscard]] bool nearIso(const Vec3& p) {
        return std::abs(mQuery.distance(p) - mIso) <= mLimit;
    }

    /// Moves @p p by Newton steps toward the iso-surface until within the limit; false if not.
    bool pullOnto(Vec3& p) {
        double f = mQuery.distance(p) - mIso;
        for (int it = 0; it < kNewtonSteps && std::abs(f) > mLimit; ++it) {
            const Vec3 g = mQuery.gradient(p);
            const double g2 = glm::dot(g, g);
            if (!(g2 > 0)) return false;
            p -= f * g / g2;
            f = mQuery.distance(p) - mIso;
        }
        return std::abs(f) <= mLimit;
    }

    bool tryCollapse(std::uint32_t u, std::uint32_t v, Vec3 p) {
        neighbours(u, mNu);
        neighbours(v, mNv);
        if (mNu.size() == 3 && mNv.size() == 3) return false; // a tetrahedron
        std::size_t common = 0;
        for (std::size_t i = 0, j = 0; i < mNu.size() && j < mNv.size();) {
            if (mNu[i] == mNv[j])
                ++common, ++i, ++j;
            else if (mNu[i] < mNv[j])
                ++i;
            else
                ++j;
        }
        if (common != 2) return false;
        // Which triangles change: those of u or v without the edge, with the moved vertex.
        mChanged.clear();
        for (const std::uint32_t w : {u, v})
            for (const std::uint32_t f : mVerts[w].faces) {
                if (!mFaceAlive[f]) continue;
                const Triangle& t = mTris[f];
                const bool hasU = t[0] == u || t[1] == u || t[2] == u;
                const bool hasV = t[0] == v || t[1] == v || t[2] == v;
                if (!(hasU && hasV)) mChanged.push_back(f);
            }
        if (!pullOnto(p)) return false;
        const auto moved = [&](std::uint32_t f, std::array<Vec3, 3>& q) {
            for (int k = 0; k < 3; ++k) {
                const std::uint32_t w = mTris[f][std::size_t(k)];
                q[std::size_t(k)] = w == u || w == v ? p : mVerts[w].p;
            }
        };
        std::array<Vec3, 3> q;
        for (const std::uint32_t f : mChanged) {
            const Triangle& t = mTris[f];
            const Vec3 before = faceNormal(mVerts[t[0]].p, mVerts[t[1]].p, mVerts[t[2]].p);
            moved(f, q);
            const Vec3 after = faceNormal(q[0], q[1], q[2]);
            const double la = glm::length(after), lb = glm::length(before);
            const double longest = std::max(
                {glm::length(q[1] - q[0]), glm::length(q[2] - q[1]), glm::length(q[0] - q[2])});
            if (!(la > 1e-12 * longest * longest)) return false;
            if (glm::dot(after, before) < kMinNormalCos * la * lb) return false;
        }
        for (const std::uint32_t f : mChanged) { // the centroids first: the likeliest to fail
            moved(f, q);
            if (!nearIso((q[0] + q[1] + q[2]) / 3.0)) return false;
        }
        for (const std::uint32_t f : mChanged) {
            moved(f, q);
            if (!forEachSample(q[0], q[1], q[2], mSpacing,
                               [&](const Vec3& s) { return nearIso(s); }))
                return false;
        }
        if (crossesOtherTriangles(u, v, p)) return false;
        apply(u, v, p);
        return true;
    }

    [[nodiscard]] PlacedTriangle placed(std::uint32_t f) const {
        const Triangle& t = mTris[f];
        return {t, {mVerts[t[0]].p, mVerts[t[1]].p, mVerts[t[2]].p}};
    }

    void insertInGrid(std::uint32_t f) { mGrid.insert(f, placed(f).box()); }

    /// Refills the grid with cells of the mean edge length (at least kGridCellSpacings sample
    /// spacings) when that is more than 1.5 times off the cells': triangles grow as the mesh is
    /// simplified, and cells far smaller than they are hold each in many.
    void fitGrid() {
        double sum = 0.0;
        std::size_t edges = 0;
        for (std::uint32_t f = 0; f < mTris.size(); ++f) {
            if (!mFaceAlive[f]) continue;
            const PlacedTriangle t = placed(f);
            for (int k = 0; k < 3; ++k) sum += glm::length(t.p[k] - t.p[(k + 1) % 3]);
            edges += 3;
        }
        const double cell =
            std::max(kGridCellSpacings * mSpacing, sum / double(std::max<std::size_t>(edges, 1)));
        if (mGrid.cellSize() > 0 && mGrid.cellSize() < 1.5 * cell && cell < 1.5 * mGrid.cellSize())
            return;
        mGrid.reset(cell);
        for (std::uint32_t f = 0; f < mTris.size(); ++f)
            if (mFaceAlive[f]) insertInGrid(f);
    }

    /// Whether a triangle the collapse of uv into p changes would cross a triangle it leaves
    /// (freeEdgeCrosses).
    bool crossesOtherTriangles(std::uint32_t u, std::uint32_t v, const Vec3& p) {
        ++mMark;
        for (const std::uint32_t f : mChanged) mSeen[f] = mMark;
        for (const std::uint32_t w : {u, v}) // the two triangles of uv vanish
            for (const std::uint32_t f : mVerts[w].faces) mSeen[f] = mMark;
        for (const std::uint32_t f : mChanged) {
            PlacedTriangle x = placed(f);
            for (int k = 0; k < 3; ++k) {
                const std::uint32_t w = x.id[std::size_t(k)];
                if (w == v) x.id[std::size_t(k)] = u;
                if (w == u || w == v) x.p[std::size_t(k)] = p;
            }
            mGrid.near(x.box(), mNear);
            for (const std::uint32_t g : mNear)
                if (mSeen[g] != mMark && mFaceAlive[g] && freeEdgeCrosses(x, placed(g)))
                    return true;
        }
        return false;
    }

    void apply(std::uint32_t u, std::uint32_t v, const Vec3& p) {
        Vertex& vu = mVerts[u];
        Vertex& vv = mVerts[v];
        for (const std::uint32_t f : vv.faces) {
            if (!mFaceAlive[f]) continue;
            Triangle& t = mTris[f];
            if (t[0] == u || t[1] == u || t[2] == u) {
                mFaceAlive[f] = 0;
                mGrid.remove(f);
                --mAliveFaces;
                continue;
            }
            for (std::uint32_t& w : t)
                if (w == v) w = u;
            vu.faces.push_back(f);
        }
        vv.alive = false;
        vv.faces.clear();
        vu.faces.erase(std::remove_if(vu.faces.begin(), vu.faces.end(),
                                      [&](std::uint32_t f) { return !mFaceAlive[f]; }),
                       vu.faces.end());
        vu.p = p;
        vu.q += vv.q;
        ++vu.stamp;
        // The edges whose quadric changed are u's. Other queued edges near u keep their entries
        // (their cost is the same; the checks are made when they are taken); one refused
        // before is tried again once a collapse reaches one of its ends.
        neighbours(u, mNu);
        for (const std::uint32_t w : mNu) push(u, w);
        for (const std::uint32_t f : vu.faces) insertInGrid(f);
    }

    detail::LeafQuery mQuery;
    const double mIso, mLimit, mSpacing;
    std::vector<Triangle> mTris;
    std::vector<std::uint8_t> mFaceAlive;
    std::vector<Vertex> mVerts;
    std::size_t mAliveFaces;
    std::priority_queue<Candidate> mHeap;
    TriangleGrid mGrid;
    std::vector<std::uint32_t> mSeen; ///< per triangle: mMark while looked at
    std::uint32_t mMark = 0;
    std::vector<std::uint32_t> mNu, mNv, mChanged, mNear; ///< scratch
};

} // namespace

TriangleMesh simplifyOnAdf(const TriangleMesh& mesh, const Adf& adf, const SimplifyOptions& options,
                           SimplifyReport* report) {
    if (!std::isfinite(options.isovalue))
        throw InputError("simplifyOnAdf: the isovalue must be finite");
    detail::checkTolerance(adf, options.tolerance, "simplifyOnAdf");
    if (!(options.sampleSpacing >= 0.0 && std::isfinite(options.sampleSpacing)))
        throw InputError("simplifyOnAdf: the sample spacing must be 0 or positive, got " +
                         detail::numberText(options.sampleSpacing));
    const MeshTopology topo = meshTopology(mesh);
    if (!topo.isClosedManifold() || topo.unusedPoints != 0)
        throw InputError(
            "simplifyOnAdf: the mesh must be a closed, consistently oriented "
            "2-manifold; it " +
            (topo.unusedPoints ? std::string("has points of no triangle") : topo.problem()));
    const double spacing = options.sampleSpacing > 0
                               ? options.sampleSpacing
                               : adf.frame.size / double(std::uint64_t(1) << adf.depth);
    Simplifier simplifier(mesh, adf, options, spacing);
    SimplifyReport r;
    r.trianglesBefore = mesh.triangles.size();
    r.collapses = simplifier.run();
    TriangleMesh out = simplifier.result();
    r.trianglesAfter = out.triangles.size();
    r.sampleSpacing = spacing;
    // The residual over every output triangle's samples, the untouched ones included.
    tbb::enumerable_thread_specific<detail::LeafQuery> queries(
        [&adf] { return detail::LeafQuery(adf); });
    tbb::combinable<double> worst([] { return 0.0; });
    tbb::parallel_for(std::size_t(0), out.triangles.size(), [&](std::size_t i) {
        detail::LeafQuery& q = queries.local();
        double& w = worst.local();
        const Triangle& t = out.triangles[i];
        forEachSample(out.points[t[0]], out.points[t[1]], out.points[t[2]], spacing,
                      [&](const Vec3& s) {
                          w = std::max(w, std::abs(q.distance(s) - options.isovalue));
                          return true;
                      });
    });
    r.maxSampleResidual = worst.combine([](double a, double b) { return std::max(a, b); });
    if (report) *report = r;
    return out;
}

} // namespace adf
