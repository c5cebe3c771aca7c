// refocus(): thin-lens rays marched through deep images, uniform and adaptive (Soler et al. 2009 §3.4), against
// OIIO's flatten, the renderer's thin-lens ground truth and --defocus.
#include "focus/refocus.h"
#include "focus/defocus.h"
#include "focus/render.h"

#include <gtest/gtest.h>

#include <algorithm>

#include <OpenImageIO/imagebufalgo.h>

#include <cmath>
#include <iostream>

#include "defocus_helpers.h"
#include "refocus/deep_ray_march.h"
#include "focus/samples.h"
#include "test_support.h"

using focus::test::bandMeanSquare;
using focus::test::loadSample;
using focus::test::sceneLens;
using focus::test::silhouetteBand;

namespace {

/// 3×3 rays per pixel, every surface kept in deep renders (what refocus can see behind silhouettes).
focus::DeepOptions renderOptions(int width, int height)
{
    focus::DeepOptions options;
    options.width = width;
    options.height = height;
    options.supersample = 3;
    options.hits = focus::DeepHits::All;
    return options;
}

OIIO::ImageBuf deepRender(const focus::Scene& scene, int width, int height)
{
    OIIO::ImageBuf deep;
    EXPECT_TRUE(focus::renderDeep(deep, scene, renderOptions(width, height))) << deep.geterror();
    return deep;
}

OIIO::ImageBuf refocused(const OIIO::ImageBuf& deep, const focus::Lens& lens, focus::RefocusOptions options,
                         focus::RefocusStats* stats = nullptr, int nthreads = 0)
{
    options.stats = stats;
    OIIO::ImageBuf out;
    EXPECT_TRUE(focus::refocus(out, deep, lens, options, {}, nthreads)) << out.geterror();
    return out;
}

focus::RefocusOptions uniform(int spp)
{
    focus::RefocusOptions options;
    options.spp = spp;
    return options;
}

focus::RefocusOptions adaptive(double quality)
{
    focus::RefocusOptions options;
    options.adaptive = true;
    options.frequency.quality = quality;
    return options;
}

/// RMS difference of R, G, B over the whole image.
double rmse(const OIIO::ImageBuf& a, const OIIO::ImageBuf& b)
{
    return std::sqrt(bandMeanSquare(a, b, std::vector<bool>(size_t(b.spec().width) * b.spec().height, true)));
}

/// The largest difference of channels R, G, B, A of a and b.
float largestDifference(const OIIO::ImageBuf& a, const OIIO::ImageBuf& b)
{
    float worst = 0.0f;
    for (const char* channel : {"R", "G", "B", "A"}) {
        const int ca = a.spec().channelindex(channel), cb = b.spec().channelindex(channel);
        EXPECT_GE(ca, 0) << channel;
        EXPECT_GE(cb, 0) << channel;
        for (int y = b.ybegin(); y < b.yend(); ++y)
            for (int x = b.xbegin(); x < b.xend(); ++x)
                worst = std::max(worst, std::abs(a.getchannel(x, y, 0, ca) - b.getchannel(x, y, 0, cb)));
    }
    return worst;
}

/// edges rendered deep at 96×64, its lens at f/1.4 focused on the checker at 3 m, and a uniform spp=1024 refocus.
struct EdgesCase {
    focus::Scene scene = loadSample("edges.json");
    focus::Lens lens = sceneLens(scene, 1.4, 3.0);
    OIIO::ImageBuf deep = deepRender(scene, 96, 64);
    OIIO::ImageBuf reference = refocused(deep, lens, uniform(1024));
};

/// 64 × 64: squares 16 px wide nearly in focus (CoC radius 1.2 px) left, a ramp blurred to a radius of 6 px right.
OIIO::ImageBuf checkerBesideBlurredRamp(const focus::Lens& lens)
{
    const float nearZ = float(focus::test::depthForCocRadius(lens, -6.0, 64));
    const float checkerZ = float(focus::test::depthForCocRadius(lens, 1.2, 64));
    return focus::test::makeDeep(64, 64, [&](int x, int y) {
        std::vector<focus::test::DeepValues> list;
        if (x < 32) {
            const float v = ((x / 16) + (y / 16)) % 2 ? 0.9f : 0.1f;
            list.push_back({v, v, v, 1.0f, checkerZ, checkerZ});
        } else {
            list.push_back({0.1f + 0.02f * (x - 32), 0.5f, 0.3f, 1.0f, nearZ, nearZ});
        }
        return list;
    });
}

TEST(Refocus, ATinyApertureGivesTheFlattenedDeepImage)
{
    // Points and volumes, overlapping and not, some half transparent; and a rendered deep image.
    using focus::test::DeepValues;
    const OIIO::ImageBuf handMade = focus::test::makeDeep(12, 9, [](int x, int y) {
        std::vector<DeepValues> list;
        if ((x + y) % 3 != 0)
            list.push_back({0.3f, 0.1f, 0.05f, 0.5f, 1.0f + 0.05f * x, 1.0f + 0.05f * x});
        if (y % 2 == 0)
            list.push_back({0.1f, 0.2f, 0.1f, 0.4f, 1.2f, 2.5f + 0.1f * y});
        list.push_back({0.2f, 0.6f, 0.9f, 1.0f, 3.0f + 0.1f * y, 3.0f + 0.1f * y});
        return list;
    });
    focus::Lens lens = focus::test::smallFilmLens();
    lens.fNumber = 1e9;
    // A messy deep image means what its tidy form does (OpenEXR's rules), which is what flatten composites.
    OIIO::ImageBuf tidy;
    ASSERT_TRUE(focus::toDeepSamples(tidy, handMade, lens, {})) << tidy.geterror();
    float worst = largestDifference(refocused(handMade, lens, uniform(4)), OIIO::ImageBufAlgo::flatten(tidy));
    std::cout << "[ refocus ] tiny aperture, hand-made deep: largest difference from flatten " << worst << "\n";
    EXPECT_LT(worst, 1e-5f);

    const focus::Scene scene = loadSample("edges.json");
    const OIIO::ImageBuf deep = deepRender(scene, 48, 32);
    worst = largestDifference(refocused(deep, sceneLens(scene, 1e9, 1.0), uniform(4)),
                              OIIO::ImageBufAlgo::flatten(deep));
    std::cout << "[ refocus ] tiny aperture, edges.json deep: largest difference from flatten " << worst << "\n";
    EXPECT_LT(worst, 1e-5f);
}

TEST(Refocus, EveryLongCallReportsItsProgressEndingAtOne)
{
    const focus::Scene scene = loadSample("edges.json");
    const focus::Lens lens = sceneLens(scene, 2.0, 1.0);
    auto ends = [](const std::vector<float>& told) {
        return !told.empty() && told.back() == 1.0f && std::is_sorted(told.begin(), told.end());
    };
    std::vector<float> rendering;
    focus::DeepOptions render = renderOptions(48, 32);
    render.progress = [&](float done) { rendering.push_back(done); };
    OIIO::ImageBuf deep;
    ASSERT_TRUE(focus::renderDeep(deep, scene, render)) << deep.geterror();
    EXPECT_TRUE(ends(rendering));
    for (bool isAdaptive : {false, true}) {
        std::vector<float> tracing;
        focus::RefocusOptions options = isAdaptive ? adaptive(100.0) : uniform(4);
        options.progress = [&](float done) { tracing.push_back(done); };
        refocused(deep, lens, options);
        EXPECT_TRUE(ends(tracing)) << (isAdaptive ? "adaptive" : "uniform");
    }
    std::vector<float> mapping;
    focus::FrequencyOptions frequency;
    frequency.progress = [&](float done) { mapping.push_back(done); };
    OIIO::ImageBuf maps;
    ASSERT_TRUE(focus::frequencyMaps(maps, deep, lens, frequency)) << maps.geterror();
    EXPECT_TRUE(ends(mapping));
}

TEST(Refocus, ALargeApertureMatchesTheThinLensRenderBetterThanDefocusAtSilhouettes)
{
    const focus::Scene scene = loadSample("edges.json");
    const int width = 96, height = 64;
    const OIIO::ImageBuf deep = deepRender(scene, width, height);
    OIIO::ImageBuf pinhole;
    ASSERT_TRUE(focus::renderPinhole(pinhole, scene, renderOptions(width, height))) << pinhole.geterror();
    // f/1.4 focused on the background: the bars blur over it, and the deep image holds what they hide.
    const focus::Lens lens = sceneLens(scene, 1.4, 3.0);
    focus::ThinLensOptions tl;
    tl.width = width, tl.height = height, tl.samplesPerPixel = 1024, tl.seed = 7;
    OIIO::ImageBuf truth;
    ASSERT_TRUE(focus::renderThinLens(truth, scene, lens, tl)) << truth.geterror();
    focus::DefocusOptions dopt;
    focus::DefocusStats dstats;
    dopt.stats = &dstats;
    OIIO::ImageBuf defocused;
    ASSERT_TRUE(focus::defocus(defocused, deep, lens, dopt)) << defocused.geterror();
    const OIIO::ImageBuf ours = refocused(deep, lens, uniform(256));
    const int radius_px = int(std::ceil(dstats.maxCocDiameter_px / 2)) + 1;
    const std::vector<bool> band = silhouetteBand(pinhole, radius_px);
    const double refocusRmse = std::sqrt(bandMeanSquare(ours, truth, band));
    const double defocusRmse = std::sqrt(bandMeanSquare(defocused, truth, band));
    std::cout << "[ refocus ] edges 96x64 f/1.4 focus 3 m, " << radius_px
              << " px silhouette band, RMSE against the thin-lens render: refocus spp=256 " << refocusRmse
              << ", defocus (layered, deep hits=all) " << defocusRmse << "\n";
    EXPECT_LT(refocusRmse, defocusRmse);
}

TEST(Refocus, AdaptiveReachesTheUniformErrorWithFewerLensRays)
{
    // §3.4's case: a smooth background in focus (few image samples, one lens ray each) behind a bright square
    // blurred over it (many lens rays along its blurred edges only); uniform sampling pays the edges' rate
    // everywhere.
    const focus::Lens lens = focus::test::smallFilmLens();
    const float nearZ = float(focus::test::depthForCocRadius(lens, -4.0, 64)), focusZ = 2.0f;
    const OIIO::ImageBuf deep = focus::test::makeDeep(64, 64, [&](int x, int y) {
        std::vector<focus::test::DeepValues> list;
        if (x >= 24 && x < 40 && y >= 24 && y < 40)
            list.push_back({1.0f, 0.9f, 0.8f, 1.0f, nearZ, nearZ});
        list.push_back({0.2f + 0.5f * x / 64, 0.2f + 0.5f * y / 64, 0.4f, 1.0f, focusZ, focusZ});
        return list;
    });
    const OIIO::ImageBuf reference = refocused(deep, lens, uniform(1024));
    focus::RefocusStats a, u;
    const double adaptiveRmse = rmse(refocused(deep, lens, adaptive(100.0), &a), reference);
    const double uniformRmse = rmse(refocused(deep, lens, uniform(8), &u), reference);
    std::cout << "[ refocus ] blurred square over a focused gradient, RMSE against uniform spp=1024: adaptive k=100 "
              << adaptiveRmse << " with " << a.lens_rays << " lens rays (" << a.image_samples
              << " image samples), uniform spp=8 " << uniformRmse << " with " << u.lens_rays << "\n";
    EXPECT_LE(adaptiveRmse, uniformRmse);
    EXPECT_LT(a.lens_rays, u.lens_rays);
}

TEST(Refocus, SharedSamplesKeepTheEdgesOfASharpCheckerWhereTheProxyShowsThem)
{
    // checkerBesideBlurredRamp: the checker's power lies mostly below ρ = 4ξ² = 1, its edges above. Sampled a
    // quarter as densely and rebuilt, the edges soften, a bias no ray count takes back; the check against a
    // defocused proxy gives the pixels along them their own samples, and the rest still share theirs.
    const focus::Lens lens = focus::test::smallFilmLens();
    const OIIO::ImageBuf deep = checkerBesideBlurredRamp(lens);
    const OIIO::ImageBuf reference = refocused(deep, lens, uniform(1024));
    focus::RefocusOptions unchecked = adaptive(1000.0), own = adaptive(1000.0);
    unchecked.checkReconstruction = false;
    own.minDensity = 1.0;
    focus::RefocusStats c, u, o;
    const double checkedRmse = rmse(refocused(deep, lens, adaptive(1000.0), &c), reference);
    const double uncheckedRmse = rmse(refocused(deep, lens, unchecked, &u), reference);
    const double ownRmse = rmse(refocused(deep, lens, own, &o), reference);
    std::cout << "[ refocus ] sharp checker beside a blurred ramp, k=1000, RMSE against uniform spp=1024: "
              << "checked " << checkedRmse << " (" << c.image_samples << " image samples, " << c.lens_rays
              << " rays), unchecked " << uncheckedRmse << " (" << u.image_samples << ", " << u.lens_rays
              << "), every pixel its own " << ownRmse << " (" << o.image_samples << ", " << o.lens_rays << ")\n";
    EXPECT_LT(checkedRmse, 0.8 * uncheckedRmse);
    EXPECT_LE(checkedRmse, ownRmse);
    EXPECT_LT(c.lens_rays, o.lens_rays);
}

TEST(Refocus, AScaledDownDensitySharesMoreAndKeepsEachSampledPixelsStrata)
{
    // edges at f/1.4, focused on its checker: the maps' ρ is 2–4 over the sharp squares, where a pixel's value
    // varies with where in it a ray starts though its predicted lens variance is nil (n = 1). At a tenth of ρ the pixels
    // the check gives a sample still draw ⌊ρ⌋ of them, their area's strata; with one ray each they came out
    // 3.1× the default's RMSE (single pixels 0.75 off), with the strata 1.04×.
    const EdgesCase edges;
    const focus::Lens& lens = edges.lens;
    const OIIO::ImageBuf &deep = edges.deep, &reference = edges.reference;
    focus::RefocusOptions scaled = adaptive(1000.0);
    scaled.densityScale = 0.1;
    focus::RefocusStats d, s;
    const double defaultRmse = rmse(refocused(deep, lens, adaptive(1000.0), &d), reference);
    const double scaledRmse = rmse(refocused(deep, lens, scaled, &s), reference);
    std::cout << "[ refocus ] edges 96×64, k=1000: RMSE against uniform spp=1024 at ρ " << defaultRmse << " ("
              << d.image_samples << " image samples, " << d.lens_rays << " rays), at ρ/10 " << scaledRmse << " ("
              << s.image_samples << ", " << s.lens_rays << ")\n";
    EXPECT_LT(s.image_samples, d.image_samples);
    EXPECT_LT(s.lens_rays, d.lens_rays);
    EXPECT_LT(scaledRmse, 1.5 * defaultRmse);
}

TEST(Refocus, TheProxyCheckWorksOnAnyWindowOfTheImage)
{
    // The proxy the check rebuilds covers the pixels refocused: the display window of a deep image whose data
    // window is smaller (black where it has no pixels), or a region away from the image's origin.
    const focus::Scene scene = loadSample("edges.json");
    const focus::Lens lens = sceneLens(scene, 1.4, 3.0);
    const OIIO::ImageBuf full = deepRender(scene, 96, 64);
    OIIO::ImageBuf deep = OIIO::ImageBufAlgo::crop(full, OIIO::ROI(20, 80, 10, 50));
    ASSERT_TRUE(deep.deep()) << deep.geterror();
    const OIIO::ImageBuf out = refocused(deep, lens, adaptive(100.0));
    EXPECT_EQ(out.roi(), OIIO::ROI(0, 96, 0, 64, 0, 1, 0, 4));
    EXPECT_EQ(out.getchannel(5, 5, 0, 3), 0.0f);    // far from the data
    EXPECT_GT(out.getchannel(50, 30, 0, 3), 0.99f);  // inside it: opaque
    const focus::Lens small = focus::test::smallFilmLens();
    const OIIO::ImageBuf checker = checkerBesideBlurredRamp(small);
    const OIIO::ROI window(8, 56, 12, 60);
    auto region = [&](const focus::RefocusOptions& options) {
        OIIO::ImageBuf out;
        EXPECT_TRUE(focus::refocus(out, checker, small, options, window)) << out.geterror();
        EXPECT_EQ(out.roi(), OIIO::ROI(8, 56, 12, 60, 0, 1, 0, 4));
        return out;
    };
    focus::RefocusOptions unchecked = adaptive(1000.0);
    unchecked.checkReconstruction = false;
    const OIIO::ImageBuf reference = region(uniform(1024));
    const double checkedRmse = rmse(region(adaptive(1000.0)), reference);
    const double uncheckedRmse = rmse(region(unchecked), reference);
    std::cout << "[ refocus ] the checker's window [8, 56) × [12, 60): RMSE checked " << checkedRmse << ", unchecked "
              << uncheckedRmse << "\n";
    EXPECT_LT(checkedRmse, 0.8 * uncheckedRmse);  // the proxy's edges where the window's are
}

TEST(Refocus, APixelsRaysMeasureTheVarianceOverItsAreaAndTheLens)
{
    // A white half-plane (x < 32) blurred to a radius of 4 px over a black background in focus: the rays of
    // pixel 31 split between them about evenly, variance ≈ f(1 − f) ≈ ¼; pixel 10's all meet white.
    const focus::Lens lens = focus::test::smallFilmLens();
    const float nearZ = float(focus::test::depthForCocRadius(lens, -4.0, 64));
    const OIIO::ImageBuf deep = focus::test::makeDeep(64, 16, [&](int x, int) {
        std::vector<focus::test::DeepValues> list;
        if (x < 32)
            list.push_back({1.0f, 1.0f, 1.0f, 1.0f, nearZ, nearZ});
        list.push_back({0.0f, 0.0f, 0.0f, 1.0f, 2.0f, 2.0f});
        return list;
    });
    OIIO::ImageBuf samples;
    ASSERT_TRUE(focus::toDeepSamples(samples, deep, lens, {})) << samples.geterror();
    const focus::detail::DeepRayMarcher marcher(samples, lens, 1e-3);
    std::vector<double> mean(marcher.channels().size());
    const double edge = marcher.tracePixel(31, 8, 256, 0, 4, mean.data());
    EXPECT_GT(mean[0], 0.3);
    EXPECT_LT(mean[0], 0.7);
    EXPECT_NEAR(edge, mean[0] * (1.0 - mean[0]), 1e-9);  // a two-valued ray: its variance is f(1 − f)
    const double inside = marcher.tracePixel(10, 8, 256, 0, 4, mean.data());
    EXPECT_NEAR(mean[0], 1.0, 1e-9);
    EXPECT_NEAR(inside, 0.0, 1e-12);
}

TEST(Refocus, RefiningByTheMeasuredVarianceSavesMoreRaysThanItCostsInError)
{
    // The estimator's σ² bounds the variance from above (several times over at the median): the rays the
    // pilot measures let most pixels stop short of the predicted n. Error falls as n^−¾ or slower, so 2× fewer
    // rays spent evenly would cost at least 1.68× the error.
    const EdgesCase edges;
    const focus::Lens& lens = edges.lens;
    const OIIO::ImageBuf &deep = edges.deep, &reference = edges.reference;
    focus::RefocusOptions predicted = adaptive(300.0);
    predicted.refine = false;
    focus::RefocusStats p, r;
    const double predictedRmse = rmse(refocused(deep, lens, predicted, &p), reference);
    const double refinedRmse = rmse(refocused(deep, lens, adaptive(300.0), &r), reference);
    std::cout << "[ refocus ] edges 96x64 k=300: predicted n " << p.lens_rays << " lens rays, RMSE " << predictedRmse
              << "; refined " << r.lens_rays << ", RMSE " << refinedRmse << "\n";
    EXPECT_LT(2 * r.lens_rays, p.lens_rays);
    EXPECT_LE(refinedRmse, 1.25 * predictedRmse);
}

TEST(Refocus, AHighlightThePilotRaysMissKeepsThePredictedRays)
{
    // One pixel of radiance 2000 blurred to a radius of 8 px over black in focus: a ray from the disc meets it
    // once in ~200, so 16 pilot rays mostly see black; the prediction, which sees the highlight's energy, keeps
    // a floor under n there.
    const focus::Lens lens = focus::test::smallFilmLens();
    const float nearZ = float(focus::test::depthForCocRadius(lens, -8.0, 48));
    const OIIO::ImageBuf deep = focus::test::makeDeep(48, 48, [&](int x, int y) {
        std::vector<focus::test::DeepValues> list;
        if (x == 24 && y == 24)
            list.push_back({2000.0f, 2000.0f, 2000.0f, 1.0f, nearZ, nearZ});
        list.push_back({0.0f, 0.0f, 0.0f, 1.0f, 2.0f, 2.0f});
        return list;
    });
    const OIIO::ImageBuf reference = refocused(deep, lens, uniform(4096));
    focus::RefocusStats a;
    const OIIO::ImageBuf image = refocused(deep, lens, adaptive(1000.0), &a);
    const double adaptiveRmse = rmse(image, reference);
    focus::RefocusOptions pilotOnly = adaptive(1000.0);
    pilotOnly.frequency.maxLensSamples = pilotOnly.pilotRays;  // what 16 rays a pixel give
    const double pilotRmse = rmse(refocused(deep, lens, pilotOnly), reference);
    std::cout << "[ refocus ] highlight blurred to 8 px: adaptive k=1000 RMSE " << adaptiveRmse << " with "
              << a.lens_rays << " lens rays; 16 rays a pixel " << pilotRmse << "\n";
    EXPECT_LT(3.0 * adaptiveRmse, pilotRmse);
}

TEST(Refocus, TheResultDoesNotDependOnTheThreadCount)
{
    const focus::Scene scene = loadSample("edges.json");
    const OIIO::ImageBuf deep = deepRender(scene, 48, 32);
    const focus::Lens lens = sceneLens(scene, 2.0, 1.0);
    for (const focus::RefocusOptions& options : {uniform(16), adaptive(300.0)}) {
        const OIIO::ImageBuf one = refocused(deep, lens, options, nullptr, 1);
        const OIIO::ImageBuf two = refocused(deep, lens, options, nullptr, 2);
        const auto result = OIIO::ImageBufAlgo::compare(one, two, 0.0f, 0.0f);
        EXPECT_EQ(result.maxerror, 0.0) << (options.adaptive ? "adaptive" : "uniform");
    }
}

TEST(Refocus, BadOptionsAreRefused)
{
    const OIIO::ImageBuf deep = focus::test::makeDeep(4, 4, [](int, int) {
        return std::vector<focus::test::DeepValues>{{0.5f, 0.5f, 0.5f, 1.0f, 2.0f, 2.0f}};
    });
    OIIO::ImageBuf out;
    EXPECT_FALSE(focus::refocus(out, deep, focus::test::smallFilmLens(), uniform(0)));
    EXPECT_NE(out.geterror().find("spp"), std::string::npos);
    focus::RefocusOptions options = adaptive(1000.0);
    options.neighbours = 0;
    EXPECT_FALSE(focus::refocus(out, deep, focus::test::smallFilmLens(), options));
    EXPECT_NE(out.geterror().find("neighbours"), std::string::npos);
    options = adaptive(1000.0);
    options.pilotRays = 0;
    EXPECT_FALSE(focus::refocus(out, deep, focus::test::smallFilmLens(), options));
    EXPECT_NE(out.geterror().find("pilot"), std::string::npos);
    options = adaptive(1000.0);
    options.densityScale = 1.5;
    EXPECT_FALSE(focus::refocus(out, deep, focus::test::smallFilmLens(), options));
    EXPECT_NE(out.geterror().find("density scale"), std::string::npos);
}

}  // namespace
