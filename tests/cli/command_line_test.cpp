// The command line is parsed whole and checked before any command runs: a line that does not parse, names an
// unknown or repeated modifier, or gives a global option a value it does not take does no work and writes
// nothing; global options apply to the whole line wherever they stand.
#include "test_support.h"

#include <gtest/gtest.h>

#include <OpenImageIO/filesystem.h>

using focus::test::lineCount;
using focus::test::runFocustool;
using focus::test::scratchDir;

namespace {

const char* const kScene = "--samplescene:width=16:height=8";

TEST(CommandLine, NothingIsWrittenWhenALaterArgumentDoesNotParse)
{
    const std::string dir = scratchDir();
    const std::string out = dir + "/out.exr";
    for (const std::vector<std::string>& tail : {std::vector<std::string>{"--maxmem"},  // its SIZE missing
                                                 std::vector<std::string>{"--nosuchcommand"}}) {
        std::vector<std::string> args{kScene, "-o", out};
        args.insert(args.end(), tail.begin(), tail.end());
        const auto r = runFocustool(args);
        EXPECT_EQ(r.exitCode, 2) << tail[0] << ": " << r.err;
        EXPECT_EQ(lineCount(r.err), 1) << r.err;
        EXPECT_NE(r.err.find(tail[0]), std::string::npos) << r.err;
        EXPECT_FALSE(OIIO::Filesystem::exists(out)) << tail[0];
    }
}

TEST(CommandLine, NothingIsWrittenWhenALaterModifierIsUnknownOrRepeated)
{
    const std::string dir = scratchDir();
    const std::string out = dir + "/out.exr";
    const auto unknown = runFocustool({kScene, "-o", out, "--lens:focal=50:fstop=2:focus=3", "--defocus:bogus=1"});
    EXPECT_EQ(unknown.exitCode, 1) << unknown.err;
    EXPECT_NE(unknown.err.find("unknown modifier 'bogus'"), std::string::npos) << unknown.err;
    EXPECT_FALSE(OIIO::Filesystem::exists(out));

    const auto twice = runFocustool({kScene, "-o", out, "--lens:focal=50:fstop=2:focus=3", "--defocus:psf=disc:psf=lommel"});
    EXPECT_EQ(twice.exitCode, 1) << twice.err;
    EXPECT_EQ(lineCount(twice.err), 1) << twice.err;
    EXPECT_NE(twice.err.find("psf is given twice (psf=disc, psf=lommel)"), std::string::npos) << twice.err;
    EXPECT_FALSE(OIIO::Filesystem::exists(out));
}

TEST(CommandLine, MaxmemAppliesToInputsBeforeIt)
{
    const std::string dir = scratchDir();
    ASSERT_EQ(runFocustool({kScene, "-o", dir + "/in.exr"}).exitCode, 0);
    const auto r = runFocustool({dir + "/in.exr", "--maxmem", "1K", "-o", dir + "/out.exr"});
    EXPECT_EQ(r.exitCode, 1) << r.err;
    EXPECT_NE(r.err.find("memory limit of 1 KB"), std::string::npos) << r.err;
    EXPECT_FALSE(OIIO::Filesystem::exists(dir + "/out.exr"));
}

TEST(CommandLine, QuietAppliesToCommandsBeforeIt)
{
    // --defocus warns about the NaN colour it drops; -q after it silences that.
    const std::string dir = scratchDir();
    const std::string lens = "--lens:focal=50:fstop=2:focus=3";
    auto r = runFocustool({kScene, "--ch", "R=nan,G,B,A,Z", lens, "--defocus", "-o", dir + "/a.exr"});
    ASSERT_EQ(r.exitCode, 0) << r.err;
    ASSERT_NE(r.err.find("warning"), std::string::npos) << "the case needs a warning to silence";
    r = runFocustool({kScene, "--ch", "R=nan,G,B,A,Z", lens, "--defocus", "-o", dir + "/b.exr", "-q"});
    ASSERT_EQ(r.exitCode, 0) << r.err;
    EXPECT_EQ(r.err, "");
}

TEST(CommandLine, ThreadsMustBeACountGivenOnce)
{
    const std::string lensinfo = "--lensinfo:focal=50:fstop=2:focus=3";
    for (const char* bad : {"abc", "-1", "1.5", "", "100000"}) {
        const auto r = runFocustool({"--threads", bad, lensinfo});
        EXPECT_EQ(r.exitCode, 1) << bad << ": " << r.err;
        EXPECT_EQ(lineCount(r.err), 1) << r.err;
        EXPECT_NE(r.err.find(std::string("--threads ") + bad + " is not a number of threads"), std::string::npos)
            << r.err;
        EXPECT_EQ(r.out, "") << bad;
    }
    const auto twice = runFocustool({"--threads", "1", lensinfo, "--threads", "2"});
    EXPECT_EQ(twice.exitCode, 1);
    EXPECT_NE(twice.err.find("--threads is given twice (1, 2)"), std::string::npos) << twice.err;
    EXPECT_EQ(twice.out, "");
    for (const char* good : {"0", "1", "2"})
        EXPECT_EQ(runFocustool({"--threads", good, lensinfo}).exitCode, 0) << good;
}

}  // namespace
