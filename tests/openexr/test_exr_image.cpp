// EXR output of renders: every AOV is a channel with the documented name, and reads back with
// its values.

#include "render/render_test_util.h"

#include <adf/openexr/exr_image.h>
#include <adf/trace/camera.h>
#include <adf/trace/cpu_tracer.h>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>

using namespace adf;
using namespace adf::render;
using ::testing::UnorderedElementsAre;

TEST(OpenExr, WritesEveryAovAndReadsItBack) {
    std::filesystem::create_directories(ADF_EXR_TEST_DIR);
    const std::string path = std::string(ADF_EXR_TEST_DIR) + "/torus.exr";
    const Adf& adf = test::testAdf(test::Shape::Torus);
    RenderSettings s;
    s.color = ColorMode::Level;
    const Image img = CpuTracer(adf).render(cameraFor(surfaceBox(adf), View::Iso), s, 40, 30);
    openexr::writeExr(img, path);
    EXPECT_THAT(
        openexr::exrChannels(path),
        UnorderedElementsAre("R", "G", "B", "A", "Z", "N.X", "N.Y", "N.Z", "level", "iterations"));
    const Image back = openexr::readExr(path);
    ASSERT_EQ(back.width, 40);
    ASSERT_EQ(back.height, 30);
    std::size_t hits = 0;
    for (std::size_t i = 0; i < img.pixelCount(); ++i) {
        ASSERT_EQ(back.level[i], img.level[i]) << i;
        ASSERT_EQ(back.iterations[i], img.iterations[i]) << i;
        if (std::isinf(img.depth[i]))
            ASSERT_TRUE(std::isinf(back.depth[i])) << i;
        else
            ASSERT_EQ(back.depth[i], img.depth[i]) << i;
        for (int k = 0; k < 3; ++k) ASSERT_EQ(back.normal[3 * i + k], img.normal[3 * i + k]);
        for (int k = 0; k < 4; ++k)
            ASSERT_EQ(back.rgba[4 * i + k], img.rgba[4 * i + k]) << "half keeps 8-bit colour";
        hits += img.isHit(i);
    }
    EXPECT_GT(hits, 100u);
}

TEST(OpenExr, BadPathsAreIoErrorsAndLeaveNothing) {
    Image img;
    img.resize(4, 4);
    EXPECT_THROW(openexr::writeExr(img, "/nonexistent-folder/x.exr"), IoError);
    EXPECT_THROW((void)openexr::readExr("/nonexistent-folder/x.exr"), IoError);
    Image empty;
    EXPECT_THROW(openexr::writeExr(empty, std::string(ADF_EXR_TEST_DIR) + "/e.exr"), InputError);
}
