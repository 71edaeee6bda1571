// The content digest: FNV-1a 64 (Fowler, Noll, Vo; http://www.isthe.com/chongo/tech/comp/fnv/)
// over every fact of an ADF except when it was built and where its files were. A byte-wise hash is
// slower than a word-wise one such as xxHash, but it is a one-line definition anyone can
// re-implement to check a digest.

#include <adf/pack/content_digest.h>

#include <adf/detail/meta_fields.h>

#include <cstdio>
#include <type_traits>

namespace adf {

namespace {

static_assert(sizeof(float) == 4 && sizeof(double) == 8, "IEEE floats expected");

/// Feeds values to FNV-1a as the little-endian bytes of a fixed-width type.
class Digest {
public:
    template <typename T> void put(const T& v) {
        static_assert(std::is_trivially_copyable_v<T>);
        mHash = fnv1a64(&v, sizeof(T), mHash);
    }
    void putString(const std::string& s) {
        put(std::uint64_t(s.size()));
        mHash = fnv1a64(s.data(), s.size(), mHash);
    }
    template <typename T> void putArray(const std::vector<T>& v) {
        static_assert(std::is_trivially_copyable_v<T>);
        put(std::uint64_t(v.size()));
        mHash = fnv1a64(v.data(), v.size() * sizeof(T), mHash);
    }
    [[nodiscard]] std::uint64_t value() const { return mHash; }

private:
    std::uint64_t mHash = kFnv1a64Basis;
};

} // namespace

std::uint64_t fnv1a64(const void* data, std::size_t size, std::uint64_t hash) {
    const auto* p = static_cast<const unsigned char*>(data);
    for (std::size_t i = 0; i < size; ++i) hash = (hash ^ p[i]) * 0x100000001B3ull;
    return hash;
}

std::uint64_t contentDigest(const Adf& a) {
    Digest d;
    detail::forEachMetaField(a, [&d](const char*, detail::MetaRole role, const auto& field) {
        if (role == detail::MetaRole::Content) detail::putMetaField(d, field);
    });
    d.put(a.seed0), d.put(a.seed1), d.put(a.rootFlags), d.putArray(a.cells), d.putArray(a.offsets);
    for (auto v : a.blockDim) d.put(v);
    d.put(a.blockCount), d.putArray(a.voxels), d.putArray(a.normals);
    d.put(std::int32_t(a.voxelBits)), d.putArray(a.decode);
    return d.value();
}

std::string digestHex(std::uint64_t digest) {
    char buf[17];
    std::snprintf(buf, sizeof buf, "%016llx", static_cast<unsigned long long>(digest));
    return buf;
}

} // namespace adf
