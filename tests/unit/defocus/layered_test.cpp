// The layered focus processor on flat images: what it estimates (in-fill, split edges) and what it keeps exact.
#include "focus/defocus.h"

#include <gtest/gtest.h>

#include <OpenImageIO/imagebufalgo.h>

#include <array>
#include <cmath>
#include <functional>
#include <random>

#include "defocus_helpers.h"
#include "test_support.h"

namespace {

constexpr int kWidth = 48, kHeight = 24;
const focus::Lens kLens = focus::test::smallFilmLens();

float depthOf(double cocRadius_px, int supersample = 1)
{
    return float(focus::test::depthForCocRadius(kLens, cocRadius_px, kWidth * supersample, supersample));
}

/// A flat R, G, B, A, Z, id image: colour(x, y) and depth(x, y), opaque, id 1 + x/8.
OIIO::ImageBuf flatImage(int width, int height, const std::function<std::array<float, 3>(int, int)>& colour,
                         const std::function<float(int, int)>& depth)
{
    OIIO::ImageBuf buf = focus::test::makeImage(width, height, {"R", "G", "B", "A", "Z", "id"});
    for (int y = 0; y < height; ++y)
        for (int x = 0; x < width; ++x) {
            const std::array<float, 3> c = colour(x, y);
            const float pixel[6] = {c[0], c[1], c[2], 1.0f, depth(x, y), float(1 + x / 8)};
            buf.setpixel(x, y, pixel);
        }
    return buf;
}

OIIO::ImageBuf refocus(const OIIO::ImageBuf& src, focus::DefocusOptions options = {},
                       const focus::Lens& lens = kLens, OIIO::ROI roi = {}, int nthreads = 0)
{
    OIIO::ImageBuf out;
    EXPECT_TRUE(focus::defocus(out, src, lens, options, roi, nthreads)) << out.geterror();
    return out;
}

/// Random colours over random depths in two layers (a near and a far one): every pixel an edge of some kind.
OIIO::ImageBuf clutter(unsigned seed, int supersample = 1)
{
    auto rng = std::make_shared<std::mt19937>(seed);
    std::uniform_real_distribution<float> u(0.0f, 1.0f);
    std::vector<float> values;
    for (int i = 0; i < kWidth * kHeight * supersample * supersample * 4; ++i)
        values.push_back(u(*rng));
    const int w = kWidth * supersample;
    return flatImage(w, kHeight * supersample,
                     [=](int x, int y) {
                         const float* v = &values[size_t(y * w + x) * 4];
                         return std::array<float, 3>{v[0], v[1], v[2]};
                     },
                     [=](int x, int y) {
                         const float* v = &values[size_t(y * w + x) * 4];
                         return v[3] < 0.5f ? depthOf(-4.0 * v[3], supersample) : depthOf(6.0 * v[3], supersample);
                     });
}

TEST(Layered, TinyApertureGivesBackTheFlatImage)
{
    // Split edges and in-fill are estimates of what is hidden; at zero blur nothing hidden shows. Slabs a
    // millionth of a pixel wide keep near and far apart even at a thousandth of a pixel of blur, so both run.
    const OIIO::ImageBuf src = clutter(3);
    focus::Lens lens = kLens;
    lens.fNumber = 1e3;
    focus::DefocusStats stats;
    focus::DefocusOptions options;
    options.slabWidth_px = 1e-6;
    options.stats = &stats;
    const OIIO::ImageBuf out = refocus(src, options, lens);
    EXPECT_GT(stats.splitEdges, 0);
    EXPECT_GT(stats.filledFragments, 0);
    EXPECT_EQ(out.spec().channelnames, src.spec().channelnames);
    EXPECT_LT(OIIO::ImageBufAlgo::compare(out, src, 0.0f, 0.0f).maxerror, 2e-6);
}

TEST(Layered, ConstantDepthPlaneIsEq22)
{
    // One plane: no occlusion, so the layered processor and eq. 22 agree away from the frame's edge (where eq. 22
    // renormalises over what is inside and the layered one continues the image past the edge).
    const OIIO::ImageBuf src = clutter(5);
    OIIO::ImageBuf plane = src;
    for (OIIO::ImageBuf::Iterator<float> it(plane); !it.done(); ++it)
        it[4] = depthOf(3.0);
    focus::DefocusOptions potmesil;
    potmesil.method = focus::DefocusMethod::Potmesil;
    const OIIO::ImageBuf layered = refocus(plane), eq22 = refocus(plane, potmesil);
    const OIIO::ROI inside(4, kWidth - 4, 4, kHeight - 4, 0, 1, 0, 4);
    EXPECT_LT(OIIO::ImageBufAlgo::compare(layered, eq22, 0.0f, 0.0f, inside).maxerror, 1e-5);
}

TEST(Layered, BackgroundIsInFilledBehindABlurredForeground)
{
    // A flat image of a red bar 5 px out of focus over a blue wall in focus: the wall behind the bar is unknown;
    // in-filled from the wall beside it, the bar's translucent blur shows blue, not black.
    auto inBar = [](int x) { return x >= 20 && x < 28; };
    const std::array<float, 3> red{1, 0, 0}, blue{0, 0, 1};
    const OIIO::ImageBuf src = flatImage(kWidth, kHeight, [&](int x, int) { return inBar(x) ? red : blue; },
                                         [&](int x, int) { return inBar(x) ? depthOf(-5.0) : 2.0f; });
    focus::DefocusStats stats;
    focus::DefocusOptions options;
    options.stats = &stats;
    const OIIO::ImageBuf out = refocus(src, options);
    EXPECT_GT(stats.filledFragments, 0);
    EXPECT_NEAR(out.getchannel(20, 12, 0, 3), 1.0, 1e-3);
    EXPECT_GT(out.getchannel(20, 12, 0, 2), 0.3);
    options.inFill = false;
    const OIIO::ImageBuf bare = refocus(src, options);
    EXPECT_LT(bare.getchannel(20, 12, 0, 3), 0.7);  // without it the hole behind the bar shows through
}

TEST(Layered, AntiAliasedEdgePixelsAreSplit)
{
    // A sharp bar over a blurred wall, its right edge pixel a quarter bar and three quarters wall at the bar's
    // depth (a min-filtered renderer's): split, the wall's part blurs with the wall.
    const float barZ = 2.0f, wallZ = depthOf(5.0);
    const std::array<float, 3> bar{1, 0, 0}, wall{0, 0, 1};
    const OIIO::ImageBuf src = flatImage(
        kWidth, kHeight,
        [&](int x, int) {
            return x >= 20 && x < 27 ? bar : x == 27 ? std::array<float, 3>{0.25f, 0, 0.75f} : wall;
        },
        [&](int x, int) { return x >= 20 && x <= 27 ? barZ : wallZ; });
    focus::DefocusStats stats;
    focus::DefocusOptions options;
    options.stats = &stats;
    const OIIO::ImageBuf out = refocus(src, options);
    EXPECT_EQ(stats.splitEdges, kHeight);  // one edge pixel a row (the left edge is not mixed)
    EXPECT_NEAR(out.getchannel(27, 12, 0, 0), 0.25, 1e-4);  // the bar's quarter stays sharp
    EXPECT_NEAR(out.getchannel(27, 12, 0, 2), 0.75, 2e-3);  // and the wall's blurred three quarters are whole
    EXPECT_NEAR(out.getchannel(27, 12, 0, 3), 1.0, 2e-3);
}

TEST(Layered, DataChannelsPassThroughAndTheOutputIsTheDisplayWindow)
{
    OIIO::ImageBuf src = clutter(9);
    OIIO::ImageSpec spec = src.spec();
    spec.full_width = kWidth + 8;  // the data window inside a wider display window
    spec.full_x = -4;
    OIIO::ImageBuf wider(spec);
    OIIO::ImageBufAlgo::copy(wider, src);
    const OIIO::ImageBuf out = refocus(wider);
    EXPECT_EQ(out.spec().x, -4);
    EXPECT_EQ(out.spec().width, kWidth + 8);
    EXPECT_EQ(out.getchannel(10, 5, 0, 5), src.getchannel(10, 5, 0, 5));  // id
    EXPECT_EQ(out.getchannel(10, 5, 0, 4), src.getchannel(10, 5, 0, 4));  // depth
    EXPECT_TRUE(std::isinf(out.getchannel(-2, 5, 0, 4)));                  // no sample: infinitely far
    EXPECT_GT(out.getchannel(-1, 5, 0, 3), 0.0f);                           // the blur reaches past the data
}

TEST(Layered, ThreadsRoiAndSupersampleChangeNoPixel)
{
    const OIIO::ImageBuf src = clutter(11);
    const OIIO::ImageBuf one = refocus(src, {}, kLens, {}, 1), many = refocus(src, {}, kLens, {}, 4);
    EXPECT_EQ(OIIO::ImageBufAlgo::compare(one, many, 0.0f, 0.0f).maxerror, 0.0);
    const OIIO::ROI part(5, 30, 3, 17);
    const OIIO::ImageBuf region = refocus(src, {}, kLens, part);
    OIIO::ROI rgba = part;
    rgba.chbegin = 0, rgba.chend = 4;
    EXPECT_EQ(OIIO::ImageBufAlgo::compare(region, one, 0.0f, 0.0f, rgba).maxerror, 0.0);
    // Supersampled input: half the size, every sample spread from its own place.
    focus::DefocusOptions twice;
    twice.supersample = 2;
    const OIIO::ImageBuf half = refocus(clutter(13, 2), twice);
    EXPECT_EQ(half.spec().width, kWidth);
    const auto stats = OIIO::ImageBufAlgo::computePixelStats(half);
    EXPECT_EQ(stats.nancount[0] + stats.infcount[0], 0u);
    EXPECT_GT(stats.avg[3], 0.95);
}

TEST(Layered, LongInFillRingsFillAsShortOnes)
{
    // A strip in front of a textured background, both alike along x: behind the strip the background slab's
    // rings are two rows of the frame's width, on the threads in bands of rows at 1600 px, on one thread at 640.
    // Away from the sides the two frames' pixels agree.
    const auto strip = [](int width) {
        const float near = float(focus::test::depthForCocRadius(kLens, -5.0, width, 1));
        const float far = float(focus::test::depthForCocRadius(kLens, 6.0, width, 1));
        return flatImage(
            width, 64, [](int, int y) { return std::array<float, 3>{0.2f + 0.01f * float(y % 7), 0.5f, float(y % 3) / 3.0f}; },
            [=](int, int y) { return y >= 20 && y < 44 ? near : far; });
    };
    focus::DefocusOptions options;
    options.method = focus::DefocusMethod::Layered;
    focus::DefocusStats wideStats, narrowStats;
    options.stats = &wideStats;
    const OIIO::ImageBuf wide = refocus(strip(1600), options, kLens, {}, 2);
    options.stats = &narrowStats;
    const OIIO::ImageBuf narrow = refocus(strip(640), options, kLens, {}, 2);
    EXPECT_GT(narrowStats.filledFragments, 640 * 8);  // the hidden background, rows deep behind the strip
    for (int y = 0; y < 64; ++y)
        for (int x = 200; x < 440; ++x)
            for (int c = 0; c < 4; ++c)
                ASSERT_NEAR(wide.getchannel(x, y, 0, c), narrow.getchannel(x, y, 0, c), 1e-5) << x << "," << y << " " << c;
}

}  // namespace
