// Frame patterns, ranges, plans and the default number of frames at once
// (src/adf/io/frame_sequence.h), on files in a fresh temporary folder.

#include <adf/core/error.h>
#include <adf/io/frame_sequence.h>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <string>
#include <unistd.h>
#include <vector>

namespace fs = std::filesystem;
using adf::FramePattern;
using adf::InputError;
using ::testing::ElementsAre;
using ::testing::HasSubstr;

namespace {

/// A fresh folder under the system's temporary folder, removed afterwards.
class FrameFiles : public ::testing::Test {
protected:
    void SetUp() override {
        mDir = fs::temp_directory_path() /
               ("adf-frames-" + std::to_string(::getpid()) + "-" +
                ::testing::UnitTest::GetInstance()->current_test_info()->name());
        fs::remove_all(mDir);
        fs::create_directories(mDir);
    }
    void TearDown() override { fs::remove_all(mDir); }
    std::string at(const std::string& name) const { return (mDir / name).string(); }
    void touch(const std::string& name) const { std::ofstream(at(name)) << "x"; }
    fs::path mDir;
};

std::string pathOf(const std::string& pattern, std::int64_t frame) {
    return FramePattern::parse(pattern)->path(frame);
}

template <class F> std::string messageOf(F&& f) {
    try {
        f();
    } catch (const InputError& e) {
        return e.what();
    }
    return "(no InputError)";
}

} // namespace

TEST(FramePattern, EveryTokenStyleWritesTheFrame) {
    EXPECT_EQ(pathOf("fluid.####.vdb", 7), "fluid.0007.vdb");
    EXPECT_EQ(pathOf("fluid.#.vdb", 7), "fluid.7.vdb");
    EXPECT_EQ(pathOf("fluid.%04d.vdb", 7), "fluid.0007.vdb");
    EXPECT_EQ(pathOf("fluid.%d.vdb", 7), "fluid.7.vdb");
    EXPECT_EQ(pathOf("fluid.$F4.vdb", 7), "fluid.0007.vdb");
    EXPECT_EQ(pathOf("fluid.$F.vdb", 7), "fluid.7.vdb");
    EXPECT_EQ(pathOf("fluid.${F4}.vdb", 7), "fluid.0007.vdb");
    EXPECT_EQ(pathOf("fluid_${F}.vdb", 7), "fluid_7.vdb");
    EXPECT_EQ(pathOf("cache/v2/fluid$F3", 42), "cache/v2/fluid042");
    // Wider than the padding: written in full, never cut.
    EXPECT_EQ(pathOf("f.##.vdb", 12345), "f.12345.vdb");
    // printf's %% is a percent sign in a printf pattern; a lone % is literal elsewhere.
    EXPECT_EQ(pathOf("100%%_%03d.png", 5), "100%_005.png");
    EXPECT_EQ(pathOf("50%.####.png", 5), "50%.0005.png");
    EXPECT_EQ(FramePattern::parse("fluid.$F4.vdb")->token(), "$F4");
    EXPECT_EQ(FramePattern::parse("fluid.$F4.vdb")->padding(), 4);
}

TEST(FramePattern, PathsWithoutATokenAreNoPattern) {
    EXPECT_FALSE(FramePattern::parse("fluid.vdb"));
    EXPECT_FALSE(FramePattern::parse("$FPS/$HIP.vdb")); // other variables stay as written
    EXPECT_FALSE(FramePattern::parse("100%%.vdb"));
    EXPECT_FALSE(FramePattern::parse("a%s.vdb"));
}

