// The layered focus processor on deep images: the four behaviours of issue #4 on tiny synthetic deep images,
// exactness at zero blur (OIIO's flatten), the real Weta deep passes, the output window, determinism.
#include "focus/defocus.h"

#include <gtest/gtest.h>

#include <OpenImageIO/imagebufalgo.h>

#include <cmath>
#include <random>

#include "defocus_helpers.h"
#include "focus/image_io.h"
#include "focus/samples.h"
#include "test_support.h"

namespace {

using focus::test::DeepValues;
using focus::test::makeDeep;

constexpr int kWidth = 48, kHeight = 24;
constexpr int kBarBegin = 20, kBarEnd = 28;  // a vertical bar over columns [20, 28)

const focus::Lens kLens = focus::test::smallFilmLens();

float depthOf(double cocRadius_px) { return float(focus::test::depthForCocRadius(kLens, cocRadius_px, kWidth)); }

DeepValues point(float r, float g, float b, float a, float z) { return {r, g, b, a, z, z}; }

bool inBar(int x) { return x >= kBarBegin && x < kBarEnd; }

/// Vertical stripes, 0.2 and 0.8 in blue: a sharp background shows them unblurred.
float stripe(int x) { return x % 2 ? 0.8f : 0.2f; }

OIIO::ImageBuf refocus(const OIIO::ImageBuf& src, focus::DefocusMethod method = focus::DefocusMethod::Layered,
                       focus::DefocusStats* stats = nullptr, const focus::Lens& lens = kLens, int nthreads = 0)
{
    focus::DefocusOptions options;
    options.method = method;
    options.stats = stats;
    OIIO::ImageBuf out;
    EXPECT_TRUE(focus::defocus(out, src, lens, options, {}, nthreads)) << out.geterror();
    return out;
}

/// Share of a disc of radius r beyond a chord at distance d from its centre.
double discBeyond(double d, double r)
{
    return (r * r * std::acos(d / r) - d * std::sqrt(r * r - d * d)) / (M_PI * r * r);
}

TEST(DeepDefocus, BlurredForegroundSpreadsOverASharpBackground)
{
    // Behaviour (a): a bar 5 px out of focus in front of striped background in focus.
    const float barZ = depthOf(-5.0), focusZ = 2.0f;
    const OIIO::ImageBuf deep = makeDeep(kWidth, kHeight, [&](int x, int) {
        std::vector<DeepValues> s;
        if (inBar(x))
            s.push_back(point(1, 0, 0, 1, barZ));
        s.push_back(point(0, 0, stripe(x), 1, focusZ));
        return s;
    });
    const OIIO::ImageBuf out = refocus(deep);
    const int y = kHeight / 2;
    for (int x : {16, 17, 18, 19}) {
        // The pixel centre lies kBarBegin − (x + 0.5) from the bar's edge: the disc's share beyond it is red.
        const double share = discBeyond(kBarBegin - (x + 0.5), 5.0);
        EXPECT_NEAR(out.getchannel(x, y, 0, 0), share, 0.04) << "x " << x;
        // What the bar leaves uncovered is the background, still sharp.
        EXPECT_NEAR(out.getchannel(x, y, 0, 2), (1.0 - out.getchannel(x, y, 0, 0)) * stripe(x), 1e-4) << "x " << x;
    }
    EXPECT_EQ(out.getchannel(5, y, 0, 2), stripe(5));  // far from the bar: the stripes as they were
}

/// The bar of BlurredForeground… over a blue background that is green where the bar hides it (hidden = true),
/// or with nothing behind the bar at all (hidden = false: a render that stops at the first opaque surface).
OIIO::ImageBuf barOverHiddenPatch(bool hidden)
{
    const float barZ = depthOf(-5.0), focusZ = 2.0f;
    return makeDeep(kWidth, kHeight, [=](int x, int) {
        std::vector<DeepValues> s;
        if (inBar(x))
            s.push_back(point(1, 0, 0, 1, barZ));
        if (!inBar(x))
            s.push_back(point(0, 0, 1, 1, focusZ));
        else if (hidden)
            s.push_back(x < kBarBegin + 3 ? point(0, 1, 0, 1, focusZ) : point(0, 0, 1, 1, focusZ));
        return s;
    });
}

TEST(DeepDefocus, HiddenBackgroundShowsThroughTheBlurredEdge)
{
    // Behaviour (b): just inside the bar its blur is translucent, and what shows there is the green patch the
    // pinhole view never saw — real background, not smeared foreground or a guess.
    const int y = kHeight / 2, x = kBarBegin;
    const double uncovered = discBeyond(0.5, 5.0);  // the share of the bar's blur beyond its edge
    const OIIO::ImageBuf withHidden = refocus(barOverHiddenPatch(true));
    EXPECT_NEAR(withHidden.getchannel(x, y, 0, 1), uncovered, 0.05);
    EXPECT_NEAR(withHidden.getchannel(x, y, 0, 3), 1.0, 1e-5);
    // Without the hidden samples the same place can only be estimated from the blue neighbours (in-fill).
    const OIIO::ImageBuf visibleOnly = refocus(barOverHiddenPatch(false));
    EXPECT_LT(visibleOnly.getchannel(x, y, 0, 1), 0.01);
    EXPECT_NEAR(visibleOnly.getchannel(x, y, 0, 2), uncovered, 0.05);
    EXPECT_NEAR(visibleOnly.getchannel(x, y, 0, 3), 1.0, 1e-3);
}

TEST(DeepDefocus, InFocusForegroundIsNotHaloedByABlurredBackground)
{
    // Behaviour (c): a sharp bar before a background 5 px out of focus. The bar keeps its colour to the edge
    // (eq. 22 lets the background's blur bleed into it) and beside it the background is whole (no dark ring),
    // with deep samples behind the bar, with none, and from the flat render alike.
    const float backZ = depthOf(5.0), focusZ = 2.0f;
    auto samples = [&](bool behind) {
        return [=](int x, int) {
            std::vector<DeepValues> s;
            if (inBar(x))
                s.push_back(point(1, 0, 0, 1, focusZ));
            if (!inBar(x) || behind)
                s.push_back(point(0, 0, 1, 1, backZ));
            return s;
        };
    };
    const OIIO::ImageBuf all = makeDeep(kWidth, kHeight, samples(true));
    const OIIO::ImageBuf visible = makeDeep(kWidth, kHeight, samples(false));
    const OIIO::ImageBuf flat = OIIO::ImageBufAlgo::flatten(visible);
    const int y = kHeight / 2;
    for (const OIIO::ImageBuf* src : {&all, &visible, &flat}) {
        const OIIO::ImageBuf out = refocus(*src);
        for (int x = kBarBegin; x < kBarEnd; ++x) {
            EXPECT_NEAR(out.getchannel(x, y, 0, 0), 1.0, 1e-5) << "x " << x;
            EXPECT_NEAR(out.getchannel(x, y, 0, 2), 0.0, 1e-5) << "x " << x;
        }
        for (int x : {kBarBegin - 2, kBarBegin - 1, kBarEnd, kBarEnd + 1}) {
            EXPECT_NEAR(out.getchannel(x, y, 0, 3), 1.0, 2e-3) << "x " << x;
            EXPECT_NEAR(out.getchannel(x, y, 0, 2), 1.0, 2e-3) << "x " << x;
        }
    }
    const OIIO::ImageBuf eq22 = refocus(flat, focus::DefocusMethod::Potmesil);
    EXPECT_GT(eq22.getchannel(kBarBegin, y, 0, 2), 0.1);  // the halo the layered processor avoids
}

TEST(DeepDefocus, TranslucentAndVolumeSamplesAttenuateWhatIsBehind)
{
    // Behaviour (d). A half-transparent pane, 3 px out of focus, over sharp stripes: inside the pane (3 px and
    // more from its edges) half of the stripes show, unblurred.
    const float paneZ = depthOf(-3.0), focusZ = 2.0f;
    const OIIO::ImageBuf pane = makeDeep(kWidth, kHeight, [&](int x, int) {
        std::vector<DeepValues> s;
        if (x >= 12 && x < 36)
            s.push_back(point(0.5f, 0, 0, 0.5f, paneZ));
        s.push_back(point(0, 0, stripe(x), 1, focusZ));
        return s;
    });
    const OIIO::ImageBuf out = refocus(pane);
    for (int x = 16; x < 32; ++x) {
        EXPECT_NEAR(out.getchannel(x, 12, 0, 0), 0.5, 1e-4) << "x " << x;
        EXPECT_NEAR(out.getchannel(x, 12, 0, 2), 0.5 * stripe(x), 1e-4) << "x " << x;
    }
    // A fog of alpha 0.75 spanning depths from 4 px in front of focus to 2 px behind it (many slabs: it is cut
    // where they meet, alpha 1 − (1 − α)^x in each piece) over a blue wall: 1/4 of the wall shows, whatever the
    // cuts.
    const OIIO::ImageBuf fog = makeDeep(kWidth, kHeight, [&](int, int) {
        return std::vector<DeepValues>{{0.3f, 0, 0, 0.75f, depthOf(-4.0), depthOf(2.0)},
                                       point(0, 0, 1, 1, depthOf(3.0))};
    });
    focus::DefocusStats stats;
    const OIIO::ImageBuf foggy = refocus(fog, focus::DefocusMethod::Layered, &stats);
    EXPECT_GT(stats.fragments, stats.samples + kWidth * kHeight * 3);  // the fog was cut into several slabs
    EXPECT_NEAR(foggy.getchannel(24, 12, 0, 0), 0.3, 1e-4);
    EXPECT_NEAR(foggy.getchannel(24, 12, 0, 2), 0.25, 1e-4);
    EXPECT_NEAR(foggy.getchannel(24, 12, 0, 3), 1.0, 1e-5);
}

/// A tidy deep image of random point and volume samples, 0–4 a pixel, some transparent, data window inside the
/// display window.
OIIO::ImageBuf randomDeep(unsigned seed)
{
    std::mt19937 rng(seed);
    std::uniform_real_distribution<float> u(0.0f, 1.0f);
    std::vector<std::vector<DeepValues>> pixels(size_t(kWidth) * kHeight);
    for (auto& list : pixels) {
        float z = 0.8f + u(rng);
        for (int n = int(u(rng) * 5); n > 0; --n) {
            const float a = u(rng) < 0.3f ? 1.0f : u(rng);
            const float zBack = u(rng) < 0.4f ? z + u(rng) : z;
            list.push_back({a * u(rng), a * u(rng), a * u(rng), a, z, zBack});
            z = zBack + 0.05f + u(rng);
        }
    }
    return makeDeep(kWidth, kHeight, [&](int x, int y) { return pixels[size_t(y) * kWidth + x]; },
                    OIIO::ROI(3, kWidth - 5, 2, kHeight - 1));
}

bool samePixels(const OIIO::ROI& a, const OIIO::ROI& b)
{
    return a.xbegin == b.xbegin && a.xend == b.xend && a.ybegin == b.ybegin && a.yend == b.yend;
}

double maxDifference(const OIIO::ImageBuf& a, const OIIO::ImageBuf& b, OIIO::ROI roi)
{
    return OIIO::ImageBufAlgo::compare(a, b, 0.0f, 0.0f, roi).maxerror;
}

/// Whether pixel (x, y) of `deep` holds two samples of one depth range (a "messy" pixel that tidying merges).
bool hasCoincidentSamples(const OIIO::ImageBuf& deep, int x, int y)
{
    const OIIO::DeepData& d = *deep.deepdata();
    const int64_t p = deep.pixelindex(x, y, 0);
    for (int s = 0; s < d.samples(p); ++s)
        for (int t = s + 1; t < d.samples(p); ++t)
            if (d.deep_value(p, d.Z_channel(), s) == d.deep_value(p, d.Z_channel(), t)
                && d.deep_value(p, d.Zback_channel(), s) == d.deep_value(p, d.Zback_channel(), t))
                return true;
    return false;
}

/// With an aperture so small that every circle is a thousandth of a pixel, a refocus is OIIO's flatten of the
/// input made tidy, to float rounding, over the data window and empty outside it, within the display window.
/// It is also the flatten of the input as it is, except where a pixel holds coincident samples: tidying merges
/// them by OpenEXR's rule (an opaque one's colour wins) where flatten composites them in file order. Returns
/// the number of those pixels.
int expectFlattenAtATinyAperture(const OIIO::ImageBuf& deep, focus::Lens lens)
{
    lens.fNumber = 1e5;
    focus::DefocusStats stats;
    const OIIO::ImageBuf out = refocus(deep, focus::DefocusMethod::Layered, &stats, lens);
    EXPECT_LT(stats.maxCocDiameter_px, 0.05);
    EXPECT_TRUE(samePixels(out.roi(), deep.roi_full()));
    OIIO::ImageBuf tidy;  // in float, as toDeepSamples tidies: merging in half would round
    EXPECT_TRUE(OIIO::ImageBufAlgo::copy(tidy, deep, OIIO::TypeFloat)) << tidy.geterror();
    for (int64_t p = 0; p < tidy.deepdata()->pixels(); ++p)
        focus::tidyDeepPixel(*tidy.deepdata(), p);
    const OIIO::ImageBuf flatTidy = OIIO::ImageBufAlgo::flatten(tidy), flatAsIs = OIIO::ImageBufAlgo::flatten(deep);
    OIIO::ROI rgba = flatTidy.roi();
    rgba.chend = 4;
    EXPECT_LT(maxDifference(out, flatTidy, rgba), 2e-6);
    int coincident = 0;
    for (int y = rgba.ybegin; y < rgba.yend; ++y)
        for (int x = rgba.xbegin; x < rgba.xend; ++x)
            for (int c = 0; c < 4; ++c)
                if (std::abs(out.getchannel(x, y, 0, c) - flatAsIs.getchannel(x, y, 0, c)) > 2e-6) {
                    EXPECT_TRUE(hasCoincidentSamples(deep, x, y)) << "pixel " << x << ", " << y;
                    ++coincident;
                    break;
                }
    const auto whole = OIIO::ImageBufAlgo::computePixelStats(out);
    const auto inside = OIIO::ImageBufAlgo::computePixelStats(out, rgba);
    for (int c = 0; c < 4; ++c) {
        EXPECT_EQ(whole.nancount[size_t(c)] + whole.infcount[size_t(c)], 0u);
        EXPECT_NEAR(whole.sum[size_t(c)], inside.sum[size_t(c)], 1e-9 + 1e-6 * std::abs(inside.sum[size_t(c)]));
    }
    return coincident;
}

TEST(DeepDefocus, TinyApertureIsTheFlattenedImage)
{
    EXPECT_EQ(expectFlattenAtATinyAperture(randomDeep(4), kLens), 0);
}

/// The Weta deep passes of ../shared/data (no camera in their headers: a 35 mm lens on a 36 mm film back,
/// depth taken as centimetres, focused at 4 m).
focus::Lens wetaLens()
{
    focus::Lens lens;
    lens.focalLength_mm = 35.0;
    lens.sensorWidth_mm = 36.0;
    lens.fNumber = 2.8;
    lens.sceneUnits = focus::LengthUnit::Centimetre;
    lens.focusDistance_mm = 4000.0;
    return lens;
}

OIIO::ImageBuf readWeta(const std::string& name)
{
    OIIO::ImageBuf buf;
    std::string error;
    EXPECT_TRUE(focus::readImage(focus::test::sharedDataDir() + "/openexr-images/deep/" + name, buf, &error)) << error;
    return buf;
}

TEST(DeepDefocus, WetaDeepPassesRefocus)
{
    if (focus::test::sharedDataDir().empty())
        GTEST_SKIP() << "../shared/data is absent: the Weta deep passes are not here";
    const OIIO::ImageBuf balls = readWeta("Balls.exr"), trunks = readWeta("Trunks.exr");
    ASSERT_TRUE(balls.deep());
    EXPECT_NE(balls.roi(), balls.roi_full());  // the data window lies inside the display window
    OIIO::ImageBuf merged;
    ASSERT_TRUE(OIIO::ImageBufAlgo::deep_merge(merged, balls, trunks)) << merged.geterror();
    for (const OIIO::ImageBuf* deep : {&balls, &trunks, static_cast<const OIIO::ImageBuf*>(&merged)}) {
        const int coincident = expectFlattenAtATinyAperture(*deep, wetaLens());
        std::cout << "[ weta ] tiny aperture: OIIO's flatten of the tidy pass; of the file as it is except at "
                  << coincident << " pixels holding coincident samples\n";
        EXPECT_LT(coincident, 100);
    }
    focus::DefocusStats stats;
    const OIIO::ImageBuf out = refocus(merged, focus::DefocusMethod::Layered, &stats, wetaLens());
    const auto pixelStats = OIIO::ImageBufAlgo::computePixelStats(out);
    for (int c = 0; c < out.nchannels(); ++c) {
        EXPECT_EQ(pixelStats.nancount[size_t(c)] + pixelStats.infcount[size_t(c)], 0u) << "channel " << c;
        EXPECT_GE(pixelStats.min[size_t(c)], -1e-6f);
    }
    EXPECT_GT(stats.maxCocDiameter_px, 4.0);
    EXPECT_GT(stats.slabs, 3);
    std::cout << "[ weta ] merged passes: " << stats.samples << " samples, " << stats.slabs << " slabs, "
              << stats.fragments << " fragments + " << stats.filledFragments << " in-filled, max CoC "
              << stats.maxCocDiameter_px << " px; samples " << stats.sampleSeconds << " s, slabs "
              << stats.fragmentSeconds << " s, in-fill " << stats.inFillSeconds << " s, bank " << stats.bankSeconds
              << " s, scatter and composite " << stats.scatterSeconds << " s\n";
}

TEST(DeepDefocus, BlurReachesPastTheDataWindow)
{
    // One opaque sample 6 px out of focus in a data window of one pixel: the output is the display window and
    // the disc lies around the sample, beyond the data window.
    const OIIO::ImageBuf deep = makeDeep(kWidth, kHeight, [&](int, int) {
        return std::vector<DeepValues>{point(1, 1, 1, 1, depthOf(6.0))};
    }, OIIO::ROI(24, 25, 12, 13));
    const OIIO::ImageBuf out = refocus(deep);
    EXPECT_TRUE(samePixels(out.roi(), deep.roi_full()));
    const auto stats = OIIO::ImageBufAlgo::computePixelStats(out);
    EXPECT_NEAR(stats.sum[3], 1.0, 1e-4);  // the sample's coverage, spread
    EXPECT_GT(out.getchannel(20, 12, 0, 3), 0.0f);
    EXPECT_EQ(out.getchannel(17, 12, 0, 3), 0.0f);
}

TEST(DeepDefocus, ResultDoesNotDependOnTheThreadCount)
{
    const OIIO::ImageBuf deep = randomDeep(7);
    const OIIO::ImageBuf one = refocus(deep, focus::DefocusMethod::Layered, nullptr, kLens, 1);
    const OIIO::ImageBuf many = refocus(deep, focus::DefocusMethod::Layered, nullptr, kLens, 4);
    EXPECT_EQ(maxDifference(one, many, one.roi()), 0.0);
}

TEST(DeepDefocus, CocAndFocusMatteChannels)
{
    // The left half in focus, the right half 4 px behind it.
    const OIIO::ImageBuf deep = makeDeep(kWidth, kHeight, [&](int x, int) {
        return std::vector<DeepValues>{point(0.5f, 0.5f, 0.5f, 1, x < kWidth / 2 ? 2.0f : depthOf(4.0))};
    });
    focus::DefocusOptions options;
    options.cocChannel = options.focusMatte = true;
    OIIO::ImageBuf out;
    ASSERT_TRUE(focus::defocus(out, deep, kLens, options)) << out.geterror();
    EXPECT_EQ(out.spec().channelnames, (std::vector<std::string>{"R", "G", "B", "A", "coc", "focus"}));
    EXPECT_NEAR(out.getchannel(4, 12, 0, 4), 0.0, 1e-4);
    EXPECT_NEAR(out.getchannel(40, 12, 0, 4), 8.0, 1e-3);  // a diameter, signed: behind focus
    EXPECT_NEAR(out.getchannel(4, 12, 0, 5), 1.0, 1e-5);
    EXPECT_NEAR(out.getchannel(40, 12, 0, 5), 0.0, 1e-5);
}

TEST(DeepDefocus, PerChannelAlphaAttenuatesItsOwnChannel)
{
    // A filter passing only red (AR = 0, AG = AB = 1) before a white wall, both in focus.
    OIIO::ImageSpec spec(4, 4, 9, OIIO::TypeFloat);
    spec.channelnames = {"R", "G", "B", "A", "AR", "AG", "AB", "Z", "ZBack"};
    spec.deep = true;
    OIIO::ImageBuf deep(spec);
    deep.deepdata()->set_all_samples(std::vector<unsigned>(16, 2));
    for (int64_t p = 0; p < 16; ++p) {
        const float filter[9] = {0, 0, 0, 1, 0, 1, 1, 1.5f, 1.5f}, wall[9] = {1, 1, 1, 1, 1, 1, 1, 2, 2};
        for (int c = 0; c < 9; ++c) {
            deep.deepdata()->set_deep_value(p, c, 0, filter[c]);
            deep.deepdata()->set_deep_value(p, c, 1, wall[c]);
        }
    }
    const OIIO::ImageBuf out = refocus(deep);
    EXPECT_NEAR(out.getchannel(1, 1, 0, 0), 1.0, 1e-5);  // red passes
    EXPECT_NEAR(out.getchannel(1, 1, 0, 1), 0.0, 1e-5);  // green and blue do not
    EXPECT_NEAR(out.getchannel(1, 1, 0, 2), 0.0, 1e-5);
}

TEST(DeepDefocus, Eq22RefusesDeepInput)
{
    OIIO::ImageBuf out;
    focus::DefocusOptions options;
    options.method = focus::DefocusMethod::Potmesil;
    EXPECT_FALSE(focus::defocus(out, randomDeep(1), kLens, options));
    const std::string error = out.geterror();
    EXPECT_NE(error.find("method=layered"), std::string::npos) << error;
}

}  // namespace
