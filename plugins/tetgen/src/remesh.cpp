// Isotropic remeshing (Botsch & Kobbelt 2004, "A remeshing approach to multiresolution
// modeling") of a closed 2-manifold towards a target edge length t, with the vertices held on the
// ADF's iso-surface:
//   1. split every edge longer than 4/3 t at its midpoint,
//   2. collapse every edge shorter than 4/5 t into its midpoint, unless that breaks the link
//      condition (the two ends share exactly the two opposite vertices: the surface stays a
//      2-manifold), leaves a vertex of valence 3 or less, makes an edge longer than 4/3 t or
//      leaves a triangle facing inwards,
//   3. flip edges that bring the four vertices' valences closer to 6, unless a triangle then faces
//      inwards,
//   4. move every vertex towards the centroid of its neighbours within the tangent plane (the
//      plane normal to the ADF's gradient),
// and after each move the vertex is projected back onto {d = iso} by Newton steps
// p -= (d(p) - iso) grad d / |grad d|^2, with bisection along the gradient where Newton does not
// settle (the trilinear gradient jumps between cells), unless that would leave a triangle facing
// inwards (then the vertex waits for a later sweep).
// A triangle faces outwards when its normal is within 78 degrees of the ADF's gradient at its
// centroid: an absolute test, so a fold cannot build up over many small turns. 4/3 and 4/5 are
// Botsch & Kobbelt's: a split edge's halves (2/3 t) are not collapsed again, and a collapse does
// not create an edge to split.
//
// Thin features (ears and claws thinner than a cell, against edges of 2.5 cells):
//   - no operation makes two faces cross: its new triangles are tested against the faces near
//     them (adf/mesh/triangle_grid.h) before it is made, so the surface stays free of
//     self-intersections as the marching-tetrahedra surface starts (TetGen refuses a surface that
//     intersects itself),
//   - t is shortened to half the thickness of the shape (or of the gap beside it) along the
//     gradient, measured by sphere tracing, down to one finest cell, and graded over the edges,
//   - a vertex the projection cannot place is moved as far towards the surface as it can, and
//     then collapsed into a neighbour that is on it (held only to its faces' turn: inside a
//     feature thinner than a cell the gradient at a face's centroid says nothing of its side),
//   - edges of triangles with an angle below 25 degrees are flipped where that makes it larger,
//   - where the iso-surface pinches (the two sides of a sheet meet), an edge running across the
//     edge that joins its opposite vertices is moved outwards, off the iso-surface by at most half
//     the ADF's bound, until the tet of the four is no sliver (openPinches).
// The caller reports the largest |d - iso| left.
//
// Each sweep works on adjacency built at its start; an operation locks what it changed (the faces
// of a split; the vertices of a collapse or flip and their neighbours), and a later operation of
// the same sweep that would touch a locked element waits for the next sweep. All of it is serial
// or reduced in a fixed order, so the result does not depend on the number of threads.

#include "dihedral.h"

#include <adf/tetgen/tetmesh.h>

#include <adf/core/error.h>
#include <adf/mesh/triangle_grid.h>
#include <adf/query/query.h>

#include <glm/geometric.hpp>
#include <tbb/enumerable_thread_specific.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace adf::tet {

double projectionTolerance(const Adf& adf) {
    return 1e-3 * adf.frame.cellSize(adf.depth);
}

