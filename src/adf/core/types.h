#pragma once

#include <glm/vec3.hpp>

#include <cstdint>

namespace adf {

using Vec3 = glm::dvec3;

/// @brief An axis-aligned box in world units.
struct Box {
    Vec3 min{0.0};
    Vec3 max{0.0};

    [[nodiscard]] Vec3 size() const { return max - min; }
    [[nodiscard]] Vec3 center() const { return 0.5 * (min + max); }
    [[nodiscard]] bool isEmpty() const {
        return !(min.x < max.x && min.y < max.y && min.z < max.z);
    }
    [[nodiscard]] bool contains(const Vec3& p) const {
        return p.x >= min.x && p.y >= min.y && p.z >= min.z && p.x <= max.x && p.y <= max.y &&
               p.z <= max.z;
    }
};

/// @brief The ADF's cubic domain: the root cell spans [origin, origin + size]^3 in world units.
struct Frame {
    Vec3 origin{0.0};
    double size = 1.0;

    [[nodiscard]] Vec3 toUnit(const Vec3& world) const { return (world - origin) / size; }
    [[nodiscard]] Vec3 toWorld(const Vec3& unit) const { return origin + unit * size; }
    [[nodiscard]] Box box() const { return {origin, origin + Vec3(size)}; }
    /// Edge length of a level-@p level cell in world units.
    [[nodiscard]] double cellSize(int level) const {
        return size / double(std::uint64_t(1) << level);
    }
};

/// @brief A cell of the octree: its level (root = 0) and integer coordinates at that level,
/// each in [0, 2^level).
struct CellCoord {
    std::uint32_t x = 0, y = 0, z = 0;
    int level = 0;

    [[nodiscard]] int octant() const { return int((x & 1u) | ((y & 1u) << 1) | ((z & 1u) << 2)); }
    [[nodiscard]] CellCoord parent() const { return {x >> 1, y >> 1, z >> 1, level - 1}; }
    [[nodiscard]] CellCoord child(int octant) const {
        return {(x << 1) | std::uint32_t(octant & 1), (y << 1) | std::uint32_t((octant >> 1) & 1),
                (z << 1) | std::uint32_t((octant >> 2) & 1), level + 1};
    }
    bool operator==(const CellCoord& o) const {
        return x == o.x && y == o.y && z == o.z && level == o.level;
    }
};

/// @brief Which part of the domain the builder bounds (paper section 2).
enum class Mode : std::uint8_t {
    Complete = 0,   ///< absolute bound everywhere in the domain
    Superficial = 1 ///< absolute bound near the iso-surface, relative bound elsewhere
};

[[nodiscard]] inline const char* modeName(Mode mode) {
    return mode == Mode::Complete ? "complete" : "superficial";
}

} // namespace adf
