// toDeepSamples: flat and deep images as tidy deep samples ("Interpreting OpenEXR Deep Pixels").
#include "focus/samples.h"

#include <gtest/gtest.h>

#include <cmath>

#include "defocus_helpers.h"
#include "test_support.h"

namespace {

using focus::test::DeepValues;
using focus::test::makeDeep;

focus::Lens metreLens() { return focus::test::smallFilmLens(); }

OIIO::ImageBuf samplesOf(const OIIO::ImageBuf& src, const focus::SampleOptions& options = {},
                         focus::SampleStats* stats = nullptr)
{
    OIIO::ImageBuf out;
    EXPECT_TRUE(focus::toDeepSamples(out, src, metreLens(), options, stats)) << out.geterror();
    return out;
}

/// Pixel (x, y)'s samples as rows of channel values.
std::vector<std::vector<float>> samplesAt(const OIIO::ImageBuf& deep, int x, int y)
{
    const OIIO::DeepData& d = *deep.deepdata();
    const int64_t p = deep.pixelindex(x, y, 0);
    std::vector<std::vector<float>> rows;
    for (int s = 0; s < d.samples(p); ++s) {
        rows.emplace_back();
        for (int c = 0; c < d.channels(); ++c)
            rows.back().push_back(d.deep_value(p, c, s));
    }
    return rows;
}

TEST(DeepSamples, FlatPixelsAreOnePointSampleEach)
{
    OIIO::ImageBuf flat = focus::test::makeImage(3, 1, {"R", "G", "B", "A", "Z", "id"});
    const float lit[6] = {0.5f, 0.25f, 0.125f, 1.0f, 2.0f, 7.0f}, glow[6] = {0.5f, 0, 0, 0, 3.0f, 0};
    flat.setpixel(0, 0, lit);
    flat.setpixel(2, 0, glow);  // pixel 1 holds nothing
    focus::SampleStats stats;
    const OIIO::ImageBuf deep = samplesOf(flat, {}, &stats);
    ASSERT_TRUE(deep.deep());
    EXPECT_EQ(deep.spec().channelnames, (std::vector<std::string>{"R", "G", "B", "A", "Z", "ZBack"}));
    EXPECT_EQ(samplesAt(deep, 0, 0), (std::vector<std::vector<float>>{{0.5f, 0.25f, 0.125f, 1.0f, 2.0f, 2.0f}}));
    EXPECT_TRUE(samplesAt(deep, 1, 0).empty());
    EXPECT_EQ(samplesAt(deep, 2, 0), (std::vector<std::vector<float>>{{0.5f, 0, 0, 0, 3.0f, 3.0f}}));  // a glow
    EXPECT_EQ(stats.samples, 2);
}

TEST(DeepSamples, FlatImageWithoutAlphaIsOpaqueAndUnusableDepthIsSkipped)
{
    OIIO::ImageBuf flat = focus::test::makeImage(3, 1, {"R", "G", "B", "depth.Z"});
    const float near[4] = {1, 1, 1, 0.5f}, nan[4] = {1, 1, 1, NAN}, far[4] = {1, 1, 1, INFINITY};
    flat.setpixel(0, 0, near);
    flat.setpixel(1, 0, nan);
    flat.setpixel(2, 0, far);
    focus::SampleStats stats;
    const OIIO::ImageBuf deep = samplesOf(flat, {}, &stats);
    EXPECT_EQ(deep.spec().channelnames, (std::vector<std::string>{"R", "G", "B", "A", "Z", "ZBack"}));
    EXPECT_EQ(samplesAt(deep, 0, 0)[0][3], 1.0f);
    EXPECT_EQ(stats.skipped, 1);
    ASSERT_EQ(samplesAt(deep, 2, 0).size(), 1u);
    EXPECT_TRUE(std::isinf(samplesAt(deep, 2, 0)[0][4]));  // infinitely far is a depth
}

TEST(DeepSamples, MissingZBackMeansPointSamples)
{
    OIIO::ImageSpec spec(1, 1, 5, OIIO::TypeFloat);
    spec.channelnames = {"R", "G", "B", "A", "Z"};
    spec.deep = true;
    OIIO::ImageBuf deep(spec);
    deep.deepdata()->set_all_samples(std::vector<unsigned>{1});
    for (int c = 0; c < 5; ++c)
        deep.deepdata()->set_deep_value(0, c, 0, c == 4 ? 3.0f : 0.5f);
    EXPECT_EQ(samplesAt(samplesOf(deep), 0, 0),
              (std::vector<std::vector<float>>{{0.5f, 0.5f, 0.5f, 0.5f, 3.0f, 3.0f}}));
}

TEST(DeepSamples, MessyPixelsAreMadeTidy)
{
    // Out of order; a volume [1, 3) of alpha 0.75 overlapping a point at 2 and a coincident pair of points at 4.
    const OIIO::ImageBuf messy = makeDeep(1, 1, [](int, int) {
        return std::vector<DeepValues>{{0.2f, 0, 0, 0.5f, 4, 4}, {0.3f, 0, 0, 0.75f, 1, 3},
                                       {0, 0.4f, 0, 0.5f, 2, 2}, {0, 0, 0.1f, 0.5f, 4, 4}};
    });
    const auto tidy = samplesAt(samplesOf(messy), 0, 0);
    ASSERT_EQ(tidy.size(), 4u);  // volume [1, 2), point 2, volume [2, 3), merged point 4
    EXPECT_EQ(tidy[0][4], 1.0f);
    EXPECT_EQ(tidy[0][5], 2.0f);
    EXPECT_EQ(tidy[1][4], 2.0f);
    EXPECT_EQ(tidy[1][5], 2.0f);
    EXPECT_EQ(tidy[2][4], 2.0f);
    EXPECT_EQ(tidy[2][5], 3.0f);
    // Each half of the volume has alpha 1 − (1 − 0.75)^½ = 0.5, and colour in proportion.
    EXPECT_NEAR(tidy[0][3], 0.5, 1e-6);
    EXPECT_NEAR(tidy[0][0], 0.2, 1e-6);
    EXPECT_NEAR(tidy[2][3], 0.5, 1e-6);
    EXPECT_NEAR(tidy[3][3], 0.75, 1e-6);  // the coincident pair: 1 − (1 − ½)(1 − ½)
}

TEST(DeepSamples, TidyPixelsPassAsTheyAreAndEveryPixelIsWhatTidyDeepPixelMakesOfIt)
{
    // Tidy: ordered points; a volume touching the next; a point at a volume's start and one at its end.
    // Not tidy: out of order; two alike; a point inside a volume; overlapping volumes.
    const std::vector<std::vector<DeepValues>> pixels = {
        {{0.1f, 0, 0, 0.5f, 1, 1}, {0.2f, 0, 0, 1, 3, 3}},
        {{0.1f, 0, 0, 0.3f, 1, 2}, {0, 0.2f, 0, 0.4f, 2, 5}, {0, 0, 1, 1, 7, 7}},
        {{0.1f, 0, 0, 0.5f, 2, 2}, {0.2f, 0, 0, 0.3f, 2, 4}, {0, 0.3f, 0, 0.5f, 4, 4}},
        {{0.2f, 0, 0, 1, 3, 3}, {0.1f, 0, 0, 0.5f, 1, 1}},
        {{0.1f, 0, 0, 0.5f, 2, 2}, {0, 0.1f, 0, 0.5f, 2, 2}},
        {{0.3f, 0, 0, 0.75f, 1, 3}, {0, 0.4f, 0, 0.5f, 2, 2}},
        {{0.3f, 0, 0, 0.6f, 1, 4}, {0, 0.4f, 0, 0.5f, 2, 6}},
        {},
    };
    const OIIO::ImageBuf src = makeDeep(int(pixels.size()), 1, [&](int x, int) { return pixels[size_t(x)]; });
    const OIIO::ImageBuf out = samplesOf(src);
    const auto value = [](const DeepValues& d, int c) {
        const float v[6] = {d.r, d.g, d.b, d.a, d.z, d.zBack};
        return v[c];
    };
    for (int x = 0; x < int(pixels.size()); ++x) {
        OIIO::DeepData expected;
        expected.init(1, 6, {OIIO::TypeFloat}, {"R", "G", "B", "A", "Z", "ZBack"});
        expected.set_samples(0, int(pixels[size_t(x)].size()));
        for (int s = 0; s < int(pixels[size_t(x)].size()); ++s)
            for (int c = 0; c < 6; ++c)
                expected.set_deep_value(0, c, s, value(pixels[size_t(x)][size_t(s)], c));
        focus::tidyDeepPixel(expected, 0);
        const auto got = samplesAt(out, x, 0);
        ASSERT_EQ(int(got.size()), expected.samples(0)) << "pixel " << x;
        for (int s = 0; s < expected.samples(0); ++s)
            for (int c = 0; c < 6; ++c)
                EXPECT_EQ(got[size_t(s)][size_t(c)], expected.deep_value(0, c, s)) << "pixel " << x << " sample " << s;
        if (x < 3) {  // the tidy ones, bit for bit as given
            for (int s = 0; s < int(got.size()); ++s)
                for (int c = 0; c < 6; ++c)
                    EXPECT_EQ(got[size_t(s)][size_t(c)], value(pixels[size_t(x)][size_t(s)], c));
        }
    }
}

TEST(DeepSamples, DepthIsConvertedToPlanarLensUnits)
{
    // 1/z stored in centimetres: 0.01 is 100 cm = 1 m.
    const OIIO::ImageBuf deep = makeDeep(1, 1, [](int, int) {
        return std::vector<DeepValues>{{0, 0, 0, 1, 0.01f, 0.01f}};
    });
    focus::SampleOptions options;
    options.depth.mode = focus::DepthMode::Inverse;
    options.depth.units = focus::LengthUnit::Centimetre;
    EXPECT_NEAR(samplesAt(samplesOf(deep, options), 0, 0)[0][4], 1.0, 1e-6);
    options.depth.premultiplied = true;
    OIIO::ImageBuf out;
    EXPECT_FALSE(focus::toDeepSamples(out, deep, metreLens(), options));
    EXPECT_NE(out.geterror().find("flat"), std::string::npos) << out.geterror();
}

}  // namespace
