// Generalised winding numbers (Jacobson, Kavan & Sorkine-Hornung 2013, "Robust Inside-Outside
// Segmentation using Generalized Winding Numbers"), fast by a hierarchy of triangle clusters with
// a second-order multipole expansion for the far ones (Barill, Dickson, Schmidt, Levin &
// Jacobson 2018, "Fast Winding Numbers for Soups and Clouds", sections 3.1-3.2). A triangle's
// solid angle is van Oosterom & Strackee's (1983) closed form.

#include <adf/mesh/winding_number.h>

#include <adf/core/error.h>

#include <glm/geometric.hpp>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <sstream>

namespace adf {

namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kFourPi = 4.0 * kPi;
constexpr double kTwoPi = 2.0 * kPi;
constexpr std::uint32_t kLeafTriangles = 8;

/// The two arguments of van Oosterom & Strackee's formula for the signed solid angle of triangle
/// (a, b, c) seen from the origin, 2 atan2(y, x): positive when the origin is behind the triangle
/// (counter-clockwise seen from the side it faces).
struct SolidAngleArgs {
    double y, x;
};
SolidAngleArgs solidAngleArgs(const Vec3& a, const Vec3& b, const Vec3& c) {
    const double la = glm::length(a), lb = glm::length(b), lc = glm::length(c);
    const double y = glm::dot(a, glm::cross(b, c));
    // A degenerate triangle, or the origin in the triangle's plane: no solid angle. (atan2 of a
    // zero y and a negative x is +-pi by the sign of the zero, which the rounding decides.)
    if (y == 0.0) return {0.0, 1.0};
    return {y, la * lb * lc + glm::dot(a, b) * lc + glm::dot(b, c) * la + glm::dot(c, a) * lb};
}

/// atan2 within 1.7e-6 of std::atan2 and cheaper: the octant reduced to atan on [0, 1], a
/// degree-11 odd minimax polynomial there. The hierarchy sums hundreds of exact terms near a
/// surface of large triangles; at 1.7e-6 each their error stays below 1e-4 of w, far within the
/// tolerance. exactWindingNumber, the reference, keeps std::atan2.
double fastAtan2(double y, double x) {
    const double ax = std::abs(x), ay = std::abs(y);
    const double hi = std::max(ax, ay), lo = std::min(ax, ay);
    if (!(hi > 0.0)) return 0.0;
    const double a = lo / hi, s = a * a;
    double r = a * (0.99997726 +
                    s * (-0.33262347 +
                         s * (0.19354346 + s * (-0.11643287 + s * (0.05265332 - s * 0.01172120)))));
    if (ay > ax) r = 0.5 * kPi - r;
    if (x < 0.0) r = kPi - r;
    return y < 0.0 ? -r : r;
}

double boxDistance(const Box& a, const Box& b) {
    const Vec3 gap = glm::max(Vec3(0.0), glm::max(a.min - b.max, b.min - a.max));
    return glm::length(gap);
}

void checkTriangles(const TriangleMesh& mesh, const char* who) {
    for (std::size_t t = 0; t < mesh.triangles.size(); ++t)
        for (const std::uint32_t v : mesh.triangles[t])
            if (v >= mesh.points.size()) {
                std::ostringstream s;
                s << who << ": triangle " << t << " names point " << v << " of "
                  << mesh.points.size();
                throw InputError(s.str());
            }
}

} // namespace

double exactWindingNumber(const TriangleMesh& mesh, const Vec3& p) {
    checkTriangles(mesh, "exactWindingNumber");
    double sum = 0.0;
    for (const auto& t : mesh.triangles) {
        const SolidAngleArgs s =
            solidAngleArgs(mesh.points[t[0]] - p, mesh.points[t[1]] - p, mesh.points[t[2]] - p);
        sum += 2.0 * std::atan2(s.y, s.x);
    }
    return sum / kFourPi;
}

