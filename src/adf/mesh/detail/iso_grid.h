#pragma once

/// @file iso_grid.h
/// @brief The finest lattice under an ADF, sampled only near one iso-surface, cut into Kuhn's six
/// tetrahedra per cube, and the lattice edges the iso-surface crosses (contour.cpp's input).

#include <adf/pack/packed_adf.h>

#include <array>
#include <cstdint>
#include <vector>

namespace adf::detail {

/// Tetrahedra per lattice cube (Kuhn's triangulation around the cube's main diagonal).
constexpr int kTetsPerCube = 6;
/// Most tetrahedra around one lattice edge.
constexpr int kMaxRing = 8;
/// Marks "no such cube / tet / cluster" in the index arrays.
constexpr std::uint32_t kNone = 0xffffffffu;

/// @brief The lattice's cubes that have corners on both sides of the iso-surface.
struct IsoGrid {
    Frame frame;
    int level = 0;        ///< the lattice has 2^level cubes along each axis of the domain
    std::uint32_t n = 0;  ///< 2^level
    double spacing = 0.0; ///< world units
    double isovalue = 0.0;
    std::vector<std::uint64_t> cubeKeys;             ///< sorted: cubeKey of each crossed cube
    std::vector<std::array<float, 8>> cubeValues;    ///< its corners' values (dx | dy<<1 | dz<<2)
    std::vector<std::array<std::uint32_t, 3>> cubes; ///< its integer coordinates

    [[nodiscard]] std::uint64_t cubeKey(std::uint32_t i, std::uint32_t j, std::uint32_t k) const {
        return (std::uint64_t(k) * n + j) * n + i;
    }
    /// Index of crossed cube (i, j, k), or kNone.
    [[nodiscard]] std::uint32_t findCube(std::uint32_t i, std::uint32_t j, std::uint32_t k) const;
    /// Open addressing of cubeKeys (a power of two slots, at most half full): cube indices, kNone
    /// where empty. Made by indexCubes().
    std::vector<std::uint32_t> cubeTable;
    void indexCubes();
    [[nodiscard]] Vec3 nodePosition(std::uint32_t i, std::uint32_t j, std::uint32_t k) const {
        return frame.origin + spacing * Vec3(double(i), double(j), double(k));
    }
};

/// @brief Sample @p adf on its lattice of 2^@p level cubes a side near the iso-surface @p isovalue
/// (8^3-cube blocks far from it are decided by one query, see iso_grid.cpp) and keep the cubes it
/// crosses. A node is inside when its value is below @p isovalue.
/// @throw InputError if the inside reaches the domain's boundary (the iso-surface is not closed
/// inside the domain) or nothing is inside
[[nodiscard]] IsoGrid sampleIsoGrid(const Adf& adf, double isovalue, int level);

/// @brief A lattice edge whose two nodes lie on either side of the iso-surface.
struct Crossing {
    std::uint32_t cube = 0;     ///< the crossed cube whose corner 0 the edge starts from
    std::uint8_t direction = 0; ///< the edge's end: corner `direction` (1..7) of that cube
    bool startInside = false;   ///< the start node is inside
    std::uint8_t ringSize = 0;  ///< tets around the edge
    /// The tets around the edge (cube index * kTetsPerCube + tet), counter-clockwise seen from
    /// the edge's end (right-handed about start -> end).
    std::uint32_t ring[kMaxRing] = {};
    Vec3 point{0.0};      ///< where the reconstruction crosses the isovalue on the edge
    Vec3 normal{0.0};     ///< unit gradient there (the edge's outward direction if it has none)
    float residual = 0.f; ///< |value - isovalue| at point (above zero where it jumps across)
    float weight = 1.f;   ///< trust in normal, (0, 1]: low where |gradient| is far from 1
};

/// @brief Every lattice edge of @p grid's Kuhn triangulation that the iso-surface crosses, with
/// the crossing point found on it by regula falsi on the ADF's queries and the gradient there.
[[nodiscard]] std::vector<Crossing> findCrossings(const Adf& adf, const IsoGrid& grid);

/// @brief Whether tet @p tet (0..5) of a cube whose inside corners are @p insideMask has corners
/// on both sides (a piece of the surface).
[[nodiscard]] bool tetIsCrossed(int tet, unsigned insideMask);

} // namespace adf::detail
