#pragma once

// The extension of a path as the readers and writers compare it: "Mesh.OFF" is an OFF file.

#include <cctype>
#include <filesystem>
#include <string>

namespace adf {

/// @brief The extension of @p path with its dot, in lower case (".off" for "Mesh.OFF"; "" if
/// none).
[[nodiscard]] inline std::string lowerExtension(const std::string& path) {
    std::string e = std::filesystem::path(path).extension().string();
    for (char& c : e) c = char(std::tolower(static_cast<unsigned char>(c)));
    return e;
}

} // namespace adf
