// --makefog, --camera and --vdbdeep as users run them: VDB files in, deep EXR files out, one-line errors.
#include "test_support.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>

#include <OpenImageIO/deepdata.h>
#include <OpenImageIO/imagebufalgo.h>

using focus::test::runFocustool;
using focus::test::scratchDir;
using focus::test::sample;
using focus::test::lineCount;
using focus::test::readBack;

namespace {

/// The potmesil scene's deep render at 32×32: the beauty whose camera the fog is rendered through.
std::string renderBeauty(const std::string& dir)
{
    const std::string beauty = dir + "/beauty.exr";
    auto r = runFocustool({"--scene", sample("potmesil.json"), "--render:mode=deep:width=32:height=32", "-o", beauty});
    EXPECT_EQ(r.exitCode, 0) << r.err;
    return beauty;
}

TEST(VolumeCli, AVdbInputBecomesDeepSamplesForTheBeautysCamera)
{
    const std::string dir = scratchDir();
    const std::string beauty = renderBeauty(dir);
    // The issue's form: the .vdb is the input, --vdbdeep replaces it by its samples.
    auto r = runFocustool({sample("puff.vdb"), "--camera:from=" + beauty, "--vdbdeep", "-o", dir + "/puff_deep.exr"});
    ASSERT_EQ(r.exitCode, 0) << r.err;
    const OIIO::ImageBuf deep = readBack(dir + "/puff_deep.exr");
    ASSERT_TRUE(deep.deep());
    EXPECT_EQ(deep.spec().channelnames, (std::vector<std::string>{"R", "G", "B", "A", "Z", "ZBack"}));
    const OIIO::ImageSpec beautySpec = readBack(beauty).spec();
    EXPECT_EQ(deep.spec().roi_full(), beautySpec.roi_full());
    for (const char* name : {"worldToCamera", "worldToNDC"}) {
        const auto* a = static_cast<const float*>(deep.spec().find_attribute(name)->data());
        const auto* b = static_cast<const float*>(beautySpec.find_attribute(name)->data());
        for (int i = 0; i < 16; ++i)
            EXPECT_NEAR(a[i], b[i], 1e-5f * std::max(1.0f, std::abs(b[i]))) << name << "[" << i << "]";
    }
    // The puff (radius 55 mm about (−40, 30, 470) mm) covers part of the frame with volume samples there.
    const OIIO::DeepData& d = *deep.deepdata();
    int covered = 0;
    for (int64_t p = 0; p < d.pixels(); ++p) {
        covered += d.samples(p) > 0 ? 1 : 0;
        for (int s = 0; s < d.samples(p); ++s) {
            EXPECT_LT(d.deep_value(p, 4, s), d.deep_value(p, 5, s));
            EXPECT_NEAR(d.deep_value(p, 4, s), 470.0f, 60.0f);
        }
    }
    EXPECT_GT(covered, 32 * 32 / 20);
    EXPECT_LT(covered, 32 * 32 / 2);
}

TEST(VolumeCli, AnExplicitCameraEqualsTheHeadersOne)
{
    const std::string dir = scratchDir();
    const std::string beauty = renderBeauty(dir);
    auto r = runFocustool({"--camera:from=" + beauty, "--vdbdeep:file=" + sample("puff.vdb"), "-o:type=float",
                           dir + "/from.exr"});
    ASSERT_EQ(r.exitCode, 0) << r.err;
    r = runFocustool({"--camera:focal=55:sensor=30:res=32x32:eye=0,0,0:target=0,0,1:up=0,1,0:units=mm",
                      "--vdbdeep:file=" + sample("puff.vdb"), "-o:type=float", dir + "/explicit.exr"});
    ASSERT_EQ(r.exitCode, 0) << r.err;
    const OIIO::ImageBuf a = OIIO::ImageBufAlgo::flatten(readBack(dir + "/from.exr"));
    const OIIO::ImageBuf b = OIIO::ImageBufAlgo::flatten(readBack(dir + "/explicit.exr"));
    OIIO::ROI rgba = a.roi();
    rgba.chend = 4;  // the depths (≈ 470 mm) differ in their last float bits: the film back passes through float
    const auto result = OIIO::ImageBufAlgo::compare(a, b, 1e-5f, 1e-5f, rgba);
    EXPECT_EQ(result.nfail, 0u) << "largest difference " << result.maxerror;
}

TEST(VolumeCli, SlabTransmittanceSurvivesAHalfFloatFile)
{
    // Written as half (the EXR default): alpha per sample ≤ 0.25 keeps 1 − alpha resolved, so e^−2 holds to 1%.
    const std::string dir = scratchDir();
    auto r = runFocustool({"--makefog:shape=box:centre=0,0,105:size=80,80,10:voxel=1:density=0.2", dir + "/slab.vdb"});
    ASSERT_EQ(r.exitCode, 0) << r.err;
    r = runFocustool({dir + "/slab.vdb", "--camera:focal=55:sensor=30:res=8x8:units=mm", "--vdbdeep", "-o",
                      dir + "/slab_deep.exr"});
    ASSERT_EQ(r.exitCode, 0) << r.err;
    const OIIO::ImageBuf flat = OIIO::ImageBufAlgo::flatten(readBack(dir + "/slab_deep.exr"));
    const double f_px = 55.0 * 8 / 30.0;
    double worst = 0.0;
    for (int y = 0; y < 8; ++y)
        for (int x = 0; x < 8; ++x) {
            const double dx = (x + 0.5 - 4) / f_px, dy = (y + 0.5 - 4) / f_px;
            const double expected = std::exp(-2.0 * std::sqrt(1.0 + dx * dx + dy * dy));
            worst = std::max(worst, std::abs((1.0 - flat.getchannel(x, y, 0, 3)) / expected - 1.0));
        }
    std::printf("slab through a half-float deep EXR: largest relative transmittance error %.3g%%\n", 100.0 * worst);
    EXPECT_LT(worst, 0.01);
}

TEST(VolumeCli, TheShippedPuffIsTheGeneratorsOutput)
{
    // samples/puff.vdb regenerates with these arguments (see the README); VDB files carry a fresh UUID, so the
    // voxels are compared as OIIO reads them.
    const std::string dir = scratchDir();
    auto r = runFocustool(
        {"--makefog:centre=-40,30,470:radius=55:voxel=2:density=0.04:seed=1", dir + "/puff.vdb"});
    ASSERT_EQ(r.exitCode, 0) << r.err;
    OIIO::ImageBuf fresh(dir + "/puff.vdb"), shipped(sample("puff.vdb"));
    ASSERT_TRUE(fresh.read(0, 0, true, OIIO::TypeFloat)) << fresh.geterror();
    ASSERT_TRUE(shipped.read(0, 0, true, OIIO::TypeFloat)) << shipped.geterror();
    EXPECT_EQ(fresh.roi(), shipped.roi());
    EXPECT_EQ(OIIO::ImageBufAlgo::compare(fresh, shipped, 0.0f, 0.0f).nfail, 0u);
}

TEST(VolumeCli, MistakesAreOneLineErrors)
{
    const std::string dir = scratchDir();
    const std::string beauty = renderBeauty(dir);
    const std::string camera = "--camera:from=" + beauty;
    const std::vector<std::pair<std::vector<std::string>, std::string>> cases = {
        {{sample("puff.vdb"), "--vdbdeep"}, "--camera"},
        {{"--vdbdeep:file=" + sample("puff.vdb")}, "--camera"},
        {{beauty, camera, "--vdbdeep"}, "not read from a .vdb"},
        {{camera, "--vdbdeep:file=" + sample("puff.vdb") + ":density=smoke"}, "no grid 'smoke' (it has: density)"},
        {{camera, "--vdbdeep:file=" + dir + "/none.vdb"}, "none.vdb"},
        {{camera, "--vdbdeep:file=" + sample("puff.vdb") + ":maxalpha=1"}, "between 0 and 1"},
        {{"--camera:from=" + dir + "/none.exr"}, "none.exr"},
        {{"--camera:from=" + std::string(FOCUS_SOURCE_DIR) + "/tests/data/fuzz_oversized_string_attribute.exr"},
         "fuzz_oversized_string_attribute.exr: damaged OpenEXR file"},
        {{"--camera:eye=0,0,1:target=0,0,1"}, "target="},
        {{"--camera:res=12"}, "WIDTHxHEIGHT"},
        {{"--makefog:shape=cone", dir + "/x.vdb"}, "shape=cone"},
        {{"--makefog:voxel=0", dir + "/x.vdb"}, "must be positive"},
    };
    for (const auto& [args, expected] : cases) {
        const auto r = runFocustool(args);
        EXPECT_EQ(r.exitCode, 1) << args.back() << ": " << r.err;
        EXPECT_EQ(lineCount(r.err), 1) << r.err;
        EXPECT_NE(r.err.find(expected), std::string::npos) << r.err;
    }
}

}  // namespace
