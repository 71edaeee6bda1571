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
// inwards (then the vertex waits for a later sweep; the caller reports the largest |d - iso| left).
// A triangle faces outwards when its normal is within 78 degrees of the ADF's gradient at its
// centroid: an absolute test, so a fold cannot build up over many small turns. 4/3 and 4/5 are
// Botsch & Kobbelt's: a split edge's halves (2/3 t) are not collapsed again, and a collapse does
// not create an edge to split.
//
// Each sweep works on adjacency built at its start; an operation locks what it changed (the faces
// of a split; the vertices of a collapse or flip and their neighbours), and a later operation of
// the same sweep that would touch a locked element waits for the next sweep.

#include <adf/tetgen/tetmesh.h>

#include <adf/core/error.h>
#include <adf/query/query.h>

#include <glm/geometric.hpp>
#include <tbb/enumerable_thread_specific.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <stdexcept>

namespace adf::tet {

double projectionTolerance(const Adf& adf) {
    return 1e-3 * adf.frame.cellSize(adf.depth);
}

namespace {

using Tri = std::array<std::uint32_t, 3>;

/// A triangle faces outwards when its normal is within 78 degrees of the gradient (cosine 0.2).
constexpr double kOutward = 0.2;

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

class Remesher {
public:
    Remesher(SurfaceMesh& mesh, const Adf& adf, double iso, double edgeLength, bool autoSize)
        : mP(mesh.points), mT(mesh.triangles), mAdf(adf), mQuery(adf), mIso(iso),
          mLength(edgeLength), mAuto(autoSize), mTol(projectionTolerance(adf)),
          mMaxStep(2.0 * std::max(edgeLength, adf.frame.cellSize(adf.depth))) {
        mDeadT.assign(mT.size(), 0);
        mTarget.resize(mP.size());
        for (std::size_t v = 0; v < mP.size(); ++v) mTarget[v] = targetAt(mP[v]);
    }

    [[nodiscard]] double tolerance() const { return mTol; }

