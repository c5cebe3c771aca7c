// --defocus, --psfplot and the colour commands end to end: real files in and out.
#include "test_support.h"

#include <gtest/gtest.h>

#include <OpenImageIO/filesystem.h>
#include <OpenImageIO/imagebufalgo.h>
#include <OpenImageIO/strutil.h>

#include <algorithm>
#include <cmath>

using focus::test::runFocustool;
using focus::test::scratchDir;
using focus::test::readBack;

namespace {

TEST(DefocusCli, RefocusesTheSampleScene)
{
    const std::string dir = scratchDir();
    auto r = runFocustool({"--samplescene:width=160:height=90", "-o", dir + "/pin.exr", "--lens:focal=35:fstop=2:focus=1.1",
                           "--defocus:psf=disc", "-o", dir + "/dof.exr", "-o", dir + "/dof.png"});
    ASSERT_EQ(r.exitCode, 0) << r.err;
    OIIO::ImageBuf pin = readBack(dir + "/pin.exr"), dof = readBack(dir + "/dof.exr");
    EXPECT_EQ(dof.spec().channelnames, pin.spec().channelnames);
    // Depth and id pass through; colour changes where the scene is out of focus.
    EXPECT_EQ(OIIO::ImageBufAlgo::compare(OIIO::ImageBufAlgo::channels(pin, 2, {4, 5}),
                                          OIIO::ImageBufAlgo::channels(dof, 2, {4, 5}), 0.0f, 0.0f)
                  .maxerror,
              0.0);
    const auto diff = OIIO::ImageBufAlgo::compare(OIIO::ImageBufAlgo::channels(pin, 3, {0, 1, 2}),
                                                  OIIO::ImageBufAlgo::channels(dof, 3, {0, 1, 2}), 0.0f, 0.0f);
    EXPECT_GT(diff.maxerror, 0.1);
    EXPECT_TRUE(OIIO::Filesystem::exists(dir + "/dof.png"));
}

TEST(DefocusCli, OutputsKeepTheInputsChannelTypesAndSayWhoMadeThem)
{
    // Half light, float depth with Blender's far value and an id past half's range (both infinite in half).
    const std::string dir = scratchDir(), in = dir + "/render.exr";
    OIIO::ImageSpec spec(16, 8, 6, OIIO::TypeFloat);
    spec.channelnames = {"R", "G", "B", "A", "Z", "IndexOB.X"};
    spec.channelformats = {OIIO::TypeHalf, OIIO::TypeHalf, OIIO::TypeHalf, OIIO::TypeHalf, OIIO::TypeFloat,
                           OIIO::TypeFloat};
    OIIO::ImageBuf render(spec);
    for (int y = 0; y < 8; ++y)
        for (int x = 0; x < 16; ++x) {
            const float pixel[6] = {0.5f, 0.25f, float(x) / 16, 1.0f, x < 8 ? 2.0f : 1e10f, float(x < 8 ? 3 : 70000)};
            render.setpixel(x, y, pixel);
        }
    ASSERT_TRUE(render.write(in));
    auto r = runFocustool({in, "--lens:focal=50:fstop=2:focus=2:sensor=36", "--defocus", "-o", dir + "/out.exr"});
    ASSERT_EQ(r.exitCode, 0) << r.err;
    const OIIO::ImageBuf out = readBack(dir + "/out.exr");
    const OIIO::ImageSpec& written = out.nativespec();
    ASSERT_EQ(written.channelnames, spec.channelnames);
    for (int c = 0; c < 6; ++c)
        EXPECT_EQ(written.channelformat(c), spec.channelformats[size_t(c)]) << written.channelnames[size_t(c)];
    float far[6];
    out.getpixel(15, 4, far, 6);
    EXPECT_EQ(far[4], 1e10f);
    EXPECT_EQ(far[5], 70000.0f);
    EXPECT_TRUE(OIIO::Strutil::starts_with(written.get_string_attribute("Software"), "focustool "))
        << written.get_string_attribute("Software");
    EXPECT_NE(written.get_string_attribute("ImageHistory").find("--defocus -o " + dir + "/out.exr"), std::string::npos)
        << written.get_string_attribute("ImageHistory");
    // Made here, with no input's types: light in half, depth and data in float; -o:type= forces one type.
    r = runFocustool({"--samplescene:width=16:height=8", "-o", dir + "/scene.exr", "-o:type=float", dir + "/all.exr"});
    ASSERT_EQ(r.exitCode, 0) << r.err;
    const OIIO::ImageSpec scene = readBack(dir + "/scene.exr").nativespec(), all = readBack(dir + "/all.exr").nativespec();
    EXPECT_EQ(scene.channelformat(scene.channelindex("R")), OIIO::TypeHalf);
    EXPECT_EQ(scene.channelformat(scene.channelindex("Z")), OIIO::TypeFloat);
    EXPECT_EQ(scene.channelformat(scene.channelindex("id")), OIIO::TypeFloat);
    for (int c = 0; c < all.nchannels; ++c)
        EXPECT_EQ(all.channelformat(c), OIIO::TypeFloat);
}

TEST(DefocusCli, DataListOverridesWhichChannelsAreCarried)
{
    const std::string dir = scratchDir();
    const std::string lens = "--lens:focal=35:fstop=1.4:focus=1.1";
    auto r = runFocustool({"--samplescene:width=96:height=54", "-o:type=float", dir + "/in.exr", lens, "--defocus",
                           "-o:type=float", dir + "/table.exr", dir + "/in.exr", lens, "--defocus:data=none",
                           "-o:type=float", dir + "/none.exr"});
    ASSERT_EQ(r.exitCode, 0) << r.err;
    const OIIO::ImageBuf in = readBack(dir + "/in.exr"), table = readBack(dir + "/table.exr"),
                         none = readBack(dir + "/none.exr");
    const int id = in.spec().channelindex("id");
    const OIIO::ROI ids(0, 96, 0, 54, 0, 1, id, id + 1);
    EXPECT_EQ(OIIO::ImageBufAlgo::compare(in, table, 0.0f, 0.0f, ids).maxerror, 0.0);  // the table: carried
    EXPECT_GT(OIIO::ImageBufAlgo::compare(in, none, 0.0f, 0.0f, ids).maxerror, 0.0);   // data=none: blurred
    r = runFocustool({dir + "/in.exr", lens, "--defocus:data=id,nosuch"});
    EXPECT_EQ(r.exitCode, 1);
    EXPECT_NE(r.err.find("data channel \"nosuch\" is not a channel of the image"), std::string::npos) << r.err;
}

TEST(DefocusCli, NeedsALens)
{
    auto r = runFocustool({"--samplescene:width=8:height=8", "--defocus"});
    EXPECT_EQ(r.exitCode, 1);
    EXPECT_NE(r.err.find("--lens"), std::string::npos) << r.err;
}

TEST(DefocusCli, ALensValueNoneGaveIsRefusedNotDefaulted)
{
    // No focus in --lens and none in the sample scene's header: refused, naming it.
    const std::string dir = scratchDir();
    auto r = runFocustool({"--samplescene:width=16:height=8", "--lens:focal=35:fstop=2", "--defocus", "-o",
                           dir + "/x.exr"});
    EXPECT_EQ(r.exitCode, 1);
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
    EXPECT_NE(r.err.find("focus distance"), std::string::npos) << r.err;
    EXPECT_NE(r.err.find("focus="), std::string::npos) << r.err;
    EXPECT_FALSE(OIIO::Filesystem::exists(dir + "/x.exr"));
    r = runFocustool({"--lensinfo:focal=55:fstop=5.6"});
    EXPECT_EQ(r.exitCode, 1);
    EXPECT_NE(r.err.find("focus distance"), std::string::npos) << r.err;
    // The header of a refocused image holds its lens: --lens need only say what changes.
    ASSERT_EQ(runFocustool({"--samplescene:width=16:height=8", "--lens:focal=35:fstop=2:focus=1.1", "--defocus", "-o",
                            dir + "/a.exr"}).exitCode, 0);
    r = runFocustool({dir + "/a.exr", "--lens:fstop=4", "--defocus", "-o", dir + "/b.exr", "-v"});
    EXPECT_EQ(r.exitCode, 0) << r.err;
    EXPECT_NEAR(readBack(dir + "/b.exr").spec().get_float_attribute("FNumber"), 4.0f, 1e-6f);
    EXPECT_NEAR(readBack(dir + "/b.exr").spec().get_float_attribute("focus"), 1.1f, 1e-6f);
}

TEST(DefocusCli, SensorFitAutoSpansAPortraitFramesHeight)
{
    // A portrait frame: auto (Blender's default) puts the 36 mm along its 24 px height, so it blurs as the
    // horizontal fit with the film back 36 × 12 / 24 = 18 mm.
    const std::string dir = scratchDir();
    const std::vector<std::string> scene = {"--samplescene:width=12:height=24", "--ch", "R,G,B,A,Z"};
    auto run = [&](const std::string& lens, const std::string& out) {
        std::vector<std::string> args = scene;
        for (const std::string& a : {lens, std::string("--defocus"), std::string("--ch"), std::string("R,G,B,A"),
                                     std::string("-o:type=float"), dir + "/" + out})
            args.push_back(a);
        return runFocustool(args).exitCode;
    };
    ASSERT_EQ(run("--lens:focal=35:fstop=1.4:focus=0.5:sensor=36:fit=auto", "auto.exr"), 0);
    ASSERT_EQ(run("--lens:focal=35:fstop=1.4:focus=0.5:sensor=18", "byhand.exr"), 0);
    ASSERT_EQ(run("--lens:focal=35:fstop=1.4:focus=0.5:sensor=36", "width.exr"), 0);
    const OIIO::ImageBuf fit = readBack(dir + "/auto.exr"), byHand = readBack(dir + "/byhand.exr"),
                         width = readBack(dir + "/width.exr");
    EXPECT_EQ(OIIO::ImageBufAlgo::compare(fit, byHand, 0.0f, 0.0f).maxerror, 0.0);
    EXPECT_GT(OIIO::ImageBufAlgo::compare(fit, width, 0.0f, 0.0f).maxerror, 1e-3);
    EXPECT_EQ(runFocustool({"--lensinfo:focal=35:fstop=2:focus=1:fit=sideways"}).exitCode, 1);
}

TEST(DefocusCli, MissingDepthChannelIsNamed)
{
    const std::string dir = scratchDir();
    auto r = runFocustool({"--samplescene:width=8:height=8", "--ch", "R,G,B,A", "--lens:focal=35:fstop=2:focus=2",
                           "--defocus", "-o", dir + "/x.exr"});
    EXPECT_EQ(r.exitCode, 1);
    EXPECT_NE(r.err.find("depth"), std::string::npos) << r.err;
    EXPECT_FALSE(OIIO::Filesystem::exists(dir + "/x.exr"));
}

TEST(DefocusCli, BadModifierValuesAreOneLineErrors)
{
    for (const char* bad : {"--defocus:psf=bogus", "--defocus:blades=2:psf=blades", "--defocus:supersample=0",
                            "--defocus:interp=cubic", "--defocus:aspect=-1"}) {
        auto r = runFocustool({"--samplescene:width=8:height=8", "--lens:focal=35:fstop=2:focus=2", bad});
        EXPECT_EQ(r.exitCode, 1) << bad;
        EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << bad << ": " << r.err;
    }
}

/// A black/white checker encoded sRGB in a PNG, blurred through focustool, must average in linear light.
TEST(DefocusCli, SrgbCheckerBlursToTheLinearLightMean)
{
    const std::string dir = scratchDir();
    OIIO::ImageSpec spec(64, 64, 3, OIIO::TypeUInt8);
    OIIO::ImageBuf checker(spec);
    OIIO::ImageBufAlgo::checker(checker, 1, 1, 1, {1.0f, 1.0f, 1.0f}, {0.0f, 0.0f, 0.0f});
    ASSERT_TRUE(checker.write(dir + "/checker.png"));
    // A uniform depth plane well out of focus: every pixel is a wide average of the checker.
    auto r = runFocustool({dir + "/checker.png", "--ch", "R,G,B,Z=10", "--lens:focal=50:fstop=1:focus=0.2",
                           "--defocus:psf=disc", "-o", dir + "/blur.png", "-o", dir + "/blur.exr"});
    ASSERT_EQ(r.exitCode, 0) << r.err;
    OIIO::ImageBuf png = readBack(dir + "/blur.png"), exr = readBack(dir + "/blur.exr");
    const float linear = exr.getchannel(32, 32, 0, 0), encoded = png.getchannel(32, 32, 0, 0);
    EXPECT_NEAR(linear, 0.5f, 0.01f);
    EXPECT_NEAR(encoded * 255.0f, 188.0f, 2.0f);                // encode(0.5): the linear-light mean
    EXPECT_GT(std::abs(encoded * 255.0f - 127.5f), 50.0f);      // not the mean of the encoded values
}

TEST(DefocusCli, PsfPlotDrawsFigureSeven)
{
    const std::string dir = scratchDir();
    auto r = runFocustool({"--psfplot:u=0,12.566:vmax=18.85:width=400:height=250", "-o", dir + "/fig7.png"});
    ASSERT_EQ(r.exitCode, 0) << r.err;
    OIIO::ImageBuf plot = readBack(dir + "/fig7.png");
    EXPECT_EQ(plot.spec().width, 400);
    EXPECT_EQ(plot.spec().height, 250);
    const auto stats = OIIO::ImageBufAlgo::computePixelStats(plot);
    EXPECT_GT(stats.max[0] - stats.min[0], 0.5f);  // curves and axes were drawn
}

TEST(ColorCli, IsColorSpaceOverridesTheFileDefault)
{
    const std::string dir = scratchDir();
    OIIO::ImageBuf grey(OIIO::ImageSpec(4, 4, 3, OIIO::TypeUInt8));
    OIIO::ImageBufAlgo::fill(grey, {128.0f / 255, 128.0f / 255, 128.0f / 255});
    ASSERT_TRUE(grey.write(dir + "/grey.png"));
    auto r = runFocustool({dir + "/grey.png", "-o", dir + "/default.exr", "--iscolorspace", "raw", dir + "/grey.png",
                           "-o", dir + "/raw.exr", "--tocolorspace", "srgb", "-o", dir + "/encoded.exr"});
    ASSERT_EQ(r.exitCode, 0) << r.err;
    EXPECT_NEAR(readBack(dir + "/default.exr").getchannel(0, 0, 0, 0), 0.2158f, 1e-3f);  // sRGB decoded
    EXPECT_NEAR(readBack(dir + "/raw.exr").getchannel(0, 0, 0, 0), 0.50196f, 1e-3f);     // data: untouched
    r = runFocustool({"--iscolorspace", "marsRGB"});
    EXPECT_EQ(r.exitCode, 1);
    EXPECT_NE(r.err.find("marsRGB"), std::string::npos) << r.err;
    r = runFocustool({"--colorconfig", dir + "/none.ocio", dir + "/grey.png"});
    EXPECT_EQ(r.exitCode, 1);
    EXPECT_NE(r.err.find("none.ocio"), std::string::npos) << r.err;
}

}  // namespace
