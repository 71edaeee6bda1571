#pragma once

#include <cstdint>
#include <string>

namespace adf {

/// @brief Bytes of physical memory this process could still allocate without swapping (Linux:
/// MemAvailable of /proc/meminfo; elsewhere free physical pages), or 0 when unknown. Used to
/// refuse work that will not fit before it starts, with the estimate in the message.
[[nodiscard]] std::uint64_t availableMemoryBytes();

/// @brief "1.23 GiB" (or MiB, KiB, bytes) for messages.
[[nodiscard]] std::string formatBytes(double bytes);

} // namespace adf
