// --freqmap as users run it: a rendered pinhole EXR in, the four maps and their previews out, one-line errors.
#include "test_support.h"

#include <gtest/gtest.h>

#include <algorithm>

#include <OpenImageIO/filesystem.h>
#include <OpenImageIO/imagebufalgo.h>

using focus::test::runFocustool;
using focus::test::scratchDir;
using focus::test::sample;

namespace {

const char* kPotmesilLens = "--lens:focal=55:sensor=30:units=mm:fstop=2.8:focus=550";

TEST(FreqmapCli, WritesTheFourMapsAndThePreviewsBesideTheInput)
{
    const std::string dir = scratchDir();
    auto r = runFocustool({"--scene", sample("potmesil.json"), "--render:width=64:height=64:supersample=2",
                           "-o:type=float", dir + "/pin.exr"});
    ASSERT_EQ(r.exitCode, 0) << r.err;
    r = runFocustool(
        {dir + "/pin.exr", kPotmesilLens, "--freqmap:grid=4:k=500:spectrum=512:png=1", "-o", dir + "/maps.exr"});
    ASSERT_EQ(r.exitCode, 0) << r.err;
    OIIO::ImageBuf maps(dir + "/maps.exr");
    ASSERT_TRUE(maps.read(0, 0, true, OIIO::TypeFloat)) << maps.geterror();
    EXPECT_EQ(maps.spec().nchannels, 4);
    EXPECT_EQ(maps.spec().width, 64);
    const auto stats = OIIO::ImageBufAlgo::computePixelStats(maps);
    const int density = maps.spec().channelindex("density"), samples = maps.spec().channelindex("lenssamples");
    ASSERT_GE(density, 0);
    ASSERT_GE(samples, 0);
    EXPECT_GE(maps.spec().channelindex("bandwidth"), 0);
    EXPECT_GE(maps.spec().channelindex("lensvariance"), 0);
    EXPECT_GE(stats.min[size_t(samples)], 1.0f);                        // at least one lens sample
    EXPECT_GT(stats.max[size_t(samples)], stats.min[size_t(samples)]);  // more where the lens sees more
    EXPECT_LE(stats.max[size_t(density)], 4.0f);                        // N_s
    for (const char* preview : {"/pin_density.png", "/pin_lenssamples.png"}) {
        OIIO::ImageBuf png(dir + preview);
        ASSERT_TRUE(png.read()) << preview << ": " << png.geterror();
        EXPECT_EQ(png.spec().width, 64) << preview;
    }
}

TEST(FreqmapCli, ProblemsAreOneLineErrors)
{
    const std::string dir = scratchDir();
    auto r = runFocustool({"--samplescene:width=16:height=16", "--freqmap"});
    EXPECT_EQ(r.exitCode, 1);
    EXPECT_NE(r.err.find("--lens"), std::string::npos) << r.err;
    for (const char* bad : {"--freqmap:grid=0", "--freqmap:window=24", "--freqmap:k=-1", "--freqmap:grid=two",
                            "--freqmap:spectrum=8", "--freqmap:bogus=1"}) {
        r = runFocustool({"--samplescene:width=16:height=16", "--lens:focal=35:fstop=2:focus=2", bad});
        EXPECT_EQ(r.exitCode, 1) << bad;
        EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << bad << ": " << r.err;
    }
}

}  // namespace