TEST(FramePattern, MalformedPatternsAreRefusedWithTheirToken) {
    EXPECT_THAT(messageOf([] { (void)FramePattern::parse("a.####.$F4.vdb"); }),
                HasSubstr("holds 2 frame tokens ('####', '$F4')"));
    EXPECT_THAT(messageOf([] { (void)FramePattern::parse("shot_####/fluid.vdb"); }),
                HasSubstr("'####' is in a folder name"));
    EXPECT_THAT(messageOf([] { (void)FramePattern::parse("a.%4d.vdb"); }),
                HasSubstr("'%4d' pads with spaces"));
    EXPECT_THAT(messageOf([] { (void)FramePattern::parse("a.%0123d.vdb"); }),
                HasSubstr("'%0123d'"));
}

TEST(FramePattern, MatchIsTheInverseOfPath) {
    const auto p = *FramePattern::parse("dir/fluid.####.vdb");
    EXPECT_EQ(p.match("fluid.0007.vdb"), 7);
    EXPECT_EQ(p.match("fluid.12345.vdb"), 12345);
    EXPECT_FALSE(p.match("fluid.007.vdb"));   // too few digits: not what path(7) writes
    EXPECT_FALSE(p.match("fluid.00007.vdb")); // a leading zero beyond the padding
    EXPECT_FALSE(p.match("fluid.00a7.vdb"));
    EXPECT_FALSE(p.match("fluid..vdb"));
    EXPECT_FALSE(p.match("fluid.0007.vdb.tmp-1-2")); // an atomic write's temporary file
    const auto q = *FramePattern::parse("f$F.vdb");
    EXPECT_EQ(q.match("f0.vdb"), 0);
    EXPECT_EQ(q.match("f10.vdb"), 10);
    EXPECT_FALSE(q.match("f010.vdb"));
    for (std::int64_t f : {0, 1, 9, 10, 999, 1000, 123456789})
        EXPECT_EQ(p.match(fs::path(p.path(f)).filename().string()), f) << "frame " << f;
}

TEST(FrameRange, RangesStepsAndLists) {
    EXPECT_THAT(adf::parseFrameRange("7"), ElementsAre(7));
    EXPECT_THAT(adf::parseFrameRange("1-4"), ElementsAre(1, 2, 3, 4));
    EXPECT_THAT(adf::parseFrameRange("1-9x3"), ElementsAre(1, 4, 7));
    EXPECT_THAT(adf::parseFrameRange("10-12,1,3-4,11"), ElementsAre(1, 3, 4, 10, 11, 12));
    EXPECT_EQ(adf::parseFrameRange("1-240").size(), 240u);
}

TEST(FrameRange, BadRangesAreRefusedNamingTheRange) {
    for (const char* bad :
         {"", "5-1", "1-10x0", "a-b", "1-", "-3", "1,,2", "3x2", "1-9x", "1.5", "0-2000000"})
        EXPECT_THAT(messageOf([&] { (void)adf::parseFrameRange(bad); }),
                    HasSubstr(std::string("frame range '") + bad + "'"))
            << "'" << bad << "'";
}

TEST_F(FrameFiles, GlobFindsTheFramesOfThePatternOnly) {
    for (const char* name : {"f.0001.vdb", "f.0003.vdb", "f.0010.vdb", "f.003.vdb", "f.0002.adf",
                             "g.0004.vdb", "f.0005.vdb.tmp-12-0"})
        touch(name);
    fs::create_directory(at("f.0006.vdb")); // a folder is no frame
    EXPECT_THAT(FramePattern::parse(at("f.####.vdb"))->existingFrames(), ElementsAre(1, 3, 10));
    EXPECT_THAT(FramePattern::parse(at("f.%03d.vdb"))->existingFrames(), ElementsAre(3));
}

TEST_F(FrameFiles, PlanPairsInputsWithOutputs) {
    touch("in.0001.vdb");
    touch("in.0002.vdb");
    const auto plan = adf::planFrames(at("in.####.vdb"), at("out.$F.adf"));
    ASSERT_EQ(plan.size(), 2u);
    EXPECT_EQ(plan[1].frame, 2);
    EXPECT_EQ(plan[1].input, at("in.0002.vdb"));
    EXPECT_EQ(plan[1].output, at("out.2.adf"));
    EXPECT_FALSE(plan[1].upToDate);
    // Frames given are planned even where no input exists (that frame fails on its own).
    const auto given =
        adf::planFrames(at("in.####.vdb"), at("out.####.adf"), std::vector<std::int64_t>{2, 5});
    ASSERT_EQ(given.size(), 2u);
    EXPECT_EQ(given[1].input, at("in.0005.vdb"));
}

