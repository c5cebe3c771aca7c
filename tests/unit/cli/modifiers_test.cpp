// The generic modifier readers every command parses with: flags, choices and ranges, each leaving the value
// alone when the key is absent and naming the key when its value is refused.
#include "focus/cli/command.h"

#include <gtest/gtest.h>

#include <limits>

namespace {

focus::Modifiers modifiers(const std::string& text) { return focus::Modifiers::parse("--x" + text, nullptr); }

TEST(Modifiers, FlagsAcceptOneAndZeroInTheirSpellingsOnly)
{
    for (const char* on : {":f=1", ":f=true", ":f=on", ":f"}) {
        bool value = false;
        std::string why;
        EXPECT_TRUE(modifiers(on).getFlag("f", value, &why)) << on << ": " << why;
        EXPECT_TRUE(value) << on;
    }
    for (const char* off : {":f=0", ":f=false", ":f=off"}) {
        bool value = true;
        EXPECT_TRUE(modifiers(off).getFlag("f", value, nullptr)) << off;
        EXPECT_FALSE(value) << off;
    }
    for (const char* bad : {":f=7", ":f=2", ":f=yes", ":f=", ":f=01", ":f=True"}) {
        bool value = true;
        std::string why;
        EXPECT_FALSE(modifiers(bad).getFlag("f", value, &why)) << bad;
        EXPECT_TRUE(value) << bad << " changed the value";
        EXPECT_EQ(why.rfind("modifier f=", 0), 0u) << why;
    }
    bool untouched = true;
    EXPECT_TRUE(modifiers(":g=1").getFlag("f", untouched, nullptr));
    EXPECT_TRUE(untouched);
}

TEST(Modifiers, ChoicesNameEveryChoiceWhenRefused)
{
    std::string value = "fft";
    std::string why;
    EXPECT_TRUE(modifiers(":method=layered").getChoice("method", {"fft", "layered", "potmesil"}, value, &why));
    EXPECT_EQ(value, "layered");
    EXPECT_FALSE(modifiers(":method=Layered").getChoice("method", {"fft", "layered", "potmesil"}, value, &why));
    EXPECT_EQ(why, "modifier method=Layered is not fft, layered or potmesil");
    EXPECT_EQ(value, "layered");
    EXPECT_FALSE(modifiers(":method=x").getChoice("method", {"fft"}, value, &why));
    EXPECT_EQ(why, "modifier method=x is not fft");
    EXPECT_TRUE(modifiers("").getChoice("method", {"fft"}, value, &why));
    EXPECT_EQ(value, "layered");
}

TEST(Modifiers, RangesAreInclusiveAndSayWhichEndIsOpen)
{
    constexpr int most = std::numeric_limits<int>::max();
    int width = 512;
    std::string why;
    EXPECT_TRUE(modifiers(":width=1").getInt("width", width, 1, 64, &why));
    EXPECT_EQ(width, 1);
    EXPECT_TRUE(modifiers(":width=64").getInt("width", width, 1, 64, &why));
    EXPECT_EQ(width, 64);
    EXPECT_FALSE(modifiers(":width=-1").getInt("width", width, 1, 64, &why));
    EXPECT_EQ(why, "modifier width=-1 must be in [1, 64]");
    EXPECT_EQ(width, 64);
    EXPECT_FALSE(modifiers(":seed=-1").getInt("seed", width, 0, most, &why));
    EXPECT_EQ(why, "modifier seed=-1 must be at least 0");
    EXPECT_FALSE(modifiers(":seed=1.5").getInt("seed", width, 0, most, &why));
    EXPECT_NE(why.find("not a whole number"), std::string::npos) << why;

    double tolerance = 0.5;
    EXPECT_FALSE(modifiers(":t=-1").getNumber("t", tolerance, 0.0, std::numeric_limits<double>::max(), &why));
    EXPECT_EQ(why, "modifier t=-1 must be at least 0");
    EXPECT_FALSE(modifiers(":t=3").getNumber("t", tolerance, std::numeric_limits<double>::lowest(), 2.0, &why));
    EXPECT_EQ(why, "modifier t=3 must be at most 2");
    EXPECT_FALSE(modifiers(":t=abc").getNumber("t", tolerance, 0.0, 1.0, &why));
    EXPECT_NE(why.find("not a number"), std::string::npos) << why;
    EXPECT_TRUE(modifiers(":t=0.25").getNumber("t", tolerance, 0.0, 1.0, &why));
    EXPECT_EQ(tolerance, 0.25);
    EXPECT_TRUE(modifiers("").getNumber("t", tolerance, 0.0, 0.1, &why));
    EXPECT_EQ(tolerance, 0.25);
}

TEST(Modifiers, AKeyGivenTwiceIsRefused)
{
    focus::Modifiers m;
    std::string command, why;
    EXPECT_FALSE(focus::Modifiers::parse("--defocus:psf=disc:psf=lommel", &command, m, &why));
    EXPECT_EQ(command, "--defocus");
    EXPECT_EQ(why, "modifier psf is given twice (psf=disc, psf=lommel)");
    EXPECT_TRUE(focus::Modifiers::parse("--defocus:psf=disc:blades=6", &command, m, &why));
    EXPECT_EQ(m.get("blades"), "6");
}

}  // namespace
