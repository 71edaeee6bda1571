#pragma once

#include <adf/trace/image.h>

#include <string>
#include <vector>

namespace adf::openexr {

/// @brief Write @p image as an OpenEXR file, atomically (temporary file, then rename).
///
/// Channels (scanline, ZIP compression):
/// - R, G, B, A: HALF, the colour in [0, 1] (the 8-bit colour / 255, straight alpha);
/// - Z: FLOAT, distance along the ray from the eye in world units, +infinity where the ray missed;
/// - N.X, N.Y, N.Z: FLOAT, the world-space shading normal (0 where the ray missed);
/// - level: FLOAT, the octree level of the hit cell (-1 where the ray missed);
/// - iterations: FLOAT, the sphere-tracing iterations the ray spent.
/// @throw InputError if the image is empty; IoError if the file cannot be written
void writeExr(const render::Image& image, const std::string& path);

/// @brief Read an EXR written by writeExr back into an Image (colour rounded to 8 bits).
/// @throw IoError if it cannot be read; FormatError if a channel of writeExr is missing
[[nodiscard]] render::Image readExr(const std::string& path);

/// @brief The channel names of an EXR file, sorted as the file lists them.
/// @throw IoError if it cannot be read
[[nodiscard]] std::vector<std::string> exrChannels(const std::string& path);

} // namespace adf::openexr
