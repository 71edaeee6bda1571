// Writes the golden sphere of tests/data (see README.md there): a complete ADF of the analytic
// unit sphere at max depth 3, with zeroed timings so the bytes depend on nothing but the code.
// It compiles against the core of every format version (the extension record only exists from
// commit 268ca68 on, hence ADF_GOLDEN_EXTENSION).
//
// Usage: make_golden_adf OUT.adf [codes|field]
//
// With `codes` (format 5 on, ADF_GOLDEN_VOXEL_BITS): the complete sphere at max error 0.02 and
// max depth 5 instead, whose leaves all meet the bound, so that its voxels are stored as codes.
// With `field` (format 6 on, ADF_GOLDEN_NORMAL_SOURCE): that sphere without a normal texture.

#include <adf/adf.h>

#include <cstdio>
#include <exception>
#include <string>

int main(int argc, char** argv) {
    const std::string kind = argc == 3 ? argv[2] : "";
    const bool distanceOnly = kind == "field";
    const bool codes = kind == "codes" || distanceOnly;
    if (argc != 2 && !codes) {
        std::fprintf(stderr, "usage: make_golden_adf OUT.adf [codes|field]\n");
        return 1;
    }
    try {
        const auto field = adf::makeShape("sphere");
        adf::BuildOptions options;
        options.mode = adf::Mode::Complete;
        options.maxError = 0.01;
        options.maxDepth = 3;
        if (codes) {
#ifdef ADF_GOLDEN_VOXEL_BITS
            options.maxError = 0.02;
            options.maxDepth = 5;
#else
            std::fprintf(stderr, "make_golden_adf: this core stores no voxel codes\n");
            return 1;
#endif
        }
#ifdef ADF_GOLDEN_NORMAL_SOURCE
        adf::PackOptions pack;
        if (distanceOnly) pack.normals = adf::NormalSource::Field;
        adf::Adf a = adf::buildAdf(*field, options, {}, pack);
#else
        if (distanceOnly) {
            std::fprintf(stderr, "make_golden_adf: this core always stores normals\n");
            return 1;
        }
        adf::Adf a = adf::buildAdf(*field, options);
#endif
        a.timings = adf::BuildTimings{};
        a.source.voxelSize = 0.125;
        // The record the OpenVDB plugin writes (plugins/openvdb/include/adf/openvdb/provenance.h),
        // which versions 1 and 2 held as core fields.
        a.source.provenance.kind = "openvdb";
        a.source.provenance.set("grid", "golden");
#ifdef ADF_GOLDEN_EXTENSION
        a.source.provenance.set("extension", "fast-sweeping:4");
#endif
        adf::saveAdf(a, argv[1]);
    } catch (const std::exception& e) {
        std::fprintf(stderr, "make_golden_adf: error: %s\n", e.what());
        return 3;
    }
    return 0;
}
