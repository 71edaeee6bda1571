// libFuzzer harness of the .adf decoder: any bytes must decode or throw FormatError. Random
// mutations rarely keep the checksums right, so each input is also decoded with its checksums
// recomputed (the layout of encodeAdf, adf_file.h): that reaches the section decoders behind them.

#include <adf/core/error.h>
#include <adf/io/adf_file.h>

#include <cstddef>
#include <cstdint>
#include <cstring>
#include <vector>

namespace {

constexpr std::size_t kHeaderBytes = 24; // magic, version, endian, section count, table CRC
constexpr std::size_t kEntryBytes = 24;  // tag, payload CRC, u64 offset, u64 size

template <typename T> T get(const std::vector<std::uint8_t>& b, std::size_t at) {
    T v;
    std::memcpy(&v, b.data() + at, sizeof(T));
    return v;
}

template <typename T> void put(std::vector<std::uint8_t>& b, std::size_t at, T v) {
    std::memcpy(b.data() + at, &v, sizeof(T));
}

/// @p bytes with every checksum that lies within them recomputed; false if there are none.
bool fixChecksums(std::vector<std::uint8_t>& b) {
    if (b.size() < kHeaderBytes) return false;
    const std::uint64_t count = get<std::uint32_t>(b, 16);
    if (count > (b.size() - kHeaderBytes) / kEntryBytes) return false;
    for (std::uint64_t i = 0; i < count; ++i) {
        const std::size_t e = kHeaderBytes + kEntryBytes * std::size_t(i);
        const auto offset = get<std::uint64_t>(b, e + 8);
        const auto size = get<std::uint64_t>(b, e + 16);
        if (offset <= b.size() && size <= b.size() - offset)
            put(b, e + 4, adf::crc32(b.data() + offset, std::size_t(size)));
    }
    put(b, 20, adf::crc32(b.data() + kHeaderBytes, kEntryBytes * std::size_t(count)));
    return true;
}

void decode(const std::vector<std::uint8_t>& bytes) {
    try {
        const adf::Adf adf = adf::decodeAdf(bytes, "fuzz.adf");
        // What decodes must encode again (the writer trusts what the decoder validated).
        (void)adf::encodeAdf(adf);
    } catch (const adf::FormatError&) {
    }
}

} // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    std::vector<std::uint8_t> bytes(data, data + size);
    decode(bytes);
    if (fixChecksums(bytes)) decode(bytes);
    return 0;
}