namespace {

using Tri = std::array<std::uint32_t, 3>;

/// A triangle faces outwards when its normal is within 78 degrees of the gradient (cosine 0.2).
constexpr double kOutward = 0.2;
/// A face that does not face outwards may still turn this much further from it (in cosine): at a
/// sharp crease a face across it meets the gradient of the other side; with no slack at all every
/// move of its three vertices would be refused, and tiny edges and needle triangles would stay.
constexpr double kOutwardSlack = 0.05;
/// Edges as long as this times the local thickness of the shape (or of the gap beside it)...
constexpr double kFeature = 0.5;
/// ...and a target at most this times the edge longer than a neighbour's.
constexpr double kGrading = 0.5;
constexpr double kNoFeature = std::numeric_limits<double>::infinity();
/// Triangles with a smaller angle (degrees) get their edges flipped where that makes it larger.
constexpr double kBadAngle = 25.0;
/// A pinch is opened until the tet across it has dihedral angles of at least this (degrees).
constexpr double kPinch = 10.0;

/// Newton projection onto {d = iso}; bisection along the gradient where Newton does not settle.
Vec3 project(Query& q, Vec3 p, double iso, double tol, double maxStep) {
    for (int it = 0; it < 12; ++it) {
        const double d = q.distance(p) - iso;
        if (std::abs(d) <= tol) return p;
        const Vec3 g = q.gradient(p);
        const double gg = glm::dot(g, g);
        if (!(gg > 1e-24)) break;
        Vec3 step = d * g / gg;
        const double len = glm::length(step);
        if (len > maxStep) step *= maxStep / len;
        p -= step;
    }
    // Bracket the surface along the gradient, then bisect.
    const double d0 = q.distance(p) - iso;
    if (std::abs(d0) <= tol) return p;
    Vec3 g = q.gradient(p);
    if (!(glm::dot(g, g) > 1e-24)) return p;
    const Vec3 dir = -(d0 > 0 ? 1.0 : -1.0) * glm::normalize(g);
    double lo = 0.0, hi = 0.0;
    for (double s = tol; s <= 4.0 * maxStep; s *= 2.0) {
        if ((q.distance(p + s * dir) - iso) * d0 <= 0.0) {
            hi = s;
            break;
        }
        lo = s;
    }
    if (hi == 0.0) return p;
    for (int it = 0; it < 60 && hi - lo > 1e-3 * tol; ++it) {
        const double mid = 0.5 * (lo + hi);
        if ((q.distance(p + mid * dir) - iso) * d0 > 0.0)
            lo = mid;
        else
            hi = mid;
    }
    const Vec3 a = p + lo * dir, b = p + hi * dir;
    return std::abs(q.distance(a) - iso) < std::abs(q.distance(b) - iso) ? a : b;
}

Vec3 triangleNormal(const Vec3& a, const Vec3& b, const Vec3& c) {
    return glm::cross(b - a, c - a);
}

/// The smallest angle of triangle (a, b, c), degrees.
double smallestAngle(const Vec3& a, const Vec3& b, const Vec3& c) {
    const Vec3 p[3] = {a, b, c};
    double worst = 180.0;
    for (int k = 0; k < 3; ++k) {
        const Vec3 u = p[(k + 1) % 3] - p[k], w = p[(k + 2) % 3] - p[k];
        const double l = glm::length(u) * glm::length(w);
        const double cosine = l > 0.0 ? glm::dot(u, w) / l : 1.0;
        worst = std::min(worst, std::acos(std::clamp(cosine, -1.0, 1.0)) * 180.0 / M_PI);
    }
    return worst;
}

class Remesher {
public:
    Remesher(TriangleMesh& mesh, const Adf& adf, double iso, double edgeLength, bool autoSize)
        : mP(mesh.points), mT(mesh.triangles), mAdf(adf), mQuery(adf), mIso(iso),
          mLength(edgeLength), mAuto(autoSize), mTol(projectionTolerance(adf)),
          mMaxStep(2.0 * std::max(edgeLength, adf.frame.cellSize(adf.depth))),
          mMinEdge(adf.frame.cellSize(adf.depth)), mMinStep(0.25 * mMinEdge), mGrid(0.0) {
        mDeadT.assign(mT.size(), 0);
        // The marching-tetrahedra surface is far finer than the target: its vertices get the
        // plain target, without the thickness rays (the first smoothing sweep measures them).
        updateTargets(false);
    }

    [[nodiscard]] double tolerance() const { return mTol; }

    void run(int iterations, const ProgressFn& progress) {
        for (int it = 0; it < iterations; ++it) {
            for (int r = 0; r < 6 && splitSweep() > 0; ++r) {
            }
            for (int r = 0; r < 6 && collapseSweep() > 0; ++r) {
            }
            for (int r = 0; r < 2 && flipSweep(FlipAim::Valence) > 0; ++r) {
            }
            smoothSweep();
            if (it > 0) { // (the first pass leaves the dense extracted surface behind)
                collapseStuck();
                for (int r = 0; r < 2 && flipSweep(FlipAim::Angles) > 0; ++r) {
                }
            }
            if (progress) progress("remesh", double(it + 1) / double(iterations));
        }
        for (int r = 0; r < 4; ++r) {
            projectRemaining();
            if (collapseStuck() == 0) break;
        }
        for (int r = 0; r < 4 && flipSweep(FlipAim::Angles) > 0; ++r) {
        }
        openPinches();
        compact();
    }

    /// Largest |d - iso| over the vertices.
    double deviation() {
        double worst = 0.0;
        for (const Vec3& p : mP) worst = std::max(worst, std::abs(mQuery.distance(p) - mIso));
        return worst;
    }

private:
    struct Edge {
        std::uint32_t a, b; ///< f0 runs a -> b, f1 runs b -> a
        std::uint32_t f0, f1;
    };

