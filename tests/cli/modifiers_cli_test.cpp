// Every command reads its modifiers with the same readers: a flag is 0 or 1 (or false/true, off/on) for every
// command alike, a choice one of its names, a number within its range; a refused value is one line naming the
// modifier, status 1, and nothing written.
#include "test_support.h"

#include <gtest/gtest.h>

#include <OpenImageIO/filesystem.h>
#include <OpenImageIO/imagebufalgo.h>

using focus::test::lineCount;
using focus::test::runFocustool;
using focus::test::scratchDir;

namespace {

const std::string kScene = "--samplescene:width=24:height=12";
const std::string kLens = "--lens:focal=50:fstop=2:focus=3";

struct Refused {
    std::vector<std::string> args;
    std::string named;  ///< what the error line must name
};

void PrintTo(const Refused& refused, std::ostream* os)
{
    for (const std::string& a : refused.args)
        *os << a << " ";
}

class RefusedModifier : public ::testing::TestWithParam<Refused> {};

TEST_P(RefusedModifier, IsOneLineNamingItAndWritesNothing)
{
    const std::string out = scratchDir() + "/out.exr";
    std::vector<std::string> args = GetParam().args;
    args.insert(args.end(), {"-o", out});
    const auto r = runFocustool(args);
    EXPECT_EQ(r.exitCode, 1) << r.err;
    EXPECT_EQ(lineCount(r.err), 1) << r.err;
    EXPECT_NE(r.err.find(GetParam().named), std::string::npos) << r.err;
    EXPECT_FALSE(OIIO::Filesystem::exists(out));
}

const std::string kPotmesil = std::string(FOCUS_SOURCE_DIR) + "/samples/potmesil.json";

INSTANTIATE_TEST_SUITE_P(
    EveryCommand, RefusedModifier,
    ::testing::Values(
        // flags, every one alike
        Refused{{kScene, kLens, "--defocus:infill=7"}, "infill=7"},
        Refused{{kScene, kLens, "--defocus:coc=2"}, "coc=2"},
        Refused{{kScene, kLens, "--defocus:matte=yes"}, "matte=yes"},
        Refused{{kScene, kLens, "--defocus:zpremult=7"}, "zpremult=7"},
        Refused{{kScene, kLens, "--defocus:method=potmesil:normalize=7"}, "normalize=7"},
        Refused{{kScene, kLens, "--refocus:adaptive=2"}, "adaptive=2"},
        Refused{{kScene, kLens, "--refocus:adaptive=1:refine=7"}, "refine=7"},
        Refused{{kScene, kLens, "--refocus:adaptive=1:check=7"}, "check=7"},
        // choices
        Refused{{kScene, kLens, "--defocus:psf=star"}, "psf=star"},
        Refused{{kScene, kLens, "--defocus:cell=3"}, "cell=3"},
        Refused{{kScene, kLens, "--defocus:cell=32"}, "cell=32"},
        Refused{{kScene, kLens, "--defocus:interp=cubic"}, "interp=cubic"},
        Refused{{kScene, kLens, "--defocus:nonfinite=keep"}, "nonfinite=keep"},
        Refused{{kScene, kLens, "--defocus:depthmode=log"}, "depthmode=log"},
        Refused{{kScene, "--lens:focal=50:fstop=2:focus=3:model=thick"}, "model=thick"},
        Refused{{kScene, "--lens:focal=50:fstop=2:focus=3:units=km"}, "units=km"},
        Refused{{kScene, "--camera:units=km"}, "units=km"},
        Refused{{"--scene", kPotmesil, "--render:mode=fisheye"}, "mode=fisheye"},
        Refused{{"--scene", kPotmesil, "--render:mode=deep:hits=some"}, "hits=some"},
        // ranges
        Refused{{kScene, kLens, "--refocus:tolerance=-1"}, "tolerance=-1"},
        Refused{{kScene, kLens, "--refocus:seed=-1"}, "seed=-1"},
        Refused{{kScene, kLens, "--refocus:spp=2000000"}, "spp=2000000"},
        Refused{{kScene, kLens, "--defocus:blades=2"}, "blades=2"},
        Refused{{"--scene", kPotmesil, "--render:width=0"}, "width=0"},
        Refused{{"--scene", kPotmesil, "--render:width=-1:height=32"}, "width=-1"},
        Refused{{"--scene", kPotmesil, "--render:seed=-1"}, "seed=-1"},
        Refused{{"--samplescene:supersample=1000"}, "supersample=1000"},
        Refused{{"--samplescene:width=0"}, "width=0"},
        Refused{{"--psfplot:width=100000"}, "width=100000"},
        Refused{{kScene, kScene, "--mosaic:count=0", "2"}, "count=0"},
        Refused{{kScene, "--mosaic:pad=-1", "1"}, "pad=-1"}));

TEST(Modifiers, RefusedValuesOfMakefogAndInputsNameTheModifier)
{
    const std::string dir = scratchDir();
    auto r = runFocustool({"--makefog:shape=cone", dir + "/fog.vdb"});
    EXPECT_EQ(r.exitCode, 1);
    EXPECT_NE(r.err.find("shape=cone"), std::string::npos) << r.err;
    r = runFocustool({"--makefog:seed=-1", dir + "/fog.vdb"});
    EXPECT_EQ(r.exitCode, 1);
    EXPECT_NE(r.err.find("seed=-1"), std::string::npos) << r.err;
    EXPECT_FALSE(OIIO::Filesystem::exists(dir + "/fog.vdb"));
    ASSERT_EQ(runFocustool({kScene, "-o", dir + "/in.exr"}).exitCode, 0);
    r = runFocustool({"-i:subimage=-1", dir + "/in.exr"});
    EXPECT_EQ(r.exitCode, 1);
    EXPECT_NE(r.err.find("subimage=-1"), std::string::npos) << r.err;
}

TEST(Modifiers, EverySpellingOfAFlagGivesTheSameResult)
{
    const std::string dir = scratchDir();
    auto defocus = [&](const std::string& infill, const std::string& name) {
        const std::string out = dir + "/" + name + ".exr";
        const auto r = runFocustool({kScene, kLens, "--defocus:method=layered:infill=" + infill, "-o:type=float", out});
        EXPECT_EQ(r.exitCode, 0) << infill << ": " << r.err;
        return focus::test::readBack(out);
    };
    const OIIO::ImageBuf off = defocus("0", "zero"), offWord = defocus("off", "off"), falseWord = defocus("false", "false");
    const OIIO::ImageBuf on = defocus("1", "one"), onWord = defocus("on", "on");
    auto same = [](const OIIO::ImageBuf& a, const OIIO::ImageBuf& b) {
        return OIIO::ImageBufAlgo::compare(a, b, 0.0f, 0.0f).maxerror == 0.0;
    };
    EXPECT_TRUE(same(off, offWord));
    EXPECT_TRUE(same(off, falseWord));
    EXPECT_TRUE(same(on, onWord));
}

}  // namespace
