#pragma once

// What the .adf codec's two files share: the bounded reader, the cell-table lookups, and the
// decoders of format versions 1 and 2 (legacy_format.cpp), which adf_file.cpp calls where an old
// file differs from the current layout.

#include <adf/core/error.h>
#include <adf/pack/packed_adf.h>
#include <adf/pack/perfect_hash.h>

#include <adf/gpu/hash.h>
#include <adf/gpu/layout.h>

#include <array>
#include <cstdint>
#include <cstring>
#include <string>
#include <type_traits>
#include <vector>

namespace adf::detail {

/// The longest string a section may hold.
constexpr std::uint32_t kMaxString = 1u << 20;

/// Reads fixed-width little-endian values from one section; every read is bounds-checked and a
/// failure throws FormatError prefixed with where the section is.
class Reader {
public:
    Reader(const std::uint8_t* data, std::size_t size, std::string where)
        : mData(data), mSize(size), mWhere(std::move(where)) {}

    template <typename T> T get() {
        static_assert(std::is_trivially_copyable_v<T>);
        need(sizeof(T));
        T v;
        std::memcpy(&v, mData + mPos, sizeof(T));
        mPos += sizeof(T);
        return v;
    }
    std::string getString() {
        const auto n = get<std::uint32_t>();
        if (n > kMaxString) fail("a string of " + std::to_string(n) + " bytes");
        need(n);
        std::string s(reinterpret_cast<const char*>(mData + mPos), n);
        mPos += n;
        return s;
    }
    template <typename T> std::vector<T> getArray(std::uint64_t count) {
        if (count > (mSize - mPos) / sizeof(T)) fail("an array longer than the section");
        std::vector<T> v(static_cast<std::size_t>(count));
        std::memcpy(v.data(), mData + mPos, std::size_t(count) * sizeof(T));
        mPos += std::size_t(count) * sizeof(T);
        return v;
    }
    [[nodiscard]] std::size_t remaining() const { return mSize - mPos; }
    void expectEnd() const {
        if (mPos != mSize) fail(std::to_string(mSize - mPos) + " unexpected trailing bytes");
    }
    [[noreturn]] void fail(const std::string& what) const {
        throw FormatError(mWhere + ": " + what);
    }

private:
    void need(std::size_t n) const {
        if (n > mSize - mPos) fail("truncated");
    }
    const std::uint8_t* mData;
    std::size_t mSize;
    std::size_t mPos = 0;
    std::string mWhere;
};

/// The slot of @p key in the cell table @p view (Adf::hashView), if a slot holds it.
inline bool findSlot(const gpu::AdfHashView& view, std::uint64_t key, std::uint32_t& slot) {
    const auto lo = std::uint32_t(key), hi = std::uint32_t(key >> 32);
    slot = gpu::adf_hashSlot(view, lo, hi);
    return view.cells[slot].keyLo == lo && view.cells[slot].keyHi == hi;
}

/// The key of child @p octant of the cell of key components @p k (k = 2^l + c: the child's is
/// 2k + its octant bit, paper eq. 1).
inline std::uint64_t childKey(const std::array<std::uint32_t, 3>& k, std::uint32_t octant) {
    return cellKey(2 * k[0] + (octant & 1u), 2 * k[1] + ((octant >> 1) & 1u),
                   2 * k[2] + ((octant >> 2) & 1u));
}

/// Versions 1 and 2: META's source after the description and the file (a grid name, the voxel
/// size, the extension record and OpenVDB's index-to-world matrix) into @p source, the first
/// three as the "openvdb" provenance record.
void decodeLegacySource(Reader& r, SourceInfo& source, std::uint32_t version);

/// Versions 1 and 2: @p texels RGB10_A2 normals, re-encoded in the octahedral form of layout.h.
[[nodiscard]] std::vector<std::uint16_t> decodeLegacyNormals(Reader& r, std::uint64_t texels);

/// Versions 1 and 2: the cell table of @p a (one slot a cell) checked as it was, then replaced by
/// the current one (one slot per cell that has children), hashed anew. @p name is the file's,
/// for messages. @throw FormatError if the old table is inconsistent
void convertLegacyCellTable(Adf& a, const std::string& name);

} // namespace adf::detail