    /// The edge length wanted at @p p before thin features: mLength, or with autoSize the side
    /// of the leaf there (1 to 8 times mLength).
    double plainTargetAt(Query& q, const Vec3& p) const {
        if (!mAuto) return mLength;
        return std::clamp(mAdf.frame.cellSize(q.locate(mAdf.frame.toUnit(p)).level), mLength,
                          8.0 * mLength);
    }
    /// kFeature times the thickness of the shape, or of the gap beside it, along the gradient at
    /// @p p, if that is below @p target (else infinity).
    double featureTargetAt(Query& q, const Vec3& p, double target) const {
        const Vec3 g = q.gradient(p);
        const double gl = glm::length(g);
        const double limit = target / kFeature;
        if (!(gl > 0.0)) return kNoFeature;
        const double thinnest =
            std::min(thickness(q, p, -g / gl, -1.0, limit), thickness(q, p, g / gl, 1.0, limit));
        return thinnest < limit ? kFeature * thinnest : kNoFeature;
    }
    /// How far the ray from @p p along @p dir goes before it meets the iso-surface again (the
    /// inside's thickness for side -1, the outside gap for +1), at most @p limit: sphere tracing
    /// on |d - iso| (no surface lies closer than that to a point), steps of at least mMinStep.
    double thickness(Query& q, const Vec3& p, const Vec3& dir, double side, double limit) const {
        double s = mMinStep;
        for (int it = 0; it < 64 && s < limit; ++it) {
            const double f = side * (q.distance(p + s * dir) - mIso);
            if (f <= 0.0) return s;
            s += std::max(f, mMinStep);
        }
        return limit;
    }
    /// Every vertex's target: the plain one, shortened where a feature is thin (with @p features)
    /// to its feature target graded over the edges, which grows by at most kGrading times an
    /// edge from a neighbour's (a thin feature's rim, whose rays run along the feature, then
    /// follows its sides), and never below mMinEdge.
    void updateTargets(bool features) {
        mTarget.resize(mP.size());
        std::vector<double> feature(mP.size(), kNoFeature);
        tbb::enumerable_thread_specific<Query> queries(mAdf);
        tbb::parallel_for(tbb::blocked_range<std::size_t>(0, mP.size()), [&](const auto& r) {
            Query& q = queries.local();
            for (std::size_t v = r.begin(); v != r.end(); ++v) {
                mTarget[v] = plainTargetAt(q, mP[v]);
                if (features) feature[v] = featureTargetAt(q, mP[v], mTarget[v]);
            }
        });
        if (!features) return;
        for (int pass = 0; pass < 2; ++pass)
            for (const Edge& e : mEdges) {
                const double l = kGrading * glm::length(mP[e.a] - mP[e.b]);
                feature[e.a] = std::min(feature[e.a], feature[e.b] + l);
                feature[e.b] = std::min(feature[e.b], feature[e.a] + l);
            }
        for (std::size_t v = 0; v < mP.size(); ++v)
            mTarget[v] = std::clamp(feature[v], std::min(mMinEdge, mTarget[v]), mTarget[v]);
    }
    [[nodiscard]] double edgeTarget(std::uint32_t a, std::uint32_t b) const {
        return 0.5 * (mTarget[a] + mTarget[b]);
    }

    void buildAdjacency() {
        const std::size_t nv = mP.size();
        mStart.assign(nv + 1, 0);
        for (std::size_t f = 0; f < mT.size(); ++f)
            if (!mDeadT[f])
                for (std::uint32_t v : mT[f]) ++mStart[v + 1];
        for (std::size_t v = 0; v < nv; ++v) mStart[v + 1] += mStart[v];
        mFaces.resize(mStart[nv]);
        std::vector<std::uint32_t> fill(mStart.begin(), mStart.end() - 1);
        for (std::size_t f = 0; f < mT.size(); ++f)
            if (!mDeadT[f])
                for (std::uint32_t v : mT[f]) mFaces[fill[v]++] = std::uint32_t(f);
        // The edges from each vertex to its larger neighbours, found in its own faces: in a
        // closed 2-manifold each such edge runs forwards in exactly one of them and backwards in
        // exactly one. Vertex by vertex in parallel, then in (a, b) order.
        // A vertex has as many neighbours as faces: its edges fit the range of its faces.
        std::vector<Edge> from(mFaces.size());
        std::vector<std::uint32_t> count(nv, 0);
        std::atomic<bool> manifold{true};
        tbb::parallel_for(std::size_t(0), nv, [&](std::size_t v) {
            const auto u = std::uint32_t(v);
            Edge* const mine = from.data() + mStart[v];
            std::uint32_t n = 0;
            for (std::uint32_t i = mStart[v]; i < mStart[v + 1]; ++i) {
                const Tri& t = mT[mFaces[i]];
                const int k = t[0] == u ? 0 : t[1] == u ? 1 : 2;
                const std::uint32_t next = t[(k + 1) % 3], prev = t[(k + 2) % 3];
                for (const auto& [w, forward] : {std::pair{next, true}, std::pair{prev, false}}) {
                    if (w < u) continue;
                    Edge* e =
                        std::find_if(mine, mine + n, [w = w](const Edge& x) { return x.b == w; });
                    if (e == mine + n) {
                        if (n == mStart[v + 1] - mStart[v]) { // more neighbours than faces
                            manifold = false;
                            return;
                        }
                        *e = Edge{u, w, ~0u, ~0u}, ++n;
                    }
                    std::uint32_t& slot = forward ? e->f0 : e->f1;
                    if (slot != ~0u) manifold = false; // a third face on the edge, or a fold
                    slot = mFaces[i];
                }
            }
            for (std::uint32_t m = 0; m < n; ++m)
                if (mine[m].f0 == ~0u || mine[m].f1 == ~0u) manifold = false; // a boundary edge
            std::sort(mine, mine + n, [](const Edge& x, const Edge& y) { return x.b < y.b; });
            count[v] = n;
        });
        if (!manifold)
            throw std::logic_error("remesh: the surface stopped being a closed 2-manifold");
        mEdges.clear();
        for (std::size_t v = 0; v < nv; ++v)
            mEdges.insert(mEdges.end(), from.begin() + mStart[v],
                          from.begin() + mStart[v] + count[v]);
    }

