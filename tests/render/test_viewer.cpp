// The viewer starts under Xvfb, draws frames, and its screenshot (taken from the window's back
// buffer, without the controls) matches the offscreen render of the same view.

#include "render_test_util.h"

#include <adf/gl/gl_context.h>
#include <adf/gl/gl_renderer.h>
#include <adf/trace/camera.h>

#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>

using namespace adf;
using namespace adf::render;

TEST(Viewer, ScreenshotUnderXvfbMatchesTheOffscreenRender) {
    ::setenv("LP_NUM_THREADS", "2", 0); // for the viewer (inherited) and this test's context
    const std::string dir = std::string(ADF_TEST_OUTPUT_DIR) + "/viewer";
    std::filesystem::create_directories(dir);
    const Adf& adf = test::testAdf(test::Shape::Torus);
    const std::string file = dir + "/torus.adf", shot = dir + "/screenshot.png";
    saveAdf(adf, file);
    std::filesystem::remove(shot);
    const std::string cmd = "xvfb-run -a -s '-screen 0 1280x800x24' '" ADF_VIEW_EXE "' '" + file +
                            "' --width 200 --height 160 --view iso --color level --screenshot '" +
                            shot + "' --frames 3 > '" + dir + "/log.txt' 2>&1";
    const int rc = std::system(cmd.c_str());
    ASSERT_EQ(rc, 0) << cmd << " failed; see " << dir << "/log.txt";
    const Image got = readPng(shot);
    ASSERT_EQ(got.width, 200);
    ASSERT_EQ(got.height, 160);

    OffscreenContext context;
    GlRenderer renderer(adf);
    RenderSettings s;
    s.color = ColorMode::Level;
    Image want = renderer.render(cameraFor(surfaceBox(adf), View::Iso, 200.0 / 160.0), s, 200, 160);
    // The window has no alpha: compare over black, opaque.
    for (std::size_t i = 0; i < want.pixelCount(); ++i) want.rgba[4 * i + 3] = 255;
    Image gotOpaque = got;
    for (std::size_t i = 0; i < got.pixelCount(); ++i) gotOpaque.rgba[4 * i + 3] = 255;
    const test::ImageDiff d = test::compareRgba(gotOpaque.rgba, want.rgba, 2);
    EXPECT_GE(d.withinFraction, 0.995);
    EXPECT_LE(d.maxDiff, 32);
    std::size_t hits = 0;
    for (std::size_t i = 0; i < want.pixelCount(); ++i) hits += want.isHit(i);
    EXPECT_GT(hits, want.pixelCount() / 10);
}