WindingNumbers::WindingNumbers(const TriangleMesh& mesh, double beta) : mBeta(beta) {
    if (!std::isfinite(beta) || beta < 1.0) {
        std::ostringstream s;
        s << "WindingNumbers: the accuracy parameter beta must be a finite number >= 1, not "
          << beta;
        throw InputError(s.str());
    }
    checkTriangles(mesh, "WindingNumbers");
    mPoints = mesh.points;
    mTriangles = mesh.triangles;
    if (mTriangles.empty()) return;
    std::vector<Vec3> centroids(mTriangles.size());
    for (std::size_t t = 0; t < mTriangles.size(); ++t)
        centroids[t] =
            (mPoints[mTriangles[t][0]] + mPoints[mTriangles[t][1]] + mPoints[mTriangles[t][2]]) /
            3.0;
    mNodes.reserve(2 * mTriangles.size() / kLeafTriangles + 2);
    build(0, std::uint32_t(mTriangles.size()), centroids);
}

std::uint32_t WindingNumbers::build(std::uint32_t first, std::uint32_t count,
                                    std::vector<Vec3>& centroids) {
    const std::uint32_t index = std::uint32_t(mNodes.size());
    mNodes.emplace_back();
    if (count > kLeafTriangles) {
        // Median split of the centroids along the longest side of their box; triangles and
        // centroids are permuted together.
        Box c{centroids[first], centroids[first]};
        for (std::uint32_t i = first; i < first + count; ++i) {
            c.min = glm::min(c.min, centroids[i]);
            c.max = glm::max(c.max, centroids[i]);
        }
        const Vec3 size = c.size();
        const int axis = size.x >= size.y && size.x >= size.z ? 0 : (size.y >= size.z ? 1 : 2);
        std::vector<std::uint32_t> order(count);
        std::iota(order.begin(), order.end(), first);
        const std::uint32_t half = count / 2;
        std::nth_element(order.begin(), order.begin() + half, order.end(),
                         [&](std::uint32_t a, std::uint32_t b) {
                             return centroids[a][axis] < centroids[b][axis];
                         });
        std::vector<std::array<std::uint32_t, 3>> tris(count);
        std::vector<Vec3> cents(count);
        for (std::uint32_t i = 0; i < count; ++i)
            tris[i] = mTriangles[order[i]], cents[i] = centroids[order[i]];
        std::copy(tris.begin(), tris.end(), mTriangles.begin() + first);
        std::copy(cents.begin(), cents.end(), centroids.begin() + first);
        const std::uint32_t left = build(first, half, centroids);
        const std::uint32_t right = build(first + half, count - half, centroids);
        mNodes[index].left = left;
        mNodes[index].right = right;
    }
    mNodes[index].first = first;
    mNodes[index].count = count;
    summarise(mNodes[index]);
    if (count > kLeafTriangles) mNodes[index].count = 0; // an inner node
    return index;
}

void WindingNumbers::summarise(Node& node) const {
    const auto begin = mTriangles.begin() + node.first;
    const auto end = begin + node.count;
    node.box = Box{mPoints[(*begin)[0]], mPoints[(*begin)[0]]};
    Vec3 weighted(0.0), plain(0.0);
    for (auto t = begin; t != end; ++t) {
        const Vec3 &a = mPoints[(*t)[0]], &b = mPoints[(*t)[1]], &c = mPoints[(*t)[2]];
        for (const Vec3* v : {&a, &b, &c}) {
            node.box.min = glm::min(node.box.min, *v);
            node.box.max = glm::max(node.box.max, *v);
        }
        const Vec3 areaNormal = 0.5 * glm::cross(b - a, c - a);
        const double area = glm::length(areaNormal);
        node.area += area;
        node.normalSum += areaNormal;
        weighted += area * (a + b + c) / 3.0;
        plain += (a + b + c) / 3.0;
    }
    node.centre = node.area > 0.0 ? weighted / node.area : plain / double(node.count);
    for (auto t = begin; t != end; ++t) {
        const Vec3 &a = mPoints[(*t)[0]], &b = mPoints[(*t)[1]], &c = mPoints[(*t)[2]];
        const Vec3 areaNormal = 0.5 * glm::cross(b - a, c - a);
        // The triangle's normal is constant, so its first moment is exactly area * n (x) offset.
        const Vec3 offset = (a + b + c) / 3.0 - node.centre;
        for (int i = 0; i < 3; ++i)
            for (int j = 0; j < 3; ++j)
                node.moment[std::size_t(3 * i + j)] += areaNormal[i] * offset[j];
        for (const Vec3* v : {&a, &b, &c})
            node.radius = std::max(node.radius, glm::length(*v - node.centre));
    }
}