    [[nodiscard]] std::uint32_t opposite(std::uint32_t f, std::uint32_t a, std::uint32_t b) const {
        for (std::uint32_t v : mT[f])
            if (v != a && v != b) return v;
        throw std::logic_error("remesh: a face lost its third vertex");
    }
    [[nodiscard]] std::uint32_t valence(std::uint32_t v) const {
        return mStart[v + 1] - mStart[v]; // faces = neighbours on a closed 2-manifold
    }
    [[nodiscard]] std::vector<std::uint32_t> ring(std::uint32_t v) const {
        std::vector<std::uint32_t> r;
        for (std::uint32_t i = mStart[v]; i < mStart[v + 1]; ++i)
            for (std::uint32_t w : mT[mFaces[i]])
                if (w != v) r.push_back(w);
        std::sort(r.begin(), r.end());
        r.erase(std::unique(r.begin(), r.end()), r.end());
        return r;
    }

    std::uint32_t addVertex(const Vec3& p, double target) {
        mP.push_back(p);
        mTarget.push_back(target);
        return std::uint32_t(mP.size() - 1);
    }
    /// True if triangle (a, b, c) faces outwards: its normal within 78 degrees of the ADF's
    /// gradient at its centroid (kOutward). Every operation must leave its new triangles so;
    /// comparing with the triangle's previous normal instead lets a fold build up over many small
    /// turns.
    bool facesOutward(const Vec3& a, const Vec3& b, const Vec3& c) {
        return outwardness(a, b, c) > kOutward;
    }
    /// Cosine between the triangle's normal and the gradient at its centroid (-1 if flat).
    double outwardness(const Vec3& a, const Vec3& b, const Vec3& c) {
        const Vec3 n = triangleNormal(a, b, c);
        const Vec3 g = mQuery.gradient((a + b + c) / 3.0);
        const double l = glm::length(n) * glm::length(g);
        return l > 0.0 ? glm::dot(n, g) / l : -1.0;
    }

    void addFace(const Tri& t) {
        mT.push_back(t);
        mDeadT.push_back(0);
        regrid(std::uint32_t(mT.size() - 1));
    }

    [[nodiscard]] PlacedTriangle placed(const Tri& t) const {
        return {t, {mP[t[0]], mP[t[1]], mP[t[2]]}};
    }
    /// Face @p f with vertex @p v at @p to.
    [[nodiscard]] PlacedTriangle placedMoving(std::uint32_t f, std::uint32_t v,
                                              const Vec3& to) const {
        PlacedTriangle t = placed(mT[f]);
        for (int k = 0; k < 3; ++k)
            if (t.id[k] == v) t.p[k] = to;
        return t;
    }
    /// Refills the grid with cells of the mean edge length when that is more than 1.5 times off
    /// the cells' (the marching-tetrahedra surface starts at a fraction of the target; cells far
    /// larger than the triangles return many to test).
    void fitGrid() {
        double sum = 0.0;
        for (const Edge& e : mEdges) sum += glm::length(mP[e.a] - mP[e.b]);
        const double mean = sum / double(std::max<std::size_t>(1, mEdges.size()));
        if (mGrid.cellSize() < 1.5 * mean && mean < 1.5 * mGrid.cellSize()) return;
        mGrid.reset(mean);
        for (std::uint32_t f = 0; f < mT.size(); ++f)
            if (!mDeadT[f]) regrid(f);
    }
    /// Puts face @p f into the grid where it is now (after it changed).
    void regrid(std::uint32_t f) {
        if (f >= mBox.size()) mBox.resize(std::size_t(f) + 1 + f / 2);
        mBox[f] = placed(mT[f]).box();
        mGrid.insert(f, mBox[f]);
    }

    /// True if the triangles @p made, which replace the faces @p replaced, cross no other face:
    /// the surface stays free of self-intersections (the marching-tetrahedra surface starts so).
    bool crossesNothing(const std::vector<PlacedTriangle>& made,
                        const std::vector<std::uint32_t>& replaced) {
        mMadeBox.clear();
        Box box = made[0].box();
        for (const PlacedTriangle& t : made) {
            mMadeBox.push_back(t.box());
            box.min = glm::min(box.min, mMadeBox.back().min);
            box.max = glm::max(box.max, mMadeBox.back().max);
        }
        mGrid.near(box, mNear);
        for (std::uint32_t f : mNear) {
            if (mDeadT[f] || !boxesOverlap(mBox[f], box) ||
                std::find(replaced.begin(), replaced.end(), f) != replaced.end())
                continue;
            const PlacedTriangle other = placed(mT[f]);
            for (std::size_t i = 0; i < made.size(); ++i)
                if (boxesOverlap(mMadeBox[i], mBox[f]) && trianglesCross(made[i], other))
                    return false;
        }
        return true;
    }
    /// True if moving vertex @p v to @p to, its faces with it, crosses no other face.
    bool moveCrossesNothing(std::uint32_t v, const Vec3& to) {
        mMade.clear();
        mReplaced.clear();
        for (std::uint32_t i = mStart[v]; i < mStart[v + 1]; ++i) {
            mReplaced.push_back(mFaces[i]);
            mMade.push_back(placedMoving(mFaces[i], v, to));
        }
        return crossesNothing(mMade, mReplaced);
    }

