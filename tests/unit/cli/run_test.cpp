// focus::runCommandLine in the caller's process: the built-in commands registered, what they print on the
// caller's streams, and nothing of one call's state seen by the next.
#include "focus/cli/run.h"

#include <gtest/gtest.h>

#include <sstream>

namespace {

struct Result {
    int status = -1;
    std::string out, err;
};

Result call(const std::vector<std::string>& args)
{
    std::ostringstream out, err;
    Result r;
    r.status = focus::runCommandLine(args, out, err);
    r.out = out.str();
    r.err = err.str();
    return r;
}

TEST(RunCommandLine, PrintsOnTheCallersStreams)
{
    const Result lensinfo = call({"--lensinfo:focal=55:fstop=5.6:focus=2000:units=mm"});
    EXPECT_EQ(lensinfo.status, 0) << lensinfo.err;
    EXPECT_NE(lensinfo.out.find("\"hyperfocal_mm\""), std::string::npos) << lensinfo.out;
    EXPECT_EQ(lensinfo.err, "");
    const Result help = call({"--help"});
    EXPECT_EQ(help.status, 0);
    for (const char* command : {"--defocus", "--refocus", "--render", "--vdbdeep", "-o"})
        EXPECT_NE(help.out.find(command), std::string::npos) << command;
    const Result version = call({"--version"});
    EXPECT_EQ(version.status, 0);
    EXPECT_NE(version.out.find("fft: "), std::string::npos) << version.out;
}

TEST(RunCommandLine, ReturnsTheToolsExitStatus)
{
    const Result bad = call({"--lensinfo:focal=55:fstop=0:focus=2"});
    EXPECT_EQ(bad.status, 1);
    EXPECT_NE(bad.err.find("focustool: --lensinfo:"), std::string::npos) << bad.err;
    EXPECT_EQ(call({"--nosuchcommand"}).status, 2);
}

TEST(RunCommandLine, OneCallsSceneIsNotTheNexts)
{
    const std::string scene = std::string(FOCUS_SOURCE_DIR) + "/samples/potmesil.json";
    const Result first = call({"--scene", scene, "--render:width=8:height=8", "--info"});
    ASSERT_EQ(first.status, 0) << first.err;
    const Result second = call({"--render:width=8:height=8"});
    EXPECT_EQ(second.status, 1);
    EXPECT_NE(second.err.find("needs a --scene"), std::string::npos) << second.err;
}

TEST(FramesOf, AreTheFramesTheLineWouldRun)
{
    std::string why;
    EXPECT_EQ(focus::framesOf({"in.1001-1003#.exr", "-o", "out.#.exr"}, &why), (std::vector<int>{1001, 1002, 1003}));
    EXPECT_EQ(focus::framesOf({"in.1001-1100#.exr", "--frames", "1010-1011", "-o", "out.#.exr"}, &why),
              (std::vector<int>{1010, 1011}));
    EXPECT_EQ(focus::framesOf({"--frames", "1-10x3", "--lensinfo:focal=50:fstop=2:focus=3"}, &why),
              (std::vector<int>{1, 4, 7, 10}));
    EXPECT_TRUE(focus::framesOf({"in.exr", "-o", "out.exr"}, &why).empty());
    EXPECT_EQ(why, "");
}

TEST(FramesOf, AreEmptyWithTheReasonWhenTheyCannotBeTold)
{
    std::string why;
    EXPECT_TRUE(focus::framesOf({"--frames", "x", "--lensinfo"}, &why).empty());
    EXPECT_NE(why.find("--frames x"), std::string::npos) << why;
    EXPECT_TRUE(focus::framesOf({"--nosuchcommand"}, &why).empty());
    EXPECT_NE(why.find("--nosuchcommand"), std::string::npos) << why;
}

}  // namespace
