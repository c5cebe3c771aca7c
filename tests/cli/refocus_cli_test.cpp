// --refocus as users run it: a rendered deep EXR in, the refocused RGBA out, --stats as one JSON object.
#include "test_support.h"

#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

using focus::test::readBack;
using focus::test::runFocustool;
using focus::test::sample;
using focus::test::scratchDir;

namespace {

const char* kEdgesLens = "--lens:focal=50:sensor=36:fstop=2:focus=3";

/// Renders samples/edges.json as a 48×32 deep EXR with every surface; its path.
std::string renderDeepEdges(const std::string& dir)
{
    const std::string path = dir + "/deep.exr";
    const auto r = runFocustool(
        {"--scene", sample("edges.json"), "--render:mode=deep:hits=all:width=48:height=32", "-o", path});
    EXPECT_EQ(r.exitCode, 0) << r.err;
    return path;
}

TEST(RefocusCli, StatsPrintOneJsonObjectWithTheCounts)
{
    const std::string dir = scratchDir();
    const std::string deep = renderDeepEdges(dir);
    for (const char* command :
         {"--refocus:spp=4", "--refocus:adaptive=1:quality=200", "--refocus:adaptive=1:quality=200:refine=0:pilot=4",
          "--refocus:adaptive=1:quality=200:spectrum=64", "--refocus:adaptive=1:quality=200:mindensity=0.1:check=0",
          "--refocus:adaptive=1:quality=200:densityscale=0.1"}) {
        const auto r = runFocustool({deep, kEdgesLens, command, "--stats", "-o", dir + "/out.exr"});
        ASSERT_EQ(r.exitCode, 0) << command << ": " << r.err;
        const nlohmann::json stats = nlohmann::json::parse(r.out, nullptr, false);
        ASSERT_FALSE(stats.is_discarded()) << command << ": " << r.out;
        for (const char* key : {"image_samples", "lens_rays", "seconds"})
            EXPECT_TRUE(stats.contains(key)) << command << ": " << key << " missing in " << r.out;
        EXPECT_GT(stats.value("lens_rays", 0LL), 0) << r.out;
        const OIIO::ImageBuf out = readBack(dir + "/out.exr");
        EXPECT_EQ(out.spec().width, 48) << command;
        EXPECT_EQ(out.spec().nchannels, 4) << command;
    }
    EXPECT_EQ(runFocustool({deep, kEdgesLens, "--refocus:spp=4", "-o", dir + "/out.exr"}).out, "");
}

TEST(RefocusCli, ProblemsAreOneLineErrors)
{
    const std::string dir = scratchDir();
    const std::string deep = renderDeepEdges(dir);
    for (const char* bad : {"--refocus:spp=0", "--refocus:spp=many", "--refocus:adaptive=1:quality=-1",
                            "--refocus:adaptive=1:pilot=0", "--refocus:adaptive=1:spectrum=8", "--refocus:bogus=1",
                            "--refocus:adaptive=1:check=yes", "--refocus:adaptive=1:densityscale=2",
                            "--refocus:adaptive=1:densityscale=-0.5"}) {
        const auto r = runFocustool({deep, kEdgesLens, bad});
        EXPECT_EQ(r.exitCode, 1) << bad;
        EXPECT_EQ(focus::test::lineCount(r.err), 1) << bad << ": " << r.err;
    }
}

}  // namespace