    int splitSweep() {
        buildAdjacency();
        fitGrid();
        std::vector<char> locked(mT.size(), 0);
        int count = 0;
        for (const Edge& e : mEdges) {
            if (locked[e.f0] || locked[e.f1]) continue;
            if (glm::length(mP[e.a] - mP[e.b]) <= 4.0 / 3.0 * edgeTarget(e.a, e.b)) continue;
            const std::uint32_t c = opposite(e.f0, e.a, e.b), d = opposite(e.f1, e.a, e.b);
            // The midpoint, projected unless that folds one of the four new triangles over or
            // makes one cross a face (then the smoothing sweep projects it later, checked again;
            // the midpoint itself leaves the surface where it was: nothing new to cross).
            const Vec3 mid = 0.5 * (mP[e.a] + mP[e.b]);
            const Vec3 onSurface = project(mQuery, mid, mIso, mTol, mMaxStep);
            const auto m = std::uint32_t(mP.size());
            const Tri made[4] = {{e.a, m, c}, {e.b, m, d}, {m, e.b, c}, {m, e.a, d}};
            bool keeps = true;
            mMade.clear();
            for (const Tri& t : made) {
                PlacedTriangle p{t, {}};
                for (int k = 0; k < 3; ++k) p.p[k] = t[k] == m ? onSurface : mP[t[k]];
                keeps = keeps && facesOutward(p.p[0], p.p[1], p.p[2]);
                mMade.push_back(p);
            }
            keeps = keeps && crossesNothing(mMade, {e.f0, e.f1});
            addVertex(keeps ? onSurface : mid, edgeTarget(e.a, e.b));
            mT[e.f0] = made[0];
            mT[e.f1] = made[1];
            regrid(e.f0);
            regrid(e.f1);
            addFace(made[2]);
            addFace(made[3]);
            locked[e.f0] = locked[e.f1] = 1;
            locked.push_back(1);
            locked.push_back(1);
            ++count;
        }
        return count;
    }

    /// True if @p keeps(before, after) holds for every face around @p v (but @p skip0, @p skip1)
    /// with v moved to @p to, each face given as its three corners.
    template <class Keeps>
    bool everyMovedFace(std::uint32_t v, const Vec3& to, std::uint32_t skip0, std::uint32_t skip1,
                        Keeps&& keeps) {
        for (std::uint32_t i = mStart[v]; i < mStart[v + 1]; ++i) {
            const std::uint32_t f = mFaces[i];
            if (f == skip0 || f == skip1) continue;
            Vec3 p[3], q[3];
            for (int k = 0; k < 3; ++k) {
                p[k] = mP[mT[f][k]];
                q[k] = mT[f][k] == v ? to : p[k];
            }
            if (!keeps(p, q)) return false;
        }
        return true;
    }
    /// True if moving the faces around @p v (but @p skip0, @p skip1) from v to @p to leaves
    /// every one facing outwards, or, for one that did not, no further (kOutwardSlack) from it.
    bool facesStayOutward(std::uint32_t v, const Vec3& to, std::uint32_t skip0,
                          std::uint32_t skip1) {
        return everyMovedFace(v, to, skip0, skip1, [&](const Vec3* p, const Vec3* q) {
            const double after = outwardness(q[0], q[1], q[2]);
            return after > kOutward || after >= outwardness(p[0], p[1], p[2]) - kOutwardSlack;
        });
    }
    /// True if moving the faces around @p v (but @p skip0, @p skip1) from v to @p to turns none
    /// by more than 78 degrees (cosine kOutward) or flattens one.
    bool facesTurnLittle(std::uint32_t v, const Vec3& to, std::uint32_t skip0,
                         std::uint32_t skip1) {
        return everyMovedFace(v, to, skip0, skip1, [](const Vec3* p, const Vec3* q) {
            const Vec3 before = triangleNormal(p[0], p[1], p[2]);
            const Vec3 after = triangleNormal(q[0], q[1], q[2]);
            const double l = glm::length(before) * glm::length(after);
            return l > 0.0 && glm::dot(before, after) > kOutward * l;
        });
    }

    int collapseSweep() {
        buildAdjacency();
        fitGrid();
        std::vector<char> locked(mP.size(), 0);
        int count = 0;
        for (const Edge& e : mEdges) {
            if (locked[e.a] || locked[e.b]) continue;
            if (glm::length(mP[e.a] - mP[e.b]) >= 4.0 / 5.0 * edgeTarget(e.a, e.b)) continue;
            const Vec3 m = project(mQuery, 0.5 * (mP[e.a] + mP[e.b]), mIso, mTol, mMaxStep);
            count += collapse(e, e.a, m, Collapse::Short, locked);
        }
        return count;
    }

