#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace adf::render {

/// @brief A rendered frame with its arbitrary output values (AOVs), row 0 at the top.
///
/// Every array holds width * height entries (normal: 3 per pixel), pixel (x, y) at y * width + x.
/// A pixel whose ray misses the surface has colour (0, 0, 0, 0) (or the iteration heat map in
/// ColorMode::Iterations, with alpha 255), depth +infinity, normal (0, 0, 0), level -1.
struct Image {
    int width = 0, height = 0;
    std::vector<std::uint8_t> rgba;       ///< colour, 8 bits a channel, straight alpha
    std::vector<float> depth;             ///< distance along the ray from the eye, world units
    std::vector<float> normal;            ///< shading normal, world space, unit length (xyz)
    std::vector<std::int32_t> level;      ///< octree level of the hit cell, -1 = miss
    std::vector<std::int32_t> iterations; ///< sphere-tracing iterations spent by the ray

    /// Allocate every array for @p w x @p h pixels, cleared to the miss values.
    void resize(int w, int h);
    /// Size every array for @p w x @p h pixels, keeping what is there (no allocation when the
    /// size is already that): for a renderer that writes every pixel.
    void reshape(int w, int h);
    [[nodiscard]] std::size_t pixelCount() const {
        return std::size_t(width) * std::size_t(height);
    }
    [[nodiscard]] bool isHit(std::size_t i) const { return level[i] >= 0; }
};

/// @brief Write the colour of @p image as an 8-bit RGBA PNG, atomically.
/// @throw IoError if the file cannot be written; InputError if the image is empty
void writePng(const Image& image, const std::string& path);

/// @brief Write @p rgba (width * height * 4 bytes, row 0 at the top) as an RGBA PNG, atomically.
void writePng(const std::vector<std::uint8_t>& rgba, int width, int height,
              const std::string& path);

/// @brief Read a PNG into 8-bit RGBA (row 0 at the top); only the colour is filled.
/// @throw IoError if the file cannot be read or decoded
[[nodiscard]] Image readPng(const std::string& path);

} // namespace adf::render