double WindingNumbers::at(const Vec3& p) const {
    if (mNodes.empty()) return 0.0;
    // 4 pi w = sum over clusters of the integral of K(x - p) . n dA, K(r) = r / |r|^3, expanded
    // about the cluster's centre c (r = c - p): K(r) . N + H(r) : M with the Jacobian
    // H(r) = I / |r|^3 - 3 r r^T / |r|^5 (symmetric), N the area-weighted normal sum and M its
    // first moment. The sum is kept in solid-angle units, as the exact terms come.
    double sum = 0.0;
    std::uint32_t stack[64];
    int top = 0;
    stack[top++] = 0;
    while (top > 0) {
        const Node& node = mNodes[stack[--top]];
        const Vec3 r = node.centre - p;
        const double d2 = glm::dot(r, r);
        if (d2 > mBeta * mBeta * node.radius * node.radius) {
            const double d = std::sqrt(d2), inv3 = 1.0 / (d2 * d), inv5 = inv3 / d2;
            const auto& m = node.moment;
            const double trace = m[0] + m[4] + m[8];
            double rMr = 0.0;
            for (int i = 0; i < 3; ++i)
                for (int j = 0; j < 3; ++j) rMr += r[i] * m[std::size_t(3 * i + j)] * r[j];
            sum += (glm::dot(r, node.normalSum) + trace) * inv3 - 3.0 * rMr * inv5;
            continue;
        }
        if (node.count > 0) {
            double exact = 0.0;
            for (std::uint32_t t = node.first; t < node.first + node.count; ++t) {
                const auto& tri = mTriangles[t];
                const SolidAngleArgs s =
                    solidAngleArgs(mPoints[tri[0]] - p, mPoints[tri[1]] - p, mPoints[tri[2]] - p);
                exact += 2.0 * fastAtan2(s.y, s.x);
            }
            sum += exact;
            continue;
        }
        stack[top++] = node.left;
        stack[top++] = node.right;
    }
    return sum / kFourPi;
}

double WindingNumbers::gradientBound(const Box& box, double cap) const {
    constexpr double kInf = std::numeric_limits<double>::infinity();
    if (mNodes.empty()) return 0.0;
    double bound = 0.0;
    std::uint32_t stack[64];
    int top = 0;
    stack[top++] = 0;
    while (top > 0) {
        const Node& node = mNodes[stack[--top]];
        const double d = boxDistance(box, node.box);
        const bool leaf = node.count > 0;
        if (!(d > 0.0)) {
            if (leaf) return kInf; // the box touches this leaf's bounding box
            stack[top++] = node.left;
            stack[top++] = node.right;
            continue;
        }
        // Every triangle of the cluster is at least d away. A cluster far compared with its size
        // takes its whole area at that distance; a near one is split, down to its leaves.
        if (leaf || glm::length(node.box.size()) <= d) {
            bound += node.area / (kTwoPi * d * d * d);
        } else {
            stack[top++] = node.left;
            stack[top++] = node.right;
        }
        if (bound > cap) return kInf;
    }
    return bound;
}

} // namespace adf