    /// Why an edge is collapsed.
    enum class Collapse {
        Short, ///< shorter than 4/5 of its target: into its midpoint, no edge made too long
        Stuck  ///< one end could not be projected: into the other end, where it is
    };

    /// Collapses edge @p e into its end @p keep, placed at @p m, unless that breaks the link
    /// condition, leaves a valence of 3 or less, (Short) makes an edge longer than 4/3 of its
    /// target or turns a face inwards, (Stuck) turns a face by more than 78 degrees, or makes a
    /// face cross another; locks the vertices it changed and their neighbours. A stuck vertex
    /// lies where the outward test fails for every face that would follow the surface (inside a
    /// feature thinner than a cell, the gradient at a face's centroid says nothing of its side),
    /// so its collapse is only held to its faces' own turn.
    bool collapse(const Edge& e, std::uint32_t keep, const Vec3& m, Collapse why,
                  std::vector<char>& locked) {
        const std::uint32_t gone = keep == e.a ? e.b : e.a;
        const std::uint32_t c = opposite(e.f0, e.a, e.b), d = opposite(e.f1, e.a, e.b);
        if (valence(c) <= 3 || valence(d) <= 3) return false;
        const std::vector<std::uint32_t> ra = ring(e.a), rb = ring(e.b);
        if (ra.size() + rb.size() < 8) return false; // the merged vertex keeps valence >= 4
        std::vector<std::uint32_t> common;
        std::set_intersection(ra.begin(), ra.end(), rb.begin(), rb.end(),
                              std::back_inserter(common));
        if (common.size() != 2) return false; // link condition (c and d are always common)
        const double tm = mTarget[keep];
        if (why == Collapse::Short) {
            for (const auto* r : {&ra, &rb})
                for (std::uint32_t x : *r)
                    if (x != e.a && x != e.b &&
                        glm::length(mP[x] - m) > 4.0 / 3.0 * 0.5 * (tm + mTarget[x]))
                        return false;
            if (!facesStayOutward(e.a, m, e.f0, e.f1) || !facesStayOutward(e.b, m, e.f0, e.f1))
                return false;
        } else if (!facesTurnLittle(gone, m, e.f0, e.f1)) {
            return false;
        }
        // The faces of both ends but the two that go (the only ones of both), with both ends at
        // m, named keep.
        mMade.clear();
        mReplaced = {e.f0, e.f1};
        for (const std::uint32_t v : {e.a, e.b})
            for (std::uint32_t i = mStart[v]; i < mStart[v + 1]; ++i) {
                const std::uint32_t f = mFaces[i];
                if (f == e.f0 || f == e.f1) continue;
                mReplaced.push_back(f);
                PlacedTriangle t = placedMoving(f, v, m);
                for (std::uint32_t& id : t.id)
                    if (id == gone) id = keep;
                mMade.push_back(t);
            }
        if (!crossesNothing(mMade, mReplaced)) return false;
        for (std::uint32_t i = mStart[gone]; i < mStart[gone + 1]; ++i)
            for (std::uint32_t& v : mT[mFaces[i]])
                if (v == gone) v = keep;
        mDeadT[e.f0] = mDeadT[e.f1] = 1;
        mP[keep] = m;
        for (std::size_t i = 2; i < mReplaced.size(); ++i) regrid(mReplaced[i]);
        mTarget[keep] = tm;
        for (const auto* r : {&ra, &rb})
            for (std::uint32_t x : *r) locked[x] = 1;
        return true;
    }

    /// What a flip sweep improves.
    enum class FlipAim {
        Valence, ///< the four valences closer to 6 (Botsch & Kobbelt)
        Angles   ///< the smaller of the two triangles' smallest angles, where below kBadAngle
    };

    int flipSweep(FlipAim aim) {
        buildAdjacency();
        fitGrid();
        std::vector<char> locked(mP.size(), 0);
        const auto deviation = [](int valence) { return std::abs(valence - 6); };
        int count = 0;
        for (const Edge& e : mEdges) {
            const std::uint32_t a = e.a, b = e.b;
            const std::uint32_t c = opposite(e.f0, a, b), d = opposite(e.f1, a, b);
            if (locked[a] || locked[b] || locked[c] || locked[d]) continue;
            const int va = int(valence(a)), vb = int(valence(b));
            const int vc = int(valence(c)), vd = int(valence(d));
            if (aim == FlipAim::Valence) {
                if (va <= 4 || vb <= 4) continue;
                const int before = deviation(va) + deviation(vb) + deviation(vc) + deviation(vd);
                const int after =
                    deviation(va - 1) + deviation(vb - 1) + deviation(vc + 1) + deviation(vd + 1);
                if (after >= before) continue;
            } else {
                if (va <= 3 || vb <= 3) continue;
                const double before = std::min(smallestAngle(mP[a], mP[b], mP[c]),
                                               smallestAngle(mP[b], mP[a], mP[d]));
                if (before >= kBadAngle) continue;
                const double after = std::min(smallestAngle(mP[c], mP[a], mP[d]),
                                              smallestAngle(mP[d], mP[b], mP[c]));
                if (after <= before) continue;
            }
            const std::vector<std::uint32_t> rc = ring(c);
            if (std::binary_search(rc.begin(), rc.end(), d)) continue; // c-d is an edge already
            const Vec3 n0 = triangleNormal(mP[a], mP[b], mP[c]);
            const Vec3 n1 = triangleNormal(mP[b], mP[a], mP[d]);
            const Vec3 m0 = triangleNormal(mP[c], mP[a], mP[d]);
            const Vec3 m1 = triangleNormal(mP[d], mP[b], mP[c]);
            const Vec3 sum = n0 + n1;
            if (glm::dot(m0, sum) <= 0.0 || glm::dot(m1, sum) <= 0.0 ||
                glm::dot(m0, m1) < 0.2 * glm::length(m0) * glm::length(m1) ||
                !facesOutward(mP[c], mP[a], mP[d]) || !facesOutward(mP[d], mP[b], mP[c]))
                continue;
            const Tri t0 = {c, a, d}, t1 = {d, b, c};
            if (!crossesNothing({placed(t0), placed(t1)}, {e.f0, e.f1})) continue;
            mT[e.f0] = t0;
            mT[e.f1] = t1;
            regrid(e.f0);
            regrid(e.f1);
            locked[a] = locked[b] = locked[c] = locked[d] = 1;
            ++count;
        }
        return count;
    }

