// The OpenVDB plugin's provenance record (provenance.h). Its kind and keys are also written by the
// core's decoder of format versions 1 and 2 (src/adf/io/legacy_format.cpp, decodeLegacySource),
// which held these fields in the core.

#include <adf/openvdb/provenance.h>

#include <adf/core/error.h>

#include <cmath>

namespace adf::vdb {

namespace {
constexpr const char* kGrid = "grid";
constexpr const char* kIndexToWorld = "index_to_world";
constexpr const char* kExtension = "extension";
constexpr const char* kSign = "sign";
} // namespace

void VdbProvenance::writeTo(SourceInfo& source) const {
    Provenance p;
    p.kind = kKind;
    if (!gridName.empty()) p.set(kGrid, gridName);
    if (indexToWorld) p.setNumbers(kIndexToWorld, indexToWorld->data(), indexToWorld->size());
    if (!extension.empty()) p.set(kExtension, extension);
    if (!sign.empty()) p.set(kSign, sign);
    source.provenance = std::move(p);
}

VdbProvenance VdbProvenance::readFrom(const SourceInfo& source) {
    VdbProvenance out;
    const Provenance& p = source.provenance;
    if (p.kind != kKind) return out;
    if (const std::string* g = p.find(kGrid)) out.gridName = *g;
    if (const std::string* e = p.find(kExtension)) out.extension = *e;
    if (const std::string* s = p.find(kSign)) out.sign = *s;
    if (p.find(kIndexToWorld)) {
        std::array<double, 16> m{};
        bool ok = p.numbers(kIndexToWorld, m.data(), m.size());
        for (double v : m) ok = ok && std::isfinite(v);
        if (!ok)
            throw InputError("the ADF's OpenVDB transform is not 16 finite numbers: '" +
                             *p.find(kIndexToWorld) + "'");
        out.indexToWorld = m;
    }
    return out;
}

} // namespace adf::vdb
