// Tests src/io/color.cpp against the shipped configs/focus.ocio, on real files where files are involved.
#include "focus/color.h"

#include <gtest/gtest.h>

#include <OpenColorIO/OpenColorIO.h>
#include <OpenImageIO/filesystem.h>
#include <OpenImageIO/imagebufalgo.h>
#include <cmath>
#include <cstdlib>
#include <fstream>

#include "test_support.h"

namespace focus {
namespace {

const std::string kShippedConfig = std::string(FOCUS_SOURCE_DIR) + "/configs/focus.ocio";

// IEC 61966-2-1, written out independently of the config.
float srgbDecode(float v) { return v <= 0.04045f ? v / 12.92f : std::pow((v + 0.055f) / 1.055f, 2.4f); }
float srgbEncode(float l) { return l <= 0.0031308f ? l * 12.92f : 1.055f * std::pow(l, 1.0f / 2.4f) - 0.055f; }

std::shared_ptr<const ColorConfig> shippedConfig()
{
    std::string error;
    auto config = ColorConfig::load(kShippedConfig, &error);
    EXPECT_TRUE(config) << error;
    return config;
}

/// Sets (or, with nullptr, unsets) an environment variable for one scope and restores it after.
class ScopedEnv {
public:
    ScopedEnv(const char* name, const char* value) : name_(name)
    {
        const char* old = std::getenv(name);
        hadOld_ = old != nullptr;
        old_ = old ? old : "";
        value ? setenv(name, value, 1) : unsetenv(name);
    }
    ~ScopedEnv() { hadOld_ ? setenv(name_.c_str(), old_.c_str(), 1) : unsetenv(name_.c_str()); }

private:
    std::string name_, old_;
    bool hadOld_ = false;
};

/// A 1-row RGB image holding `values` as grey pixels.
OIIO::ImageBuf greyRamp(const std::vector<float>& values)
{
    OIIO::ImageBuf buf = test::makeImage(int(values.size()), 1, {"R", "G", "B"});
    for (int x = 0; x < int(values.size()); ++x) {
        float pixel[3] = {values[x], values[x], values[x]};
        buf.setpixel(x, 0, pixel);
    }
    return buf;
}

/// The mean of each 2×2 block: the smallest box blur, done by hand so nothing else filters.
OIIO::ImageBuf boxAverage2x2(const OIIO::ImageBuf& src)
{
    const OIIO::ImageSpec& s = src.spec();
    OIIO::ImageBuf dst(OIIO::ImageSpec(s.width / 2, s.height / 2, s.nchannels, OIIO::TypeFloat));
    std::vector<float> mean(s.nchannels);
    for (int y = 0; y < s.height / 2; ++y)
        for (int x = 0; x < s.width / 2; ++x) {
            for (int c = 0; c < s.nchannels; ++c)
                mean[c] = (src.getchannel(2 * x, 2 * y, 0, c) + src.getchannel(2 * x + 1, 2 * y, 0, c)
                           + src.getchannel(2 * x, 2 * y + 1, 0, c) + src.getchannel(2 * x + 1, 2 * y + 1, 0, c))
                          / 4;
            dst.setpixel(x, y, mean.data());
        }
    return dst;
}

float meanOfChannel(const OIIO::ImageBuf& buf, int channel)
{
    auto stats = OIIO::ImageBufAlgo::computePixelStats(buf);
    return float(stats.avg[channel]);
}

TEST(ColorConfig, ShippedConfigLoadsAndValidates)
{
    auto config = shippedConfig();
    ASSERT_TRUE(config);
    EXPECT_EQ(config->path(), kShippedConfig);
    EXPECT_FALSE(ColorConfig::bundledConfigPath().empty());
    EXPECT_TRUE(OIIO::Filesystem::is_regular(ColorConfig::bundledConfigPath()));
    EXPECT_NO_THROW(OCIO_NAMESPACE::Config::CreateFromFile(kShippedConfig.c_str())->validate());
    if (std::system("command -v ociocheck >/dev/null 2>&1") == 0) {
        std::string log = test::scratchDir() + "/ociocheck.txt";
        int rc = std::system(("ociocheck --iconfig '" + kShippedConfig + "' >'" + log + "' 2>&1").c_str());
        std::ifstream in(log);
        std::string report((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
        EXPECT_EQ(rc, 0) << report;
        EXPECT_NE(report.find("passed"), std::string::npos) << report;
        EXPECT_EQ(report.find("ERROR"), std::string::npos) << report;
    }
}

TEST(ColorConfig, ResolvesNamesAliasesAndRoles)
{
    auto config = shippedConfig();
    ASSERT_TRUE(config);
    EXPECT_EQ(config->resolve("srgb"), "srgb");
    EXPECT_EQ(config->resolve("sRGB"), "srgb");           // what OIIO reports for PNG and JPEG
    EXPECT_EQ(config->resolve("Linear"), "lin_rec709");   // what OIIO reports for EXR
    EXPECT_EQ(config->resolve("scene_linear"), "lin_rec709");
    EXPECT_EQ(config->resolve("data"), "raw");
    EXPECT_EQ(config->resolve("ACEScg"), "acescg");
    EXPECT_EQ(config->resolve("no such space"), "");
    EXPECT_EQ(config->resolve(""), "");
}

TEST(ColorConfig, SrgbTransferMatchesTheAnalyticCurveBothWays)
{
    auto config = shippedConfig();
    ASSERT_TRUE(config);
    const std::vector<float> values = {0.0f, 0.001f, 0.02f, 0.04045f, 0.05f, 0.2f, 0.5f, 0.735357f, 0.9f, 1.0f};
    OIIO::ImageBuf ramp = greyRamp(values), decoded, encoded;
    ASSERT_TRUE(config->convert(decoded, ramp, "srgb", "scene_linear")) << decoded.geterror();
    ASSERT_TRUE(config->convert(encoded, ramp, "scene_linear", "srgb")) << encoded.geterror();
    EXPECT_EQ(decoded.spec().format, OIIO::TypeFloat);
    for (int x = 0; x < int(values.size()); ++x)
        for (int c = 0; c < 3; ++c) {
            EXPECT_NEAR(decoded.getchannel(x, 0, 0, c), srgbDecode(values[x]), 1e-5) << "decode " << values[x];
            EXPECT_NEAR(encoded.getchannel(x, 0, 0, c), srgbEncode(values[x]), 1e-5) << "encode " << values[x];
        }
}

TEST(ColorConfig, OtherSpacesKeepWhiteAndFollowTheirCurves)
{
    auto config = shippedConfig();
    ASSERT_TRUE(config);
    OIIO::ImageBuf white = greyRamp({1.0f}), out;
    for (const char* space : {"acescg", "aces2065_1", "lin_p3"}) {
        ASSERT_TRUE(config->convert(out, white, space, "lin_rec709")) << out.geterror();
        for (int c = 0; c < 3; ++c)
            EXPECT_NEAR(out.getchannel(0, 0, 0, c), 1.0f, 1e-5) << space;
    }
    // ACEScct codes 18% grey as 0.4135884 (S-2016-001); BT.1886 with black at zero is a pure 2.4 power.
    OIIO::ImageBuf grey = greyRamp({0.4135884f}), mid = greyRamp({0.5f}), lin, display;
    ASSERT_TRUE(config->convert(lin, grey, "ACEScct", "lin_rec709")) << lin.geterror();
    ASSERT_TRUE(config->convert(display, mid, "rec709", "lin_rec709")) << display.geterror();
    for (int c = 0; c < 3; ++c) {
        EXPECT_NEAR(lin.getchannel(0, 0, 0, c), 0.18f, 1e-5);
        EXPECT_NEAR(display.getchannel(0, 0, 0, c), std::pow(0.5f, 2.4f), 1e-5);
    }
}

TEST(ColorConfig, BlurringAnSrgbCheckerAveragesLightNotCodeValues)
{
    auto config = shippedConfig();
    ASSERT_TRUE(config);
    // A one-pixel black/white checker, 0 and 255 in an 8-bit PNG.
    OIIO::ImageBuf checker(OIIO::ImageSpec(8, 8, 3, OIIO::TypeUInt8));
    OIIO::ImageBufAlgo::checker(checker, 1, 1, 1, {0.0f, 0.0f, 0.0f}, {1.0f, 1.0f, 1.0f});
    std::string file = test::scratchDir() + "/checker.png";
    ASSERT_TRUE(checker.write(file)) << checker.geterror();

    OIIO::ImageBuf read(file);
    ASSERT_TRUE(read.read(0, 0, true, OIIO::TypeFloat)) << read.geterror();
    std::string encoding = defaultColorSpaceForFile(file, read.nativespec(), *config);
    EXPECT_EQ(encoding, "srgb");

    OIIO::ImageBuf linear, blurredEncoded;
    ASSERT_TRUE(config->convert(linear, read, encoding, "scene_linear")) << linear.geterror();
    ASSERT_TRUE(config->convert(blurredEncoded, boxAverage2x2(linear), "scene_linear", encoding))
        << blurredEncoded.geterror();
    float lightMean = meanOfChannel(boxAverage2x2(linear), 0);
    float blurredInLight = meanOfChannel(blurredEncoded, 0);
    float codeValueMean = meanOfChannel(boxAverage2x2(read), 0);
    ::testing::Test::RecordProperty("linear_light_mean", std::to_string(lightMean));
    ::testing::Test::RecordProperty("blurred_in_light_encoded", std::to_string(blurredInLight));
    ::testing::Test::RecordProperty("code_value_mean", std::to_string(codeValueMean));

    EXPECT_NEAR(lightMean, 0.5f, 1e-6);
    EXPECT_NEAR(blurredInLight, srgbEncode(0.5f), 1e-5);
    EXPECT_EQ(std::lround(blurredInLight * 255), 188);
    EXPECT_NEAR(codeValueMean, 0.5f, 1e-6);
    EXPECT_GT(blurredInLight - codeValueMean, 0.2f);
}

TEST(ColorConfig, AlphaDepthAndDataChannelsPassThrough)
{
    auto config = shippedConfig();
    ASSERT_TRUE(config);
    const std::vector<std::string> channels = {"R", "G", "B", "A", "Z", "id", "depth.Z", "diffuse.R", "diffuse.G",
                                               "diffuse.B"};
    OIIO::ImageBuf src = test::makeImage(4, 3, channels);
    OIIO::ImageBufAlgo::noise(src, "uniform", 0.05f, 0.95f, false, 7);
    std::string file = test::scratchDir() + "/layers.exr";
    test::writeExr(src, file);
    OIIO::ImageBuf read(file);
    ASSERT_TRUE(read.read(0, 0, true, OIIO::TypeFloat)) << read.geterror();

    OIIO::ImageBuf dst;
    ASSERT_TRUE(config->convert(dst, read, "srgb", "lin_rec709")) << dst.geterror();
    ASSERT_EQ(dst.spec().channelnames, read.spec().channelnames);
    for (int c = 0; c < read.nchannels(); ++c) {
        const std::string& name = read.spec().channel_name(c);
        bool colour = name == "R" || name == "G" || name == "B" || name.rfind("diffuse.", 0) == 0;
        for (int y = 0; y < 3; ++y)
            for (int x = 0; x < 4; ++x) {
                float before = read.getchannel(x, y, 0, c), after = dst.getchannel(x, y, 0, c);
                if (colour)
                    EXPECT_GT(std::abs(after - before), 1e-3) << name;
                else
                    EXPECT_EQ(after, before) << name;
            }
    }
}

TEST(ColorConfig, PremultipliedColourIsConvertedUnpremultipliedAndRoundTrips)
{
    auto config = shippedConfig();
    ASSERT_TRUE(config);
    const std::vector<float> alphas = {1.0f, 0.75f, 0.5f, 0.1f, 0.01f}, straight = {0.9f, 0.5f, 0.2f};
    OIIO::ImageBuf src = test::makeImage(int(alphas.size()), 1, {"R", "G", "B", "A"});
    for (int x = 0; x < int(alphas.size()); ++x) {
        float pixel[4] = {straight[0] * alphas[x], straight[1] * alphas[x], straight[2] * alphas[x], alphas[x]};
        src.setpixel(x, 0, pixel);
    }
    OIIO::ImageBuf linear, back;
    ASSERT_TRUE(config->convert(linear, src, "srgb", "linear")) << linear.geterror();
    ASSERT_TRUE(config->convert(back, linear, "linear", "srgb")) << back.geterror();
    for (int x = 0; x < int(alphas.size()); ++x) {
        EXPECT_EQ(linear.getchannel(x, 0, 0, 3), alphas[x]);
        for (int c = 0; c < 3; ++c) {
            EXPECT_NEAR(linear.getchannel(x, 0, 0, c), alphas[x] * srgbDecode(straight[c]), 1e-5) << alphas[x];
            EXPECT_NEAR(back.getchannel(x, 0, 0, c), src.getchannel(x, 0, 0, c), 1e-5) << alphas[x];
        }
    }
}

TEST(ColorConfig, ZeroAlphaColourIsConvertedAsItIs)
{
    auto config = shippedConfig();
    ASSERT_TRUE(config);
    OIIO::ImageBuf src = test::makeImage(1, 1, {"R", "G", "B", "A"}), dst;
    float glow[4] = {0.5f, 0.5f, 0.5f, 0.0f};  // additive light with no coverage
    src.setpixel(0, 0, glow);
    ASSERT_TRUE(config->convert(dst, src, "srgb", "linear")) << dst.geterror();
    EXPECT_NEAR(dst.getchannel(0, 0, 0, 0), srgbDecode(0.5f), 1e-5);
    EXPECT_EQ(dst.getchannel(0, 0, 0, 3), 0.0f);
}

TEST(ColorConfig, ConvertsInPlaceAndMakesFloat)
{
    auto config = shippedConfig();
    ASSERT_TRUE(config);
    OIIO::ImageBuf image(OIIO::ImageSpec(2, 2, 3, OIIO::TypeUInt8));
    OIIO::ImageBufAlgo::fill(image, {1.0f, 0.0f, 0.0f}, {0.0f, 1.0f, 0.0f}, {0.0f, 0.0f, 1.0f}, {1.0f, 1.0f, 1.0f});
    OIIO::ImageBuf expected;
    ASSERT_TRUE(config->convert(expected, image, "lin_p3", "srgb")) << expected.geterror();
    ASSERT_TRUE(config->convert(image, image, "lin_p3", "srgb")) << image.geterror();
    EXPECT_EQ(image.spec().format, OIIO::TypeFloat);
    auto diff = OIIO::ImageBufAlgo::compare(image, expected, 0.0f, 0.0f);
    EXPECT_EQ(diff.maxerror, 0.0);
    EXPECT_EQ(image.spec().get_string_attribute("oiio:ColorSpace"), "srgb");
}

TEST(ColorConfig, ThreadsGiveTheSameResultAsOneThread)
{
    auto config = shippedConfig();
    ASSERT_TRUE(config);
    OIIO::ImageBuf src = test::makeImage(301, 203, {"R", "G", "B", "A"}), serial, threaded;
    OIIO::ImageBufAlgo::noise(src, "uniform", 0.0f, 1.0f, false, 3);
    ASSERT_TRUE(config->convert(serial, src, "srgb", "acescg", {}, 1)) << serial.geterror();
    ASSERT_TRUE(config->convert(threaded, src, "srgb", "acescg", {}, 4)) << threaded.geterror();
    EXPECT_EQ(OIIO::ImageBufAlgo::compare(serial, threaded, 0.0f, 0.0f).maxerror, 0.0);
}

TEST(ColorConfig, InPlaceConvertsOnlyTheRoi)
{
    auto config = shippedConfig();
    ASSERT_TRUE(config);
    OIIO::ImageBuf image = greyRamp({0.5f, 0.5f, 0.5f, 0.5f});
    ASSERT_TRUE(config->convert(image, image, "srgb", "linear", OIIO::ROI(1, 3, 0, 1))) << image.geterror();
    EXPECT_EQ(image.getchannel(0, 0, 0, 0), 0.5f);
    EXPECT_NEAR(image.getchannel(1, 0, 0, 0), srgbDecode(0.5f), 1e-5);
    EXPECT_NEAR(image.getchannel(2, 0, 0, 2), srgbDecode(0.5f), 1e-5);
    EXPECT_EQ(image.getchannel(3, 0, 0, 0), 0.5f);
}

TEST(ColorConfig, SameSpaceIsACopy)
{
    auto config = shippedConfig();
    ASSERT_TRUE(config);
    OIIO::ImageBuf src = greyRamp({0.25f, 0.5f}), dst;
    ASSERT_TRUE(config->convert(dst, src, "sRGB", "srgb_tx")) << dst.geterror();
    EXPECT_EQ(OIIO::ImageBufAlgo::compare(dst, src, 0.0f, 0.0f).maxerror, 0.0);
}

TEST(ColorConfig, UnknownColourSpaceFailsNamingItAndTheKnownOnes)
{
    auto config = shippedConfig();
    ASSERT_TRUE(config);
    OIIO::ImageBuf src = greyRamp({0.5f}), dst;
    EXPECT_FALSE(config->convert(dst, src, "srgb", "marsRGB"));
    std::string error = dst.geterror();
    EXPECT_NE(error.find("'marsRGB'"), std::string::npos) << error;
    EXPECT_NE(error.find("lin_rec709"), std::string::npos) << error;
    EXPECT_EQ(error.find('\n'), std::string::npos) << error;
}

TEST(ColorConfig, PartialColourLayerIsAnError)
{
    auto config = shippedConfig();
    ASSERT_TRUE(config);
    OIIO::ImageBuf src = test::makeImage(1, 1, {"R", "G", "B", "motion.R", "motion.G"}), dst;
    EXPECT_FALSE(config->convert(dst, src, "srgb", "linear"));
    EXPECT_NE(dst.geterror().find("'motion'"), std::string::npos);
    EXPECT_TRUE(config->convert(dst, src, "raw", "linear")) << dst.geterror();  // data is never converted
}

TEST(ColorConfig, MissingOrBrokenConfigGivesOneLineNamingTheFile)
{
    std::string dir = test::scratchDir(), error;
    std::string missing = dir + "/absent.ocio", broken = dir + "/broken.ocio";
    EXPECT_FALSE(ColorConfig::load(missing, &error));
    EXPECT_NE(error.find(missing), std::string::npos) << error;
    EXPECT_EQ(error.find('\n'), std::string::npos) << error;

    std::ofstream(broken) << "ocio_profile_version: 2\nroles: {scene_linear: nothing}\ncolorspaces: [\n";
    error.clear();
    EXPECT_FALSE(ColorConfig::load(broken, &error));
    EXPECT_NE(error.find(broken), std::string::npos) << error;
    EXPECT_EQ(error.find('\n'), std::string::npos) << error;
}

TEST(ColorConfig, OcioEnvironmentOverridesTheShippedConfig)
{
    std::string other = test::scratchDir() + "/other.ocio";
    std::ifstream in(kShippedConfig);
    std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    std::ofstream(other) << text.substr(0, text.find("colorspaces:"))
                         << "colorspaces:\n  - !<ColorSpace> {name: only_in_other, isdata: false}\n"
                         << text.substr(text.find("colorspaces:") + 12);
    std::string error;
    {
        ScopedEnv env("OCIO", other.c_str());
        auto config = ColorConfig::load("", &error);
        ASSERT_TRUE(config) << error;
        EXPECT_EQ(config->path(), other);
        EXPECT_EQ(config->resolve("only_in_other"), "only_in_other");
    }
    {
        ScopedEnv env("OCIO", nullptr);
        auto config = ColorConfig::load("", &error);
        ASSERT_TRUE(config) << error;
        EXPECT_EQ(config->path(), ColorConfig::bundledConfigPath());
        EXPECT_EQ(config->resolve("only_in_other"), "");
    }
}

TEST(ColorDefaultSpace, FollowsTheFileTagThenThePixelFormat)
{
    auto config = shippedConfig();
    ASSERT_TRUE(config);
    std::string dir = test::scratchDir();
    OIIO::ImageBuf grey = greyRamp({0.5f, 0.5f});
    struct Case {
        const char* file;
        OIIO::TypeDesc format;
        const char* expected;
    };
    for (const Case& c : {Case{"a.png", OIIO::TypeUInt8, "srgb"}, Case{"a.jpg", OIIO::TypeUInt8, "srgb"},
                          Case{"a.tif", OIIO::TypeUInt8, "srgb"}, Case{"b.tif", OIIO::TypeUInt16, "srgb"},
                          Case{"c.tif", OIIO::TypeFloat, "lin_rec709"}, Case{"a.exr", OIIO::TypeHalf, "lin_rec709"},
                          Case{"a.hdr", OIIO::TypeFloat, "lin_rec709"}}) {
        std::string file = dir + "/" + c.file;
        ASSERT_TRUE(grey.write(file, c.format)) << grey.geterror();
        OIIO::ImageBuf read(file);
        ASSERT_TRUE(read.init_spec(file, 0, 0)) << read.geterror();
        EXPECT_EQ(defaultColorSpaceForFile(file, read.nativespec(), *config), c.expected) << c.file;
    }
    OIIO::ImageSpec gamma18(1, 1, 3, OIIO::TypeUInt8);
    gamma18.attribute("oiio:ColorSpace", "Gamma1.8");  // a tag the config does not know
    EXPECT_EQ(defaultColorSpaceForFile("x.png", gamma18, *config), "srgb");
    OIIO::ImageSpec acescg(1, 1, 3, OIIO::TypeHalf);
    acescg.attribute("oiio:ColorSpace", "ACEScg");
    EXPECT_EQ(defaultColorSpaceForFile("x.exr", acescg, *config), "acescg");
}

TEST(ColorDefaultSpace, FindsSrgbUnderAStudioConfigsName)
{
    std::string file = test::scratchDir() + "/studio.ocio";
    std::ofstream(file) << "ocio_profile_version: 2.1\n"
                           "roles: {default: lin_rec709, scene_linear: lin_rec709, data: Raw}\n"
                           "file_rules: [!<Rule> {name: Default, colorspace: default}]\n"
                           "displays: {sRGB: [!<View> {name: Raw, colorspace: Raw}]}\n"
                           "colorspaces:\n"
                           "  - !<ColorSpace> {name: lin_rec709}\n"
                           "  - !<ColorSpace> {name: Raw, isdata: true}\n"
                           "  - !<ColorSpace>\n"
                           "    name: sRGB - Texture\n"
                           "    to_scene_reference: !<ExponentWithLinearTransform> {gamma: 2.4, offset: 0.055}\n";
    std::string error;
    auto config = ColorConfig::load(file, &error);
    ASSERT_TRUE(config) << error;
    EXPECT_EQ(defaultColorSpaceForFile("x.tif", OIIO::ImageSpec(1, 1, 3, OIIO::TypeUInt8), *config), "sRGB - Texture");
    EXPECT_EQ(defaultColorSpaceForFile("x.exr", OIIO::ImageSpec(1, 1, 3, OIIO::TypeHalf), *config), "lin_rec709");
}

}  // namespace
}  // namespace focus