    /// Smallest dihedral angle of the tet (a, b, c, d), degrees.
    static double smallestDihedral(const Vec3& a, const Vec3& b, const Vec3& c, const Vec3& d) {
        const auto angles = dihedralAngles({a, b, c, d});
        return *std::min_element(angles.begin(), angles.end());
    }

    /// Where the iso-surface pinches (a sheet thinner than a cell whose sides meet), an edge ab
    /// can run across another, cd, that joins its two opposite vertices, both on the surface and
    /// nearly crossing: every tet mesh keeping both edges then has a flat tet between them, and
    /// TetGen, which keeps the surface, cannot remove it. Moves
    /// a and b outwards, off the iso-surface by the least of 1/16, 1/8, ..., 1/2 of the ADF's
    /// bound that makes the tet abcd reach kPinch, where no face then turns over or crosses
    /// another. Returns how many edges moved.
    int openPinches() {
        buildAdjacency();
        fitGrid();
        std::vector<char> locked(mP.size(), 0);
        const double most = 0.5 * mAdf.bound.absolute;
        int count = 0;
        for (const Edge& e : mEdges) {
            const std::uint32_t a = e.a, b = e.b;
            const std::uint32_t c = opposite(e.f0, a, b), d = opposite(e.f1, a, b);
            if (locked[a] || locked[b] || locked[c] || locked[d]) continue;
            if (smallestDihedral(mP[a], mP[b], mP[c], mP[d]) >= kPinch) continue;
            const std::vector<std::uint32_t> rc = ring(c);
            if (!std::binary_search(rc.begin(), rc.end(), d)) continue;
            const Vec3 sum =
                triangleNormal(mP[a], mP[b], mP[c]) + triangleNormal(mP[b], mP[a], mP[d]);
            if (!(glm::length(sum) > 0.0)) continue;
            const Vec3 n = glm::normalize(sum);
            for (double delta = most / 8.0; delta <= most; delta *= 2.0) {
                const Vec3 pa = mP[a] + delta * n, pb = mP[b] + delta * n;
                if (smallestDihedral(pa, pb, mP[c], mP[d]) < kPinch) continue;
                const Vec3 fromA = mP[a];
                if (!facesTurnLittle(a, pa, ~0u, ~0u) || !moveCrossesNothing(a, pa)) break;
                place(a, pa);
                if (!facesTurnLittle(b, pb, ~0u, ~0u) || !moveCrossesNothing(b, pb)) {
                    place(a, fromA);
                    break;
                }
                place(b, pb);
                for (const std::uint32_t v : {a, b})
                    for (std::uint32_t x : ring(v)) locked[x] = 1;
                ++count;
                break;
            }
        }
        return count;
    }

    /// Moves vertex @p v to @p to, its faces with it in the grid.
    void place(std::uint32_t v, const Vec3& to) {
        mP[v] = to;
        for (std::uint32_t i = mStart[v]; i < mStart[v + 1]; ++i) regrid(mFaces[i]);
    }

    /// Moves vertex @p v to @p to if its faces then still face outwards and cross nothing.
    void moveIfSafe(std::uint32_t v, const Vec3& to) {
        if (facesStayOutward(v, to, ~0u, ~0u) && moveCrossesNothing(v, to)) place(v, to);
    }

