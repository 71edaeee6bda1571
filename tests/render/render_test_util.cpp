#include "render_test_util.h"

#include <adf/trace/trace_setup.h>

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

namespace adf::test {

bool updateGolden() {
    if (const char* e = std::getenv("ADF_UPDATE_GOLDEN"); e && std::string(e) == "1") return true;
    for (const auto& a : ::testing::internal::GetArgvs())
        if (a == "--update-golden") return true;
    return false;
}

std::string checkGolden(const render::Image& image, const std::string& name) {
    const std::string golden = std::string(ADF_GOLDEN_DIR) + "/" + name + ".png";
    const std::string outDir = ADF_TEST_OUTPUT_DIR;
    std::filesystem::create_directories(outDir);
    if (updateGolden()) {
        render::writePng(image, golden);
        return "";
    }
    if (!std::filesystem::exists(golden))
        return "golden image " + golden + " is missing (run the test with --update-golden)";
    const render::Image want = render::readPng(golden);
    const ImageDiff d = compareRgba(image.rgba, want.rgba, 2);
    const bool sameSize = want.width == image.width && want.height == image.height;
    if (sameSize && d.withinFraction >= 0.995 && d.maxDiff <= 32) return "";
    const std::string actual = outDir + "/" + name + ".actual.png";
    const std::string diff = outDir + "/" + name + ".diff.png";
    render::writePng(image, actual);
    if (sameSize) render::writePng(d.diff, image.width, image.height, diff);
    std::ostringstream os;
    os << "golden " << name << ": " << (sameSize ? "" : "size differs; ")
       << d.withinFraction * 100.0 << "% of pixels within 2/255 (need 99.5%), max difference "
       << d.maxDiff << "/255 (need <= 32); wrote " << actual << " and " << diff;
    return os.str();
}

MorphPixels checkMorphPixels(const render::CpuTracer& tracer, const Adf& a, const Adf& b,
                             const render::Camera& cam, double t, int size,
                             const std::function<double(const Vec3&, double)>& truth, double reach,
                             int steps) {
    render::RenderSettings s;
    s.morphT = t;
    const render::Image img = tracer.render(cam, s, size, size);
    const render::TraceSetup setup =
        render::traceSetup(a, tracer.range(), cam, s, size, size, true, tracer.morph());
    const double slack =
        setup.toleranceUnit * setup.frameSize + std::max(a.bound.absolute, b.bound.absolute) + 1e-9;
    MorphPixels m;
    for (int y = 0; y < size; ++y)
        for (int x = 0; x < size; ++x) {
            const std::size_t i = std::size_t(y) * std::size_t(size) + std::size_t(x);
            const Vec3 dir = glm::normalize(setup.pixelDirection(x, y));
            if (img.isHit(i)) {
                ++m.hits;
                if (std::abs(truth(cam.eye + double(img.depth[i]) * dir, t)) > slack * 1.01)
                    ++m.offSurface;
            } else {
                double deepest = 1e300;
                for (int k = 0; k <= steps; ++k)
                    deepest = std::min(deepest, truth(cam.eye + (reach * k / steps) * dir, t));
                if (deepest < -slack * 1.5 - reach / steps) ++m.crossed;
            }
        }
    return m;
}

} // namespace adf::test
