// --scene and --render as users run them: the shipped samples in, EXR files out, one-line errors.
#include "test_support.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <fstream>

#include <OpenImageIO/filesystem.h>
#include <OpenImageIO/imagebufalgo.h>

using focus::test::runFocustool;
using focus::test::scratchDir;
using focus::test::sample;
using focus::test::lineCount;
using focus::test::readBack;

namespace {

TEST(RenderCli, PinholeWritesRgbaDepthIdAndTheCamera)
{
    const std::string out = scratchDir() + "/pinhole.exr";
    auto r = runFocustool({"--scene", sample("potmesil.json"), "--render:width=48:height=48:supersample=2", "-o:type=float", out});
    ASSERT_EQ(r.exitCode, 0) << r.err;
    const OIIO::ImageBuf image = readBack(out);
    const OIIO::ImageSpec& spec = image.spec();
    EXPECT_EQ(spec.channelnames, (std::vector<std::string>{"R", "G", "B", "A", "Z", "id"}));
    EXPECT_EQ(spec.width, 48);
    for (const char* name : {"worldToCamera", "worldToNDC", "screenWindowWidth", "screenWindowCenter",
                             "pixelAspectRatio", "focalLength", "focus:sensorWidth"})
        EXPECT_NE(spec.find_attribute(name), nullptr) << name;
    // The centre sees the cube (id 1, 100 mm across around 560 mm); the corner the background sphere (id 3).
    EXPECT_EQ(image.getchannel(24, 24, 0, 5), 1.0f);
    EXPECT_NEAR(image.getchannel(24, 24, 0, 4), 560.0, 90.0);
    EXPECT_EQ(image.getchannel(0, 0, 0, 5), 3.0f);
    EXPECT_NEAR(image.getchannel(0, 0, 0, 4), 930.0, 30.0);
}

TEST(RenderCli, DeepWritesADeepExr)
{
    const std::string out = scratchDir() + "/deep.exr";
    auto r = runFocustool({"--scene", sample("edges.json"), "--render:mode=deep:hits=all:width=48:height=32", "-o", out});
    ASSERT_EQ(r.exitCode, 0) << r.err;
    OIIO::ImageBuf deep(out);
    ASSERT_TRUE(deep.read(0, 0, true)) << deep.geterror();
    ASSERT_TRUE(deep.deep());
    EXPECT_EQ(deep.spec().channelnames, (std::vector<std::string>{"R", "G", "B", "A", "Z", "ZBack"}));
}

TEST(RenderCli, ThinLensTakesTheLens)
{
    const std::string dir = scratchDir();
    auto r = runFocustool({"--scene", sample("potmesil.json"), "--lens:focal=55:sensor=30:fstop=5.6:focus=550:units=mm",
                           "--render:mode=thinlens:width=32:height=32:spp=4:seed=3", "-o", dir + "/thin.exr"});
    ASSERT_EQ(r.exitCode, 0) << r.err;
    const OIIO::ImageSpec spec = readBack(dir + "/thin.exr").spec();
    EXPECT_EQ(spec.channelnames, (std::vector<std::string>{"R", "G", "B", "A"}));
    EXPECT_FLOAT_EQ(spec.get_float_attribute("FNumber"), 5.6f);  // OpenEXR's "aperture"
    EXPECT_FLOAT_EQ(spec.get_float_attribute("focus"), 0.55f);
}

TEST(RenderCli, ThinLensWithoutOrUnlikeTheLensIsAOneLineError)
{
    auto r = runFocustool({"--scene", sample("potmesil.json"), "--render:mode=thinlens"});
    EXPECT_EQ(r.exitCode, 1);
    EXPECT_EQ(lineCount(r.err), 1) << r.err;
    EXPECT_NE(r.err.find("--lens"), std::string::npos) << r.err;
    r = runFocustool({"--scene", sample("potmesil.json"), "--lens:fstop=5.6:focus=550:units=mm", "--render:mode=thinlens"});
    EXPECT_EQ(r.exitCode, 1);
    EXPECT_EQ(lineCount(r.err), 1) << r.err;
    EXPECT_NE(r.err.find("(55 mm, 30 mm)"), std::string::npos) << r.err;
}

TEST(RenderCli, SceneErrorsAreOneLineNamingTheFile)
{
    const std::string dir = scratchDir();
    std::ofstream(dir + "/broken.json") << "{\"camera\": [1, 2,}";
    for (const std::string& path : {dir + "/missing.json", dir + "/broken.json"}) {
        auto r = runFocustool({"--scene", path, "--render", "-o", dir + "/out.exr"});
        EXPECT_EQ(r.exitCode, 1);
        EXPECT_EQ(lineCount(r.err), 1) << r.err;
        EXPECT_NE(r.err.find(path), std::string::npos) << r.err;
        EXPECT_FALSE(OIIO::Filesystem::exists(dir + "/out.exr"));
    }
}

TEST(RenderCli, RenderNeedsASceneAndModifiersOfItsMode)
{
    auto r = runFocustool({"--render"});
    EXPECT_EQ(r.exitCode, 1);
    EXPECT_NE(r.err.find("--scene"), std::string::npos) << r.err;
    r = runFocustool({"--scene", sample("bokeh.json"), "--render:mode=pinhole:spp=16"});
    EXPECT_EQ(r.exitCode, 1);
    EXPECT_NE(r.err.find("spp= applies to mode=thinlens"), std::string::npos) << r.err;
    r = runFocustool({"--scene", sample("bokeh.json"), "--render:mode=deep:hits=some"});
    EXPECT_EQ(r.exitCode, 1);
    EXPECT_NE(r.err.find("hits=some"), std::string::npos) << r.err;
}

TEST(RenderCli, HelpListsTheRenderCommands)
{
    auto r = runFocustool({"--help"});
    ASSERT_EQ(r.exitCode, 0);
    EXPECT_NE(r.out.find("--scene"), std::string::npos);
    EXPECT_NE(r.out.find("--render"), std::string::npos);
}

}  // namespace