    void smoothSweep() {
        buildAdjacency();
        fitGrid();
        std::vector<Vec3> moved = mP;
        tbb::enumerable_thread_specific<Query> queries(mAdf);
        tbb::parallel_for(
            tbb::blocked_range<std::uint32_t>(0, std::uint32_t(mP.size())), [&](const auto& r) {
                Query& q = queries.local();
                for (std::uint32_t v = r.begin(); v != r.end(); ++v) {
                    if (mStart[v] == mStart[v + 1]) continue; // collapsed away
                    Vec3 centroid(0.0);
                    int n = 0;
                    for (std::uint32_t i = mStart[v]; i < mStart[v + 1]; ++i)
                        for (std::uint32_t w : mT[mFaces[i]])
                            if (w != v) centroid += mP[w], ++n;
                    centroid /= double(n);
                    Vec3 g = q.gradient(mP[v]);
                    const double gl = glm::length(g);
                    const Vec3 u = centroid - mP[v];
                    const Vec3 tangential =
                        gl > 0.0 ? u - glm::dot(u, g / gl) * (g / gl) : Vec3(0.0);
                    moved[v] = project(q, mP[v] + 0.5 * tangential, mIso, mTol, mMaxStep);
                }
            });
        // Keep a move only if the faces around the vertex still face outwards and cross nothing
        // (checked one vertex after the other, with the neighbours where they are by then).
        for (std::uint32_t v = 0; v < mP.size(); ++v)
            if (mStart[v] != mStart[v + 1]) moveIfSafe(v, moved[v]);
        updateTargets(true);
    }

    /// The last projection of every vertex not on the surface yet, each kept only if no face
    /// around it turns over or crosses another.
    void projectRemaining() {
        buildAdjacency();
        fitGrid();
        for (std::uint32_t v = 0; v < mP.size(); ++v) {
            if (mStart[v] == mStart[v + 1]) continue;
            if (std::abs(mQuery.distance(mP[v]) - mIso) <= mTol) continue;
            // All the way if it can, else as far towards the surface as it can (halving).
            const Vec3 from = mP[v], to = project(mQuery, from, mIso, mTol, mMaxStep);
            for (double f = 1.0; f > 0.1 && mP[v] == from; f *= 0.5)
                moveIfSafe(v, from + f * (to - from));
        }
    }

    /// Collapses every vertex the projection could not place into a neighbour that it did
    /// (where the surface turns within an edge, as at a thin feature's rim, the vertex's faces
    /// cannot follow it there without folding or crossing); returns how many went.
    int collapseStuck() {
        buildAdjacency();
        fitGrid();
        std::vector<double> off(mP.size());
        tbb::enumerable_thread_specific<Query> queries(mAdf);
        tbb::parallel_for(tbb::blocked_range<std::size_t>(0, mP.size()), [&](const auto& r) {
            Query& q = queries.local();
            for (std::size_t v = r.begin(); v != r.end(); ++v)
                off[v] = std::abs(q.distance(mP[v]) - mIso);
        });
        std::vector<char> locked(mP.size(), 0);
        int count = 0;
        for (const Edge& e : mEdges) {
            if (locked[e.a] || locked[e.b]) continue;
            if ((off[e.a] <= mTol) == (off[e.b] <= mTol)) continue;
            const std::uint32_t keep = off[e.a] <= mTol ? e.a : e.b;
            count += collapse(e, keep, mP[keep], Collapse::Stuck, locked);
        }
        return count;
    }

    void compact() {
        std::vector<std::uint32_t> remap(mP.size(), ~0u);
        std::vector<Vec3> points;
        std::vector<Tri> tris;
        for (std::size_t f = 0; f < mT.size(); ++f) {
            if (mDeadT[f]) continue;
            Tri t = mT[f];
            for (std::uint32_t& v : t) {
                if (remap[v] == ~0u) {
                    remap[v] = std::uint32_t(points.size());
                    points.push_back(mP[v]);
                }
                v = remap[v];
            }
            tris.push_back(t);
        }
        mP = std::move(points);
        mT = std::move(tris);
        mDeadT.assign(mT.size(), 0);
    }

    std::vector<Vec3>& mP;
    std::vector<Tri>& mT;
    const Adf& mAdf;
    Query mQuery;
    double mIso, mLength;
    bool mAuto;
    double mTol, mMaxStep;
    double mMinEdge, mMinStep; ///< shortest target (one finest cell); smallest ray step
    std::vector<char> mDeadT;
    std::vector<double> mTarget;
    std::vector<std::uint32_t> mStart, mFaces; ///< vertex -> faces (CSR)
    std::vector<Edge> mEdges;
    TriangleGrid mGrid; ///< every live face, to keep the surface free of self-intersections
    std::vector<std::uint32_t> mNear, mReplaced; ///< scratch
    std::vector<Box> mBox;             ///< per face: its box when it was last put in the grid
    std::vector<PlacedTriangle> mMade; ///< scratch
    std::vector<Box> mMadeBox;         ///< scratch
};

} // namespace

double remeshSurface(TriangleMesh& mesh, const Adf& adf, double isovalue, double edgeLength,
                     bool autoSize, int iterations, const ProgressFn& progress) {
    if (!(edgeLength > 0.0) || !std::isfinite(edgeLength))
        throw InputError("the edge length must be positive, got " + std::to_string(edgeLength));
    if (iterations < 0) throw InputError("the remeshing iterations must be >= 0");
    Remesher remesher(mesh, adf, isovalue, edgeLength, autoSize);
    remesher.run(iterations, progress);
    return remesher.deviation();
}

} // namespace adf::tet
