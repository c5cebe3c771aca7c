// focustool as users run it: real files in, real files out, exit codes and one-line errors.
#include "test_support.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <sys/stat.h>
#include <tuple>

#include <OpenImageIO/filesystem.h>
#include <OpenImageIO/imagebufalgo.h>

using focus::test::runFocustool;
using focus::test::scratchDir;
using focus::test::lineCount;

namespace {

TEST(Focustool, LensInfoPrintsTable1RowAsJson)
{
    auto r = runFocustool({"--lensinfo:focal=55:fstop=5.6:focus=2000:units=mm"});
    ASSERT_EQ(r.exitCode, 0) << r.err;
    const auto j = nlohmann::json::parse(r.out);
    EXPECT_NEAR(j.at("hyperfocal_mm").get<double>(), 9821.4, 0.1);
    EXPECT_NEAR(j.at("near_mm").get<double>(), 1662, 1.0);
    EXPECT_NEAR(j.at("far_mm").get<double>(), 2511, 1.0);
    EXPECT_NEAR(j.at("depth_of_field_mm").get<double>(), 849, 1.5);
}

TEST(Focustool, RunsTheSameWithTheHeapTunedAndWithout)
{
    // A whole-frame pass makes focustool run itself again with glibc's heap tuned (tuned_heap.h): argv must
    // survive the exec, a user's own GLIBC_TUNABLES be kept, and FOCUS_TUNED_HEAP=0 skip it, all giving the
    // same bytes.
    const std::string dir = scratchDir();
    const auto defocus = [&](const std::string& name, const std::vector<std::string>& env) {
        const std::string out = dir + "/" + name + " refocused.exr";  // a space in an argument, across the exec
        const auto r = runFocustool({focus::test::sample("scene.exr"), "--lens:focal=50:fstop=2.8:focus=2",
                                     "--defocus:psf=disc", "-o", out}, env);
        EXPECT_EQ(r.exitCode, 0) << name << ": " << r.err;
        return out;
    };
    const std::string plain = defocus("plain", {});
    for (const auto& [name, env] : std::vector<std::pair<std::string, std::vector<std::string>>>{
             {"optout", {"FOCUS_TUNED_HEAP=0"}},
             {"theirs", {"GLIBC_TUNABLES=glibc.malloc.tcache_count=0"}},
             {"off", {"GLIBC_TUNABLES=glibc.malloc.hugetlb=0"}}}) {
        OIIO::ImageBuf a(plain), b(defocus(name, env));
        const auto diff = OIIO::ImageBufAlgo::compare(a, b, 0.0f, 0.0f);
        EXPECT_FALSE(diff.error) << name;
        EXPECT_EQ(diff.maxerror, 0.0) << name;
    }
}

TEST(Focustool, LensInfoFarLimitIsNullBeyondHyperfocal)
{
    auto r = runFocustool({"--lensinfo:focal=55:fstop=22:focus=3"});  // metres by default; H = 2.5 m
    ASSERT_EQ(r.exitCode, 0) << r.err;
    const auto j = nlohmann::json::parse(r.out);
    EXPECT_TRUE(j.at("far_mm").is_null());
    EXPECT_TRUE(j.at("depth_of_field_mm").is_null());
    EXPECT_NEAR(j.at("focus_distance_mm").get<double>(), 3000.0, 1e-9);
}

TEST(Focustool, LensInfoFollowsAnEarlierLens)
{
    auto r = runFocustool({"--lens:focal=55:fstop=11:focus=980:units=mm", "--lensinfo"});
    ASSERT_EQ(r.exitCode, 0) << r.err;
    EXPECT_NEAR(nlohmann::json::parse(r.out).at("far_mm").get<double>(), 1219, 1.0);
}

TEST(Focustool, HelpListsEveryCommand)
{
    auto r = runFocustool({"--help"});
    ASSERT_EQ(r.exitCode, 0);
    for (const char* c : {"-i", "-o", "--ch", "--info", "--lens", "--lensinfo", "--samplescene", "-v", "-q"})
        EXPECT_NE(r.out.find(c), std::string::npos) << c;
}

TEST(Focustool, UnknownModifierIsAOneLineError)
{
    auto r = runFocustool({"--lensinfo:focal=55:fstpo=2"});
    EXPECT_EQ(r.exitCode, 1);
    EXPECT_EQ(lineCount(r.err), 1) << r.err;
    EXPECT_NE(r.err.find("fstpo"), std::string::npos) << r.err;
}

TEST(Focustool, BadLensValueIsNamed)
{
    auto r = runFocustool({"--lensinfo:focal=55:fstop=0:focus=2"});
    EXPECT_EQ(r.exitCode, 1);
    EXPECT_NE(r.err.find("f-number"), std::string::npos) << r.err;
    r = runFocustool({"--lensinfo:focal=55:fstop=2:focus=abc"});
    EXPECT_EQ(r.exitCode, 1);
    EXPECT_NE(r.err.find("focus=abc"), std::string::npos) << r.err;
}

TEST(Focustool, MissingInputNamesTheFileAndWritesNothing)
{
    const std::string dir = scratchDir();
    auto r = runFocustool({dir + "/nope.exr", "-o", dir + "/out.exr"});
    EXPECT_EQ(r.exitCode, 1);
    EXPECT_EQ(lineCount(r.err), 1) << r.err;
    EXPECT_NE(r.err.find("nope.exr"), std::string::npos) << r.err;
    EXPECT_FALSE(OIIO::Filesystem::exists(dir + "/out.exr"));
}

TEST(Focustool, UnwritableOutputLeavesNoFileBehind)
{
    const std::string dir = scratchDir();
    auto r = runFocustool({"--samplescene:width=16:height=8", "-o", dir + "/missing/out.exr"});
    EXPECT_EQ(r.exitCode, 1);
    EXPECT_NE(r.err.find("missing/out.exr"), std::string::npos) << r.err;
    std::vector<std::string> left;
    OIIO::Filesystem::get_directory_entries(dir, left, true);
    EXPECT_TRUE(left.empty());
}

TEST(Focustool, SampleSceneRoundTripsThroughExrAndPng)
{
    const std::string dir = scratchDir();
    auto r = runFocustool({"--samplescene:width=64:height=36", "-o", dir + "/s.exr", "-o", dir + "/s.png"});
    ASSERT_EQ(r.exitCode, 0) << r.err;
    OIIO::ImageBuf exr(dir + "/s.exr"), png(dir + "/s.png");
    ASSERT_TRUE(exr.read()) << exr.geterror();
    ASSERT_TRUE(png.read()) << png.geterror();
    EXPECT_EQ(exr.spec().channelnames, (std::vector<std::string>{"R", "G", "B", "A", "Z", "id"}));
    EXPECT_EQ(png.spec().nchannels, 4);  // PNG keeps R, G, B, A only
    // Depth is metres along the axis: the floor and spheres are nearer than the wall at 6 m.
    const auto stats = OIIO::ImageBufAlgo::computePixelStats(exr);
    EXPECT_GT(stats.min[4], 0.5f);
    EXPECT_LE(stats.max[4], 6.01f);
    std::vector<std::string> left;
    OIIO::Filesystem::get_directory_entries(dir, left, true);
    EXPECT_EQ(left.size(), 2u) << "temporary files left behind";
}

TEST(Focustool, BundledSampleIsReproducedByItsGenerator)
{
    const std::string sample = std::string(FOCUS_SOURCE_DIR) + "/samples/scene.exr";
    const std::string dir = scratchDir();
    auto r = runFocustool({"--samplescene", "-o", dir + "/scene.exr"});
    ASSERT_EQ(r.exitCode, 0) << r.err;
    OIIO::ImageBuf a(sample), b(dir + "/scene.exr");
    const auto cmp = OIIO::ImageBufAlgo::compare(a, b, 0.0f, 0.0f);
    EXPECT_FALSE(cmp.error) << a.geterror() << b.geterror();
    EXPECT_EQ(cmp.maxerror, 0.0) << "regenerate samples/scene.exr with samples/make_samples.sh";
}

TEST(Focustool, ChannelSelectionRenamesAndFills)
{
    const std::string dir = scratchDir();
    auto r = runFocustool({"--samplescene:width=8:height=4", "--ch", "R,G,B,A=0.5,depth.Z=Z", "-o:type=float",
                           dir + "/c.exr", "--info"});
    ASSERT_EQ(r.exitCode, 0) << r.err;
    OIIO::ImageBuf c(dir + "/c.exr");
    ASSERT_TRUE(c.read());
    EXPECT_EQ(c.spec().channelnames, (std::vector<std::string>{"R", "G", "B", "A", "depth.Z"}));
    EXPECT_FLOAT_EQ(c.getchannel(3, 2, 0, 3), 0.5f);
    EXPECT_GT(c.getchannel(3, 2, 0, 4), 0.5f);
    EXPECT_NE(r.out.find("depth.Z"), std::string::npos) << r.out;
    r = runFocustool({"--samplescene:width=8:height=4", "--ch", "R,nothere"});
    EXPECT_EQ(r.exitCode, 1);
    EXPECT_NE(r.err.find("nothere"), std::string::npos);
}

const std::string kPluginFile = std::string(FOCUS_TEST_PLUGIN_DIR) + "/focus_test_plugin.so";

/// A folder of its own holding a copy of the test plugin, both with the given permissions.
std::string pluginFolder(mode_t folderMode, mode_t fileMode)
{
    const std::string dir = scratchDir() + "/plugins";
    std::string why;
    EXPECT_TRUE(OIIO::Filesystem::create_directory(dir, why)) << why;
    EXPECT_TRUE(OIIO::Filesystem::copy(kPluginFile, dir + "/hello.so", why)) << why;
    EXPECT_EQ(chmod((dir + "/hello.so").c_str(), fileMode), 0);
    EXPECT_EQ(chmod(dir.c_str(), folderMode), 0);
    return dir;
}

TEST(Focustool, InfoGivesAnOverscanWindowsSizeAndOrigin)
{
    const std::string dir = scratchDir();
    OIIO::ImageSpec spec(20, 12, 4, OIIO::TypeHalf);
    spec.x = spec.y = -2;
    spec.full_width = 16, spec.full_height = 8;
    ASSERT_TRUE(OIIO::ImageBuf(spec).write(dir + "/overscan.exr"));
    const auto r = runFocustool({dir + "/overscan.exr", "--info"});
    ASSERT_EQ(r.exitCode, 0) << r.err;
    EXPECT_NE(r.out.find("data window: 20 x 12 at (-2, -2); display window: 16 x 8 at (0, 0)"), std::string::npos)
        << r.out;
}

TEST(Focustool, CameraHelpSaysWhatItDoesWithoutAFocalLength)
{
    auto r = runFocustool({"--help"});
    ASSERT_EQ(r.exitCode, 0) << r.err;
    EXPECT_EQ(r.out.find("else 50"), std::string::npos);
    EXPECT_NE(r.out.find("focal length, mm (default: the header's; without one it must be given)"), std::string::npos);
    r = runFocustool({"--camera:fstop=2:focus=3", "--lensinfo"});
    EXPECT_EQ(r.exitCode, 1);
    EXPECT_NE(r.err.find("no focal length (focalLength): give :focal="), std::string::npos) << r.err;
}

TEST(Focustool, VerboseAfterTheInputStillDescribesIt)
{
    const std::string dir = scratchDir();
    ASSERT_EQ(runFocustool({"--samplescene:width=8:height=4", "-o", dir + "/in.exr"}).exitCode, 0);
    const auto r = runFocustool({dir + "/in.exr", "-v", "-o", dir + "/out.exr"});
    ASSERT_EQ(r.exitCode, 0) << r.err;
    EXPECT_NE(r.err.find("read " + dir + "/in.exr"), std::string::npos) << r.err;
    EXPECT_NE(r.err.find("wrote " + dir + "/out.exr"), std::string::npos) << r.err;
}

TEST(Focustool, RunTimePluginFromPluginPath)
{
    auto r = runFocustool({"--samplescene:width=4:height=4", "--hello:name=plugin"},
                          {"FOCUS_PLUGIN_PATH=" + pluginFolder(0755, 0755)});
    ASSERT_EQ(r.exitCode, 0) << r.err;
    EXPECT_EQ(r.out, "hello plugin (1 on the stack)\n");
    EXPECT_EQ(r.err, "");
    r = runFocustool({"--hello"});
    EXPECT_NE(r.exitCode, 0);  // not loaded without the path
}

TEST(Focustool, PluginsLoadOnceAndOnlyForACommandNoBuiltInProvides)
{
    const std::string plugins = pluginFolder(0755, 0755);
    const std::string log = scratchDir() + "/loads.txt";
    const std::vector<std::string> env{"FOCUS_PLUGIN_PATH=" + plugins, "FOCUS_TEST_PLUGIN_LOG=" + log};
    auto loads = [&] {
        const int n = lineCount(focus::test::fileContents(log));
        OIIO::Filesystem::remove(log);
        return n;
    };
    EXPECT_EQ(runFocustool({"--version"}, env).exitCode, 0);
    EXPECT_EQ(runFocustool({"--lensinfo:focal=50:fstop=2:focus=3"}, env).exitCode, 0);
    EXPECT_EQ(loads(), 0) << "loaded for built-in commands";
    auto r = runFocustool({"--help"}, env);
    EXPECT_NE(r.out.find("--hello"), std::string::npos) << "the help lists the plugins' commands";
    EXPECT_EQ(loads(), 1);
    // A whole-frame command runs focustool again with its heap tuned: the plugin is loaded in that run only.
    r = runFocustool({"--samplescene:width=8:height=4", "--hello", "--lens:focal=50:fstop=2:focus=3", "--defocus"},
                     env);
    EXPECT_EQ(r.exitCode, 0) << r.err;
    EXPECT_EQ(loads(), 1);
}

TEST(Focustool, PluginPathSkipsRelativeEntriesWithAWarning)
{
    // The relative entry names the plugin's folder from where focustool starts, yet is not searched.
    const std::string relative = std::filesystem::relative(pluginFolder(0755, 0755)).string();
    ASSERT_FALSE(relative.empty());
    ASSERT_NE(relative[0], '/');
    const auto r = runFocustool({"--hello"}, {"FOCUS_PLUGIN_PATH=" + relative});
    EXPECT_EQ(r.exitCode, 2) << r.err;
    EXPECT_NE(r.err.find("focustool: warning: skipping the FOCUS_PLUGIN_PATH entry '" + relative
                         + "': not an absolute path"),
              std::string::npos)
        << r.err;
}

TEST(Focustool, PluginsOthersCanWriteAreSkippedWithAWarning)
{
    for (const auto& [folderMode, fileMode, named] : std::vector<std::tuple<mode_t, mode_t, std::string>>{
             {0755, 0666, "/hello.so: it is writable by its group or by others"},
             {0755, 0775, "/hello.so: it is writable by its group or by others"},
             {0777, 0755, "/plugins: it is writable by its group or by others"}}) {
        const std::string plugins = pluginFolder(folderMode, fileMode);
        const auto r = runFocustool({"--hello"}, {"FOCUS_PLUGIN_PATH=" + plugins});
        EXPECT_EQ(r.exitCode, 2) << named << ": " << r.err;
        EXPECT_NE(r.err.find("focustool: warning: skipping the plugin"), std::string::npos) << r.err;
        EXPECT_NE(r.err.find(named), std::string::npos) << r.err;
        chmod(plugins.c_str(), 0755);  // so the scratch folder can be removed
    }
}

}  // namespace
