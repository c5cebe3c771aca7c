// Frame sequences: a line with frame patterns (oiiotool's #, @, %0Nd, shot.1-10#.exr) or --frames runs once per
// frame, each frame independent (the same bytes however the range is split or threaded), a failed frame
// reported without stopping the others, --skipexisting redoing only what is missing or older than its inputs,
// and @FILE values (a focus pull) interpolated per frame.
#include "test_support.h"

#include <gtest/gtest.h>

#include <OpenImageIO/filesystem.h>
#include <nlohmann/json.hpp>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <sstream>

using focus::test::lineCount;
using focus::test::runFocustool;
using focus::test::scratchDir;

namespace {

/// The header's DateTime fixed (else the clock's); with --nosoftwareattrib, no ImageHistory naming each line's
/// own output either: what is left to differ is the pixels.
const std::vector<std::string> kReproducible = {"SOURCE_DATE_EPOCH=0"};

std::string frameName(const std::string& dir, const std::string& stem, int frame)
{
    return OIIO::Strutil::fmt::format("{}/{}.{:04d}.exr", dir, stem, frame);
}

/// dir/in.0001.exr … in.000N.exr: the sample scene seen through a focal length that changes per frame (itself
/// a sequence, with a pull of the focal length).
void writeInputs(const std::string& dir, int frames)
{
    std::ofstream(dir + "/focal.txt") << "1 28\n" << frames << " 50\n";
    const auto r = runFocustool({"--frames", "1-" + std::to_string(frames),
                                 "--samplescene:width=48:height=24:supersample=1:focal=@" + dir + "/focal.txt", "-o",
                                 dir + "/in.#.exr"},
                                kReproducible);
    ASSERT_EQ(r.exitCode, 0) << r.err;
}

const std::string kLens = "--lens:focal=35:fstop=1.4:focus=1.2";

TEST(Sequence, AFrameIsTheSameBytesWholeInChunksOrAloneOnOneOrTwoThreads)
{
    const std::string dir = scratchDir();
    writeInputs(dir, 4);
    auto defocus = [&](const std::string& out, const std::vector<std::string>& extra) {
        std::vector<std::string> args{"--nosoftwareattrib", dir + "/in.#.exr", kLens, "--defocus:psf=blades", "-o",
                                      dir + "/" + out + ".#.exr"};
        args.insert(args.end(), extra.begin(), extra.end());
        const auto r = runFocustool(args, kReproducible);
        EXPECT_EQ(r.exitCode, 0) << out << ": " << r.err;
    };
    defocus("whole", {"--threads", "2"});  // the frames found on disk
    for (int frame = 1; frame <= 4; ++frame)
        defocus("alone", {"--threads", "1", "--frames", std::to_string(frame)});
    defocus("chunk", {"--frames", "1-2"});
    defocus("chunk", {"--frames", "3-4", "--threads", "1"});
    for (int frame = 1; frame <= 4; ++frame) {
        const std::string whole = focus::test::fileContents(frameName(dir, "whole", frame));
        ASSERT_FALSE(whole.empty()) << frame;
        EXPECT_TRUE(whole == focus::test::fileContents(frameName(dir, "alone", frame))) << "frame " << frame << " alone differs";
        EXPECT_TRUE(whole == focus::test::fileContents(frameName(dir, "chunk", frame))) << "frame " << frame << " in a chunk differs";
        if (frame > 1) {
            EXPECT_FALSE(whole == focus::test::fileContents(frameName(dir, "whole", frame - 1))) << "the frames' inputs differ";
        }
    }
}

TEST(Sequence, AFocusPullOverTwentyFourFramesIsLinearBetweenKeysAndHeldBeyond)
{
    const std::string dir = scratchDir();
    std::ofstream(dir + "/focus.txt") << "# frame metres\n1005 2\n1020 5\n";
    std::ofstream(dir + "/fstop.txt") << "1001 2.8\n1024 5.6\n";
    const auto r = runFocustool({"--frames", "1001-1024", "-q",
                                 "--lens:focal=50:fstop=@" + dir + "/fstop.txt:focus=@" + dir + "/focus.txt",
                                 "--lensinfo"});
    ASSERT_EQ(r.exitCode, 0) << r.err;
    std::istringstream lines(r.out);
    std::string line;
    for (int frame = 1001; frame <= 1024; ++frame) {
        ASSERT_TRUE(std::getline(lines, line)) << "no line for frame " << frame;
        const auto j = nlohmann::json::parse(line);
        const double focus_m = frame <= 1005 ? 2.0 : frame >= 1020 ? 5.0 : 2.0 + 3.0 * (frame - 1005) / 15.0;
        EXPECT_NEAR(j.at("focus_distance_mm").get<double>(), 1000.0 * focus_m, 1e-9) << frame;
        EXPECT_NEAR(j.at("fstop").get<double>(), 2.8 + 2.8 * (frame - 1001) / 23.0, 1e-12) << frame;
    }
    EXPECT_FALSE(std::getline(lines, line)) << "more lines than frames";
}

TEST(Sequence, APulledFrameIsTheLineWithTheValueAtThatFrame)
{
    const std::string dir = scratchDir();
    writeInputs(dir, 2);
    std::ofstream(dir + "/focus.txt") << "1001 1\n1021 3\n";  // 2 m at frame 1011
    const std::string lens = "--lens:focal=35:fstop=1.4:focus=";
    auto r = runFocustool({"--nosoftwareattrib", dir + "/in.0001.exr", lens + "@" + dir + "/focus.txt", "--defocus", "-o",
                           dir + "/pulled.#.exr", "--frames", "1011"},
                          kReproducible);
    ASSERT_EQ(r.exitCode, 0) << r.err;
    r = runFocustool({"--nosoftwareattrib", dir + "/in.0001.exr", lens + "2", "--defocus", "-o", dir + "/literal.exr"},
                     kReproducible);
    ASSERT_EQ(r.exitCode, 0) << r.err;
    const std::string pulled = focus::test::fileContents(dir + "/pulled.1011.exr");
    EXPECT_FALSE(pulled.empty());
    EXPECT_TRUE(pulled == focus::test::fileContents(dir + "/literal.exr"));
}

TEST(Sequence, AFailedFrameDoesNotStopTheOthersUnlessFailfast)
{
    const std::string dir = scratchDir();
    writeInputs(dir, 4);
    OIIO::Filesystem::remove(frameName(dir, "in", 2));
    auto r = runFocustool({dir + "/in.1-4#.exr", "-o", dir + "/out.#.exr"});
    EXPECT_EQ(r.exitCode, 1);
    for (int frame : {1, 3, 4})
        EXPECT_TRUE(OIIO::Filesystem::exists(frameName(dir, "out", frame))) << frame;
    EXPECT_NE(r.err.find("frame 2: " + frameName(dir, "in", 2)), std::string::npos) << r.err;
    EXPECT_NE(r.err.find("1 of 4 frames failed: 2\n"), std::string::npos) << r.err;

    r = runFocustool({dir + "/in.1-4#.exr", "-o", dir + "/fast.#.exr", "--failfast"});
    EXPECT_EQ(r.exitCode, 1);
    EXPECT_TRUE(OIIO::Filesystem::exists(frameName(dir, "fast", 1)));
    EXPECT_FALSE(OIIO::Filesystem::exists(frameName(dir, "fast", 3)));
    EXPECT_NE(r.err.find("1 of 4 frames failed: 2; --failfast left 2 not run"), std::string::npos) << r.err;
}

TEST(Sequence, SkipexistingRedoesOnlyFramesMissingOrOlderThanTheirInputs)
{
    namespace fs = std::filesystem;
    const std::string dir = scratchDir();
    writeInputs(dir, 4);
    const std::vector<std::string> job{dir + "/in.#.exr", "-o", dir + "/out.#.exr", "--skipexisting"};
    ASSERT_EQ(runFocustool(job).exitCode, 0);
    const fs::file_time_type firstWrite = fs::last_write_time(frameName(dir, "out", 1));
    OIIO::Filesystem::remove(frameName(dir, "out", 2));
    fs::last_write_time(frameName(dir, "in", 3), fs::file_time_type::clock::now() + std::chrono::hours(1));
    const auto r = runFocustool(job);
    ASSERT_EQ(r.exitCode, 0) << r.err;
    for (int frame : {1, 4})
        EXPECT_NE(r.err.find("frame " + std::to_string(frame) + " skipped"), std::string::npos) << r.err;
    for (int frame : {2, 3})
        EXPECT_NE(r.err.find("frame " + std::to_string(frame) + " done"), std::string::npos) << r.err;
    EXPECT_TRUE(fs::last_write_time(frameName(dir, "out", 1)) == firstWrite) << "frame 1 was written again";
    EXPECT_TRUE(OIIO::Filesystem::exists(frameName(dir, "out", 2)));
}

TEST(Sequence, ProgressIsOneLinePerFrameWithItsSecondsUnlessQuiet)
{
    const std::string dir = scratchDir();
    writeInputs(dir, 3);
    auto r = runFocustool({dir + "/in.#.exr", "-o", dir + "/out.#.exr"});
    ASSERT_EQ(r.exitCode, 0) << r.err;
    EXPECT_EQ(lineCount(r.err), 3) << r.err;
    for (int frame = 1; frame <= 3; ++frame)
        EXPECT_NE(r.err.find("focustool: frame " + std::to_string(frame) + " done in "), std::string::npos) << r.err;
    EXPECT_NE(r.err.find(" s\n"), std::string::npos) << r.err;
    r = runFocustool({dir + "/in.#.exr", "-o", dir + "/quiet.#.exr", "-q"});
    ASSERT_EQ(r.exitCode, 0);
    EXPECT_EQ(r.err, "");
}

TEST(Sequence, OiiotoolsSpellingsOfAPatternNameTheSameFiles)
{
    const std::string dir = scratchDir();
    writeInputs(dir, 2);
    for (const char* input : {"in.@@@@.exr", "in.%04d.exr", "in.1-2#.exr", "in.1,2#.exr"}) {
        const auto r = runFocustool({dir + "/" + input, "-o", dir + "/o.@.exr"});  // o.1.exr, o.2.exr
        EXPECT_EQ(r.exitCode, 0) << input << ": " << r.err;
        EXPECT_TRUE(OIIO::Filesystem::exists(dir + "/o.2.exr")) << input;
        OIIO::Filesystem::remove(dir + "/o.1.exr");
        OIIO::Filesystem::remove(dir + "/o.2.exr");
    }
    const auto r = runFocustool({dir + "/in.####.exr", "--framepadding", "2", "-o", dir + "/p.#.exr"});
    EXPECT_NE(r.exitCode, 0) << "in.##.exr (two digits) names no file";
    ASSERT_EQ(runFocustool({dir + "/in.#.exr", "-o", dir + "/p.%02d.exr"}).exitCode, 0);
    EXPECT_TRUE(OIIO::Filesystem::exists(dir + "/p.02.exr"));
}

TEST(Sequence, ALineWhoseFramesCannotBeToldIsRefusedBeforeAnyFrameRuns)
{
    const std::string dir = scratchDir();
    writeInputs(dir, 2);
    const std::string in = dir + "/in.#.exr";
    const std::vector<std::pair<std::vector<std::string>, std::string>> cases{
        {{"--frames", "1-x", in, "-o", dir + "/a.#.exr"}, "--frames 1-x: '1-x' is not a frame"},
        {{"--samplescene:width=8:height=4", "-o", dir + "/a.#.exr"}, "needs frames"},
        {{"--lensinfo:focal=50:fstop=2:focus=@" + dir + "/pull.txt"}, "needs frames"},
        {{"--frames", "1", "--lensinfo:focal=50:fstop=2:focus=@" + dir + "/pull.txt"}, "pull.txt: no such key file"},
        {{dir + "/in.1-2#.exr", "-o", dir + "/a.1-3#.exr"}, "list different frames"},
        {{dir + "/in.1-2#.exr", "--frames", "2-3", "-o", dir + "/a.#.exr"}, "frame 3 is not among the frames"},
        {{dir + "/none.#.exr", "-o", dir + "/a.#.exr"}, "none.#.exr: no file matches"},
        {{in, "--framepadding", "10", "-o", dir + "/a.#.exr"}, "--framepadding 10 is not"},
    };
    for (const auto& [args, named] : cases) {
        const auto r = runFocustool(args);
        EXPECT_EQ(r.exitCode, 1) << named << ": " << r.err;
        EXPECT_EQ(lineCount(r.err), 1) << r.err;
        EXPECT_NE(r.err.find(named), std::string::npos) << r.err;
    }
    std::vector<std::string> left;
    OIIO::Filesystem::get_directory_entries(dir, left);
    for (const std::string& path : left)
        EXPECT_EQ(OIIO::Filesystem::filename(path).rfind("a.", 0), std::string::npos) << path << " was written";
}

}  // namespace
