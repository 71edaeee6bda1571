#pragma once

#include <stdexcept>
#include <string>

namespace adf {

/// @brief Bad caller input: a parameter out of range, a field with an empty domain, a wrong path.
/// Python sees it as ValueError.
class InputError : public std::invalid_argument {
public:
    using std::invalid_argument::invalid_argument;
};

/// @brief Corrupt, truncated or unsupported bytes (a bad .adf file). Python sees adf.FormatError.
class FormatError : public std::runtime_error {
public:
    using std::runtime_error::runtime_error;
};

/// @brief An OpenGL failure: no context, a shader that does not compile, a texture too large.
class GpuError : public std::runtime_error {
public:
    using std::runtime_error::runtime_error;
};

/// @brief A file that cannot be opened, read or written. Python sees OSError.
class IoError : public std::runtime_error {
public:
    using std::runtime_error::runtime_error;
};

} // namespace adf