TEST_F(FrameFiles, UpToDateFollowsTheFileTimes) {
    touch("in.0001.vdb");
    touch("out.0001.adf");
    const auto now = fs::file_time_type::clock::now();
    fs::last_write_time(at("in.0001.vdb"), now - std::chrono::hours(1));
    fs::last_write_time(at("out.0001.adf"), now);
    EXPECT_TRUE(adf::planFrames(at("in.####.vdb"), at("out.####.adf"))[0].upToDate);
    fs::last_write_time(at("out.0001.adf"), now - std::chrono::hours(2)); // input now newer
    EXPECT_FALSE(adf::planFrames(at("in.####.vdb"), at("out.####.adf"))[0].upToDate);
    EXPECT_FALSE(adf::isUpToDate(at("in.0001.vdb"), at("missing.adf")));
}

TEST_F(FrameFiles, PlansThatWouldOverwriteAnInputAreRefused) {
    touch("in.0001.vdb");
    touch("in.0002.vdb");
    EXPECT_THAT(messageOf([&] { (void)adf::planFrames(at("in.####.vdb"), at("in.%04d.vdb")); }),
                HasSubstr("names the input files"));
    // Frame 1's output is frame 2's input.
    EXPECT_THAT(messageOf([&] {
                    (void)adf::planFrames(at("in.####.vdb"), at("in.000$F.vdb"),
                                          std::vector<std::int64_t>{1, 2});
                }),
                HasSubstr("is one of the input files"));
    fs::create_symlink(at("in.0001.vdb"), at("link.0001.vdb"));
    EXPECT_THAT(messageOf([&] { (void)adf::planFrames(at("in.####.vdb"), at("link.####.vdb")); }),
                HasSubstr("'" + at("link.0001.vdb") + "' is one of the input files"));
    EXPECT_THAT(messageOf([&] { (void)adf::planFrames(at("in.####.vdb"), at("out.adf")); }),
                HasSubstr("holds no frame token, but the input"));
    EXPECT_THAT(messageOf([&] { (void)adf::planFrames(at("none.####.vdb"), at("o.####.adf")); }),
                HasSubstr("no file matches the frame pattern"));
    EXPECT_THAT(messageOf([&] { (void)adf::planFrames(at("in.vdb"), at("o.####.adf")); }),
                HasSubstr("holds no frame token"));
}

TEST_F(FrameFiles, AnExistingFileWithAHashIsNoPattern) {
    touch("take#2.vdb");
    EXPECT_FALSE(adf::isFramePattern(at("take#2.vdb")));
    EXPECT_TRUE(adf::isFramePattern(at("take#3.vdb")));
}

TEST(FrameJobs, CoresFramesAndMemoryBoundTheJobs) {
    const double gib = 1024.0 * 1024 * 1024;
    EXPECT_EQ(adf::chooseFrameJobs(16, 240, 1e6, 8, 0), 16);     // memory unknown: the cores
    EXPECT_EQ(adf::chooseFrameJobs(16, 3, 1e6, 8, 64 * gib), 3); // fewer frames than cores
    EXPECT_EQ(adf::chooseFrameJobs(16, 240, 0.5 * gib, 8, 20 * gib), 3); // 4.25 GiB each, 16 free
    EXPECT_EQ(adf::chooseFrameJobs(16, 240, 8 * gib, 8, 20 * gib), 1);   // never below 1
    EXPECT_EQ(adf::chooseFrameJobs(0, 0, 0, 8, 0), 1);
}