    void run(int iterations, const ProgressFn& progress) {
        for (int it = 0; it < iterations; ++it) {
            for (int r = 0; r < 6 && splitSweep() > 0; ++r) {
            }
            for (int r = 0; r < 6 && collapseSweep() > 0; ++r) {
            }
            for (int r = 0; r < 2 && flipSweep() > 0; ++r) {
            }
            smoothSweep();
            if (progress) progress("remesh", double(it + 1) / double(iterations));
        }
        projectRemaining();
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

    double targetAt(const Vec3& p) {
        if (!mAuto) return mLength;
        const Query::Cell cell = mQuery.locate(mAdf.frame.toUnit(p));
        return std::clamp(mAdf.frame.cellSize(cell.level), mLength, 8.0 * mLength);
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

    std::uint32_t addVertex(const Vec3& p) {
        mP.push_back(p);
        mTarget.push_back(targetAt(p));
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
    }

    int splitSweep() {
        buildAdjacency();
        std::vector<char> locked(mT.size(), 0);
        int count = 0;
        for (const Edge& e : mEdges) {
            if (locked[e.f0] || locked[e.f1]) continue;
            if (glm::length(mP[e.a] - mP[e.b]) <= 4.0 / 3.0 * edgeTarget(e.a, e.b)) continue;
            const std::uint32_t c = opposite(e.f0, e.a, e.b), d = opposite(e.f1, e.a, e.b);
            // The midpoint, projected unless that folds one of the four new triangles over
            // (then the smoothing sweep projects it later, checked again).
            const Vec3 mid = 0.5 * (mP[e.a] + mP[e.b]);
            const Vec3 onSurface = project(mQuery, mid, mIso, mTol, mMaxStep);
            const bool keeps = facesOutward(mP[e.a], onSurface, mP[c]) &&
                               facesOutward(mP[e.b], onSurface, mP[d]) &&
                               facesOutward(onSurface, mP[e.b], mP[c]) &&
                               facesOutward(onSurface, mP[e.a], mP[d]);
            const std::uint32_t m = addVertex(keeps ? onSurface : mid);
            mT[e.f0] = {e.a, m, c};
            mT[e.f1] = {e.b, m, d};
            addFace({m, e.b, c});
            addFace({m, e.a, d});
            locked[e.f0] = locked[e.f1] = 1;
            locked.push_back(1);
            locked.push_back(1);
            ++count;
        }
        return count;
    }

    /// True if moving the faces around @p v (but @p skip0, @p skip1) from v to @p to leaves
    /// every one facing outwards, or, for one that did not, no further from it than before.
    bool facesStayOutward(std::uint32_t v, const Vec3& to, std::uint32_t skip0,
                          std::uint32_t skip1) {
        for (std::uint32_t i = mStart[v]; i < mStart[v + 1]; ++i) {
            const std::uint32_t f = mFaces[i];
            if (f == skip0 || f == skip1) continue;
            Vec3 p[3], q[3];
            for (int k = 0; k < 3; ++k) {
                p[k] = mP[mT[f][k]];
                q[k] = mT[f][k] == v ? to : p[k];
            }
            const double after = outwardness(q[0], q[1], q[2]);
            if (after <= kOutward && after < outwardness(p[0], p[1], p[2])) return false;
        }
        return true;
    }

    int collapseSweep() {
        buildAdjacency();
        std::vector<char> locked(mP.size(), 0);
        int count = 0;
        for (const Edge& e : mEdges) {
            const std::uint32_t a = e.a, b = e.b;
            if (locked[a] || locked[b]) continue;
            const double target = edgeTarget(a, b);
            if (glm::length(mP[a] - mP[b]) >= 4.0 / 5.0 * target) continue;
            const std::uint32_t c = opposite(e.f0, a, b), d = opposite(e.f1, a, b);
            if (valence(c) <= 3 || valence(d) <= 3) continue;
            const std::vector<std::uint32_t> ra = ring(a), rb = ring(b);
            if (ra.size() + rb.size() < 8) continue; // the merged vertex keeps valence >= 4
            std::vector<std::uint32_t> common;
            std::set_intersection(ra.begin(), ra.end(), rb.begin(), rb.end(),
                                  std::back_inserter(common));
            if (common.size() != 2) continue; // link condition (c and d are always common)
            const Vec3 m = project(mQuery, 0.5 * (mP[a] + mP[b]), mIso, mTol, mMaxStep);
            const double tm = targetAt(m);
            bool ok = true;
            for (const auto* r : {&ra, &rb})
                for (std::uint32_t x : *r)
                    if (x != a && x != b &&
                        glm::length(mP[x] - m) > 4.0 / 3.0 * 0.5 * (tm + mTarget[x]))
                        ok = false;
            if (!ok || !facesStayOutward(a, m, e.f0, e.f1) || !facesStayOutward(b, m, e.f0, e.f1))
                continue;
            for (std::uint32_t i = mStart[b]; i < mStart[b + 1]; ++i)
                for (std::uint32_t& v : mT[mFaces[i]])
                    if (v == b) v = a;
            mDeadT[e.f0] = mDeadT[e.f1] = 1;
            mP[a] = m;
            mTarget[a] = tm;
            locked[a] = locked[b] = 1;
            for (const auto* r : {&ra, &rb})
                for (std::uint32_t x : *r) locked[x] = 1;
            ++count;
        }
        return count;
    }

    int flipSweep() {
        buildAdjacency();
        std::vector<char> locked(mP.size(), 0);
        const auto deviation = [](int valence) { return std::abs(valence - 6); };
        int count = 0;
        for (const Edge& e : mEdges) {
            const std::uint32_t a = e.a, b = e.b;
            const std::uint32_t c = opposite(e.f0, a, b), d = opposite(e.f1, a, b);
            if (locked[a] || locked[b] || locked[c] || locked[d]) continue;
            const int va = int(valence(a)), vb = int(valence(b));
            const int vc = int(valence(c)), vd = int(valence(d));
            if (va <= 4 || vb <= 4) continue;
            const int before = deviation(va) + deviation(vb) + deviation(vc) + deviation(vd);
            const int after =
                deviation(va - 1) + deviation(vb - 1) + deviation(vc + 1) + deviation(vd + 1);
            if (after >= before) continue;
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
            mT[e.f0] = {c, a, d};
            mT[e.f1] = {d, b, c};
            locked[a] = locked[b] = locked[c] = locked[d] = 1;
            ++count;
        }
        return count;
    }

    void smoothSweep() {
        buildAdjacency();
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
        // Keep a move only if the faces around the vertex still face outwards (checked one vertex
        // after the other, with the neighbours where they are by then).
        for (std::uint32_t v = 0; v < mP.size(); ++v)
            if (mStart[v] != mStart[v + 1] && facesStayOutward(v, moved[v], ~0u, ~0u))
                mP[v] = moved[v];
        for (std::uint32_t v = 0; v < mP.size(); ++v) mTarget[v] = targetAt(mP[v]);
    }

    /// The last projection of every vertex not on the surface yet, each kept only if no face
    /// around it turns over.
    void projectRemaining() {
        buildAdjacency();
        for (std::uint32_t v = 0; v < mP.size(); ++v) {
            if (mStart[v] == mStart[v + 1]) continue;
            if (std::abs(mQuery.distance(mP[v]) - mIso) <= mTol) continue;
            const Vec3 p = project(mQuery, mP[v], mIso, mTol, mMaxStep);
            if (facesStayOutward(v, p, ~0u, ~0u)) mP[v] = p;
        }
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
    std::vector<char> mDeadT;
    std::vector<double> mTarget;
    std::vector<std::uint32_t> mStart, mFaces; ///< vertex -> faces (CSR)
    std::vector<Edge> mEdges;
};

} // namespace

double remeshSurface(SurfaceMesh& mesh, const Adf& adf, double isovalue, double edgeLength,
                     bool autoSize, int iterations, const ProgressFn& progress) {
    if (!(edgeLength > 0.0) || !std::isfinite(edgeLength))
        throw InputError("the edge length must be positive, got " + std::to_string(edgeLength));
    if (iterations < 0) throw InputError("the remeshing iterations must be >= 0");
    Remesher remesher(mesh, adf, isovalue, edgeLength, autoSize);
    remesher.run(iterations, progress);
    return remesher.deviation();
}

} // namespace adf::tet
