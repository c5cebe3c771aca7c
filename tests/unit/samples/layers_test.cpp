// Multi-layer flat images (src/samples/layers.cpp and defocus()'s use of it): each render layer refocused by its
// own depth, or one layer asked for, or a refusal naming the layers — never another layer's depth.
#include "samples/layers.h"

#include <gtest/gtest.h>

#include <OpenImageIO/imagebufalgo.h>

#include "focus/defocus.h"
#include "test_support.h"

namespace {

/// Blender's layout: view layers "background" (a wall at 12 m) and "main" (a plane at 1.5 m with a checker).
const std::vector<std::string> kBlender = {
    "background.Combined.R", "background.Combined.G", "background.Combined.B", "background.Combined.A",
    "background.Depth.Z",    "background.IndexOB.X",  "main.Combined.R",       "main.Combined.G",
    "main.Combined.B",       "main.Combined.A",       "main.Depth.Z",          "main.IndexOB.X"};

OIIO::ImageBuf twoLayers(std::vector<std::string> names = kBlender)
{
    OIIO::ImageBuf image = focus::test::makeImage(48, 32, names);
    const int n = int(names.size());
    std::vector<float> pixel(static_cast<size_t>(n), 0.0f);
    for (int y = 0; y < 32; ++y)
        for (int x = 0; x < 48; ++x) {
            for (int c = 0; c < n; ++c) {
                const std::string& name = names[size_t(c)];
                const bool main = OIIO::Strutil::starts_with(name, "main.");
                float v = ((x / 4 + y / 4) % 2) ? 0.8f : 0.1f;
                if (OIIO::Strutil::ends_with(name, ".A") || name == "A")
                    v = 1.0f;
                else if (OIIO::Strutil::ends_with(name, "Depth.Z"))
                    v = main ? 1.5f : 12.0f;
                else if (OIIO::Strutil::ends_with(name, "IndexOB.X"))
                    v = main ? 2.0f : 1.0f;
                pixel[size_t(c)] = v;
            }
            image.setpixel(x, y, pixel.data(), n);
        }
    return image;
}

focus::Lens lens()
{
    focus::Lens l;
    l.focalLength_mm = 50, l.fNumber = 1.4, l.focusDistance_mm = 500, l.sensorWidth_mm = 36;  // CoC 3.5 and 5 px
    return l;
}

/// Channels `names` of `image`, as their own image.
OIIO::ImageBuf channelsOf(const OIIO::ImageBuf& image, const std::vector<std::string>& names)
{
    std::vector<int> order;
    for (const std::string& name : names)
        order.push_back(image.spec().channelindex(name));
    OIIO::ImageBuf out;
    EXPECT_TRUE(OIIO::ImageBufAlgo::channels(out, image, int(order.size()), order, {}, {}, true));
    return out;
}

TEST(Layers, BlenderViewLayersEachHoldTheirOwnDepth)
{
    std::vector<int> orphans;
    const OIIO::ImageBuf image = twoLayers();
    const std::vector<focus::detail::ChannelLayer> layers = focus::detail::channelLayers(image.spec(), &orphans);
    ASSERT_EQ(layers.size(), 2u);
    EXPECT_EQ(layers[0].name, "background");
    EXPECT_EQ(layers[0].depthChannel, 4);
    EXPECT_EQ(layers[0].channels, (std::vector<int>{0, 1, 2, 3, 4, 5}));
    EXPECT_EQ(layers[1].name, "main");
    EXPECT_EQ(layers[1].depthChannel, 10);
    EXPECT_EQ(layers[1].channels, (std::vector<int>{6, 7, 8, 9, 10, 11}));
    EXPECT_TRUE(orphans.empty());
    // One depth, whatever its name, is the whole image's: the un-prefixed channels are its.
    OIIO::ImageBuf plain = focus::test::makeImage(4, 4, {"R", "G", "B", "A", "Z"});
    const auto one = focus::detail::channelLayers(plain.spec(), &orphans);
    ASSERT_EQ(one.size(), 1u);
    EXPECT_EQ(one[0].name, "");
    EXPECT_EQ(one[0].channels.size(), 5u);
}

TEST(Layers, EachLayerIsRefocusedByItsOwnDepth)
{
    const OIIO::ImageBuf image = twoLayers();
    for (focus::DefocusMethod method : {focus::DefocusMethod::Fft, focus::DefocusMethod::Potmesil}) {
        focus::DefocusOptions options;
        options.method = method;
        focus::DefocusStats stats;
        options.stats = &stats;
        OIIO::ImageBuf out;
        ASSERT_TRUE(focus::defocus(out, image, lens(), options)) << out.geterror();
        EXPECT_EQ(out.spec().channelnames, kBlender);
        ASSERT_EQ(stats.layers.size(), 2u);
        EXPECT_EQ(stats.layers[1].depthChannel, "main.Depth.Z");
        EXPECT_EQ(stats.layers[1].spread,
                  (std::vector<std::string>{"main.Combined.R", "main.Combined.G", "main.Combined.B", "main.Combined.A"}));
        // Each layer is what refocusing it alone gives, and the two depths blur differently.
        for (const std::string layer : {"background", "main"}) {
            const std::vector<std::string> names = {layer + ".Combined.R", layer + ".Combined.G", layer + ".Combined.B",
                                                    layer + ".Combined.A", layer + ".Depth.Z", layer + ".IndexOB.X"};
            OIIO::ImageBuf alone;
            focus::DefocusOptions plain;
            plain.method = method;
            ASSERT_TRUE(focus::defocus(alone, channelsOf(image, names), lens(), plain)) << alone.geterror();
            const auto diff = OIIO::ImageBufAlgo::compare(channelsOf(out, names), alone, 0.0f, 0.0f);
            EXPECT_EQ(diff.maxerror, 0.0) << layer;
        }
        const auto between = OIIO::ImageBufAlgo::compare(channelsOf(out, {"main.Combined.R"}),
                                                         channelsOf(out, {"background.Combined.R"}), 0.0f, 0.0f);
        EXPECT_GT(between.maxerror, 0.05);
    }
}

TEST(Layers, OneLayerOnAskingAndARefusalWhenLightHasNoDepth)
{
    focus::DefocusOptions options;
    options.layer = "main";
    OIIO::ImageBuf out;
    ASSERT_TRUE(focus::defocus(out, twoLayers(), lens(), options)) << out.geterror();
    EXPECT_EQ(out.spec().channelnames, (std::vector<std::string>{"main.Combined.R", "main.Combined.G",
                                                                 "main.Combined.B", "main.Combined.A", "main.Depth.Z",
                                                                 "main.IndexOB.X"}));
    options.layer = "fx";
    EXPECT_FALSE(focus::defocus(out, twoLayers(), lens(), options));
    EXPECT_NE(out.geterror().find("background, main"), std::string::npos) << out.geterror();

    // A composite's RGBA beside the two layers: whose depth would it take? Refused, naming it and the layers.
    std::vector<std::string> names = kBlender;
    for (const char* c : {"R", "G", "B", "A"})
        names.push_back(c);
    OIIO::ImageBuf refused;
    EXPECT_FALSE(focus::defocus(refused, twoLayers(names), lens(), focus::DefocusOptions()));
    const std::string why = refused.geterror();
    EXPECT_NE(why.find("R, G, B, A"), std::string::npos) << why;
    EXPECT_NE(why.find("background, main"), std::string::npos) << why;
    EXPECT_NE(why.find("layer="), std::string::npos) << why;
}

}  // namespace
