// Deep and depth-AOV inputs end to end: --deepmerge against oiiotool's, --flatten against OIIO's, --camera and --defocus taking the lens
// from the header, --depth attaching a depth file, the layered and eq. 22 methods.
#include "test_support.h"

#include <gtest/gtest.h>

#include <OpenImageIO/filesystem.h>
#include <OpenImageIO/imagebufalgo.h>

#include <algorithm>
#include <cstdlib>

using focus::test::runFocustool;
using focus::test::scratchDir;
using focus::test::sample;
using focus::test::lineCount;
using focus::test::readBack;

namespace {

double maxDifference(const OIIO::ImageBuf& a, const OIIO::ImageBuf& b)
{
    return OIIO::ImageBufAlgo::compare(a, b, 0.0f, 0.0f).maxerror;
}

TEST(DeepCli, DeepMergeThenRefocusIsTheRefocusOfOiiotoolsMerge)
{
    const std::string data = focus::test::sharedDataDir();
    if (data.empty())
        GTEST_SKIP() << "../shared/data is absent: the Weta deep passes are not here";
    if (std::system("oiiotool --help > /dev/null 2>&1") != 0)
        GTEST_SKIP() << "oiiotool is not installed (Debian package openimageio-tools)";
    const std::string dir = scratchDir(), deep = data + "/openexr-images/deep/";
    const std::string merged = dir + "/merged.exr";
    const std::string command =
        "oiiotool '" + deep + "Balls.exr' '" + deep + "Trunks.exr' --deepmerge -o '" + merged + "'";
    ASSERT_EQ(std::system(command.c_str()), 0) << command;
    const std::string lens = "--lens:focal=35:sensor=36:fstop=2.8:focus=400:units=cm";
    auto r = runFocustool({"-i", deep + "Balls.exr", "-i", deep + "Trunks.exr", "--deepmerge", lens, "--defocus",
                           "-o:type=float", dir + "/ours.exr"});
    ASSERT_EQ(r.exitCode, 0) << r.err;
    r = runFocustool({"-i", merged, lens, "--defocus", "-o:type=float", dir + "/theirs.exr"});
    ASSERT_EQ(r.exitCode, 0) << r.err;
    const OIIO::ImageBuf ours = readBack(dir + "/ours.exr"), theirs = readBack(dir + "/theirs.exr");
    EXPECT_EQ(ours.spec().width, 1024);
    EXPECT_EQ(ours.spec().height, 576);
    EXPECT_EQ(ours.spec().channelnames, (std::vector<std::string>{"R", "G", "B", "A"}));
    EXPECT_EQ(maxDifference(ours, theirs), 0.0);
}

TEST(DeepCli, DeepMergeNeedsTwoDeepImages)
{
    auto r = runFocustool({"--samplescene:width=8:height=8", "--samplescene:width=8:height=8", "--deepmerge"});
    EXPECT_EQ(r.exitCode, 1);
    EXPECT_EQ(lineCount(r.err), 1) << r.err;
    EXPECT_NE(r.err.find("not a deep image"), std::string::npos) << r.err;
}

TEST(DeepCli, DeepMergeKeepsTheCameraAndNamesChannelsThatDiffer)
{
    const std::string dir = scratchDir();
    auto r = runFocustool({"--scene", sample("edges.json"), "--render:mode=deep:hits=all:width=24:height=16",
                           "-o:type=float", dir + "/deep.exr"});
    ASSERT_EQ(r.exitCode, 0) << r.err;
    r = runFocustool({dir + "/deep.exr", dir + "/deep.exr", "--deepmerge", "-o", dir + "/merged.exr"});
    ASSERT_EQ(r.exitCode, 0) << r.err;
    const OIIO::ImageSpec merged = readBack(dir + "/merged.exr").spec(), pass = readBack(dir + "/deep.exr").spec();
    for (const char* name : {"focalLength", "worldToCamera", "worldToNDC", "focus:sensorWidth"}) {
        ASSERT_NE(pass.find_attribute(name), nullptr) << name;
        const OIIO::ParamValue* kept = merged.find_attribute(name);
        ASSERT_NE(kept, nullptr) << name;
        EXPECT_EQ(merged.metadata_val(*kept), pass.metadata_val(*pass.find_attribute(name))) << name;
    }
    r = runFocustool({dir + "/deep.exr", dir + "/deep.exr", "--ch", "R,G,B,A,Z", "--deepmerge"});
    EXPECT_EQ(r.exitCode, 1);
    EXPECT_EQ(lineCount(r.err), 1) << r.err;
    EXPECT_NE(r.err.find("only in the first: ZBack"), std::string::npos) << r.err;
}

TEST(DeepCli, FlattenIsOiiosFlattenAndRefusesFlatImages)
{
    const std::string dir = scratchDir();
    auto r = runFocustool({"--scene", sample("edges.json"), "--render:mode=deep:hits=all:width=24:height=16",
                           "-o:type=float", dir + "/deep.exr"});
    ASSERT_EQ(r.exitCode, 0) << r.err;
    r = runFocustool({dir + "/deep.exr", "--flatten", "-o:type=float", dir + "/flat.exr"});
    ASSERT_EQ(r.exitCode, 0) << r.err;
    const OIIO::ImageBuf ours = readBack(dir + "/flat.exr");
    EXPECT_FALSE(ours.deep());
    EXPECT_EQ(maxDifference(ours, OIIO::ImageBufAlgo::flatten(readBack(dir + "/deep.exr"))), 0.0);
    r = runFocustool({dir + "/flat.exr", "--flatten"});
    EXPECT_EQ(r.exitCode, 1);
    EXPECT_EQ(lineCount(r.err), 1) << r.err;
    EXPECT_NE(r.err.find("is not a deep image"), std::string::npos) << r.err;
}

TEST(DeepCli, CameraTakesTheHeaderAndTheModifiersWin)
{
    // A deep render records its focal length and film back; --camera adds the f-number and focus it lacks.
    const std::string dir = scratchDir();
    auto r = runFocustool({"--scene", sample("edges.json"), "--render:mode=deep:hits=all:width=48:height=32",
                           "-o:type=float", dir + "/deep.exr"});
    ASSERT_EQ(r.exitCode, 0) << r.err;
    r = runFocustool({"-i", dir + "/deep.exr", "--camera:fstop=2:focus=3", "--defocus:coc=1:matte=1",
                      "-o:type=float", dir + "/out.exr"});
    ASSERT_EQ(r.exitCode, 0) << r.err;
    const OIIO::ImageBuf out = readBack(dir + "/out.exr");
    EXPECT_FALSE(out.deep());
    EXPECT_EQ(out.spec().channelnames, (std::vector<std::string>{"R", "G", "B", "A", "coc", "focus"}));
    EXPECT_EQ(out.spec().width, 48);
    r = runFocustool({"-i", dir + "/deep.exr", "--camera:fstop=2"});
    EXPECT_EQ(r.exitCode, 1);
    EXPECT_EQ(lineCount(r.err), 1) << r.err;
    EXPECT_NE(r.err.find("focus distance (focus), give :focus="), std::string::npos) << r.err;
}

TEST(DeepCli, DefocusWithoutALensTakesTheHeaders)
{
    // A thin-lens render's header is a whole lens; a pinhole render's lacks the aperture and focus.
    const std::string dir = scratchDir();
    auto r = runFocustool({"--scene", sample("potmesil.json"), "--lens:focal=55:sensor=30:fstop=8:focus=550:units=mm",
                           "--render:mode=thinlens:width=24:height=24:spp=1", "-o:type=float", dir + "/thin.exr",
                           "--render:width=24:height=24", "-o:type=float", dir + "/pin.exr"});
    ASSERT_EQ(r.exitCode, 0) << r.err;
    r = runFocustool({"-i", dir + "/thin.exr", "--ch", "R,G,B,A,Z=550", "--defocus", "-o", dir + "/out.exr"});
    EXPECT_EQ(r.exitCode, 0) << r.err;
    r = runFocustool({"-i", dir + "/pin.exr", "--defocus"});
    EXPECT_EQ(r.exitCode, 1);
    EXPECT_EQ(lineCount(r.err), 1) << r.err;
    EXPECT_NE(r.err.find("--lens"), std::string::npos) << r.err;
    EXPECT_NE(r.err.find("f-number (aperture)"), std::string::npos) << r.err;
}

TEST(DeepCli, DepthFromAFileOfItsOwn)
{
    // The pinhole render split into a beauty pass and a depth AOV, put back together by --depth.
    const std::string dir = scratchDir();
    const std::string lens = "--lens:focal=55:sensor=30:fstop=4:focus=290:units=mm";
    auto r = runFocustool({"--scene", sample("potmesil.json"), "--render:width=40:height=40", "-o:type=float",
                           dir + "/pin.exr", "--ch", "R,G,B,A", "-o:type=float", dir + "/beauty.exr"});
    ASSERT_EQ(r.exitCode, 0) << r.err;
    r = runFocustool({"-i", dir + "/pin.exr", "--ch", "depth=Z", "-o:type=float", dir + "/depth.exr"});
    ASSERT_EQ(r.exitCode, 0) << r.err;
    r = runFocustool({"-i", dir + "/beauty.exr", "--depth", dir + "/depth.exr", lens, "--defocus", "-o:type=float",
                      dir + "/a.exr", "-i", dir + "/pin.exr", "--ch", "R,G,B,A,Z", lens, "--defocus", "-o:type=float",
                      dir + "/b.exr"});
    ASSERT_EQ(r.exitCode, 0) << r.err;
    EXPECT_EQ(maxDifference(readBack(dir + "/a.exr"), readBack(dir + "/b.exr")), 0.0);
    // The channel named after the file, as oiiotool names a file's channels, or as a modifier: the same.
    r = runFocustool({"-i", dir + "/beauty.exr", "--depth", dir + "/depth.exr:ch=depth", lens, "--defocus",
                      "-o:type=float", dir + "/c.exr", "-i", dir + "/beauty.exr", "--depth:ch=depth",
                      dir + "/depth.exr", lens, "--defocus", "-o:type=float", dir + "/d.exr"});
    ASSERT_EQ(r.exitCode, 0) << r.err;
    EXPECT_EQ(maxDifference(readBack(dir + "/a.exr"), readBack(dir + "/c.exr")), 0.0);
    EXPECT_EQ(maxDifference(readBack(dir + "/a.exr"), readBack(dir + "/d.exr")), 0.0);
    r = runFocustool({"-i", dir + "/beauty.exr", "--depth", dir + "/depth.exr:ch=R"});
    EXPECT_EQ(r.exitCode, 1);
    EXPECT_NE(r.err.find("R"), std::string::npos) << r.err;
    r = runFocustool(
        {"--scene", sample("potmesil.json"), "--render:width=20:height=40", "--depth", dir + "/depth.exr"});
    EXPECT_EQ(r.exitCode, 1);
    EXPECT_NE(r.err.find("does not match"), std::string::npos) << r.err;
}

TEST(DeepCli, MethodsAndDepthModifiers)
{
    const std::string dir = scratchDir();
    auto r = runFocustool({"--samplescene:width=160:height=90", "--lens:focal=35:fstop=2:focus=1.1",
                           "--defocus:method=potmesil", "-o:type=float", dir + "/eq22.exr"});
    ASSERT_EQ(r.exitCode, 0) << r.err;
    r = runFocustool({"--samplescene:width=160:height=90", "--lens:focal=35:fstop=2:focus=1100:units=mm",
                      "--defocus:units=m:slab=0.5", "-o:type=float", dir + "/layered.exr"});
    ASSERT_EQ(r.exitCode, 0) << r.err;
    EXPECT_GT(maxDifference(readBack(dir + "/eq22.exr"), readBack(dir + "/layered.exr")), 0.0);
    // cell=: through an 85 mm f/1.4 focused at 0.6 m the background's radii keep 8 cells of radius, so its
    // fills are merged.
    for (const char* cell : {"1", "16"}) {
        r = runFocustool({"--samplescene:width=480:height=270", "--lens:focal=85:fstop=1.4:focus=0.6",
                          std::string("--defocus:cell=") + cell, "-o:type=float", dir + "/cell" + cell + ".exr"});
        ASSERT_EQ(r.exitCode, 0) << r.err;
    }
    EXPECT_GT(maxDifference(readBack(dir + "/cell1.exr"), readBack(dir + "/cell16.exr")), 0.0);
    for (const char* bad : {"--defocus:method=gather", "--defocus:depthmode=log", "--defocus:depthmode=normalized",
                            "--defocus:units=parsec", "--defocus:coc=2", "--defocus:method=potmesil:matte=1",
                            "--defocus:slab=0"}) {
        r = runFocustool({"--samplescene:width=8:height=8", "--lens:focal=35:fstop=2:focus=2", bad});
        EXPECT_EQ(r.exitCode, 1) << bad;
        EXPECT_EQ(lineCount(r.err), 1) << bad << ": " << r.err;
    }
}

}  // namespace
