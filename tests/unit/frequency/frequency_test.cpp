// The frequency estimator of Soler et al. 2009 (src/frequency/): its FFT and spectra, the propagation of frequency
// samples, the occlusion buffer and the maps. The validation of §4.1 against the thin-lens renderer is
// tests/validation/frequency_validation_test.cpp.
#include "focus/frequency.h"
#include "focus/samples.h"

#include "frequency/occluders.h"
#include "frequency/samples.h"
#include "frequency/spectrum.h"
#include "frequency/spread.h"
#include "test_support.h"

#include <gtest/gtest.h>

#include <OpenImageIO/imagebufalgo.h>
#include <OpenImageIO/strutil.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <random>

namespace {

namespace detail = focus::detail;

// ---- Windowed spectra ----------------------------------------------------------------------------------------

detail::PixelPlanes planes(int w, int h, int channels, const std::function<float(int, int, int)>& value)
{
    detail::PixelPlanes p{w, h, channels, std::vector<float>(size_t(w) * h * channels)};
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x)
            for (int c = 0; c < channels; ++c)
                p.values[(size_t(y) * w + x) * channels + c] = value(x, y, c);
    return p;
}

TEST(FrequencySpectrum, ASinusoidLandsInItsRingWithItsVariance)
{
    // 8 cycles across a 64-pixel window along a diagonal-free axis, amplitude 0.5 in all three channels.
    const auto image =
        planes(64, 64, 3, [](int x, int, int) { return float(0.5 + 0.5 * std::cos(2 * M_PI * 8 * x / 64.0)); });
    const detail::SpectrumWindow window(64);
    const detail::RadialSpectrum s = detail::maskedPowerSpectrum(image, window, 0, 0, std::vector<uint8_t>(64 * 64, 1));
    EXPECT_NEAR(s.acPower(), 0.125, 0.125 * 0.02);  // A²/2 (Parseval)
    EXPECT_GT(s.power[8], 0.6 * s.acPower());       // the Hann window spreads it over rings 7–9 only
    EXPECT_NEAR(detail::powerPercentile(s, 0.98), 8.0 / 64, 1.5 / 64);
}

TEST(FrequencySpectrum, TheCrossSpectrumKeepsTheImageAndDropsIndependentNoise)
{
    std::mt19937 rng(5);
    std::normal_distribution<float> noise(0.0f, 0.05f);
    auto smooth = [](int x, int y, int) { return float(0.5 + 0.3 * std::sin(2 * M_PI * (3 * x + 2 * y) / 64.0)); };
    const auto clean = planes(64, 64, 3, smooth);
    const auto a = planes(64, 64, 3, [&](int x, int y, int c) { return smooth(x, y, c) + noise(rng); });
    const auto b = planes(64, 64, 3, [&](int x, int y, int c) { return smooth(x, y, c) + noise(rng); });
    const detail::SpectrumWindow window(64);
    const std::vector<uint8_t> all(64 * 64, 1);
    const detail::RadialSpectrum self = detail::crossPowerSpectrum(clean, clean, window, 0, 0);
    const detail::RadialSpectrum power = detail::maskedPowerSpectrum(clean, window, 0, 0, all);
    for (size_t r = 0; r < power.power.size(); ++r)
        EXPECT_NEAR(self.power[r], power.power[r], 1e-9) << r;
    const double truth = detail::powerPercentile(power, 0.98);
    // White noise of σ = 0.05 holds 0.0025 of power spread up to the corner: it alone would put the 98th
    // percentile near 0.6 cycles per pixel; the cross-spectrum of two independent renders leaves it out.
    EXPECT_GT(detail::powerPercentile(detail::maskedPowerSpectrum(a, window, 0, 0, all), 0.98), truth + 0.2);
    EXPECT_NEAR(detail::powerPercentile(detail::crossPowerSpectrum(a, b, window, 0, 0), 0.98), truth, 0.03);
}

TEST(FrequencySpectrum, MaskedPixelsAddNoPower)
{
    // Left half a fine stripe pattern, right half a different constant: masking the right half leaves the stripes.
    const auto image = planes(32, 32, 1, [](int x, int, int) { return x < 16 ? float(x % 2) : 5.0f; });
    std::vector<uint8_t> left(32 * 32, 0);
    for (int y = 0; y < 32; ++y)
        for (int x = 0; x < 16; ++x)
            left[size_t(y) * 32 + x] = 1;
    const detail::SpectrumWindow window(32);
    const detail::RadialSpectrum s = detail::maskedPowerSpectrum(image, window, 0, 0, left);
    EXPECT_GT(detail::powerPercentile(s, 0.5), 0.3);  // the stripes, at 0.5 cycles per pixel
    EXPECT_LT(s.acPower(), 0.3);                        // not the step to 5, whose power would be ~6
}

// ---- Frequency samples ---------------------------------------------------------------------------------------

/// A spectrum with all its power `energy` in ring `ring` of a 32-pixel window.
detail::RadialSpectrum oneRing(int ring, double energy)
{
    detail::RadialSpectrum s{32, std::vector<double>(24, 0.0)};
    s.power[size_t(ring)] = energy;
    return s;
}

TEST(FrequencySamples, TheShearMovesPowerToTheLensAndTheApertureCutsIt)
{
    std::vector<detail::FrequencySample> inFocus, defocused;
    detail::addSurfaceSamples(inFocus, oneRing(8, 1.0), 0.0, 256, 1);
    detail::addSurfaceSamples(defocused, oneRing(8, 1.0), 6.0, 256, 1);
    ASSERT_EQ(defocused.size(), 256u);
    double energy = 0.0;
    for (size_t i = 0; i < defocused.size(); ++i) {
        EXPECT_NEAR(std::abs(defocused[i].spatial), 8.0 / 32, 0.5 / 32 + 1e-12);
        EXPECT_DOUBLE_EQ(defocused[i].angular, 6.0 * defocused[i].spatial);  // §3.3.1
        EXPECT_DOUBLE_EQ(inFocus[i].angular, 0.0);
        energy += defocused[i].energy;
    }
    EXPECT_NEAR(energy, 1.0, 1e-12);
    // In focus every ray of the pixel meets one point: nothing varies over the lens.
    EXPECT_DOUBLE_EQ(detail::lensVariance(inFocus), 0.0);
    // At CoC 6 px the lens spans 1.5 cycles of it: almost all its power varies over the lens.
    EXPECT_GT(detail::lensVariance(defocused), 0.95);
    EXPECT_LT(detail::lensVariance(defocused), 1.1);
    EXPECT_NEAR(detail::imageBandwidth(inFocus, 0.98), 8.5 / 32, 0.5 / 32);
}

TEST(FrequencySamples, TheBandwidthIsTheFrequencyWherePowerSortedByFrequencyReachesTheFraction)
{
    // Against sorting every sample: sets of many sizes, with repeated frequencies and samples the aperture stops.
    std::mt19937 rng(9);
    std::uniform_int_distribution<int> ring(0, 40);
    std::uniform_real_distribution<double> u(0.0, 1.0);
    for (const int n : {1, 2, 7, 33, 100, 1000, 4096, -64, -200, -1000}) {
        // n < 0: |n| samples of whole energies the aperture passes whole, whose sums hit the fractions exactly.
        std::vector<detail::FrequencySample> samples;
        for (int i = 0; i < std::abs(n); ++i)
            samples.push_back({(u(rng) < 0.5 ? -1 : 1) * ring(rng) / 32.0, n < 0 ? 0.0 : u(rng) < 0.2 ? 1.0 : 3 * u(rng),
                               n < 0 ? double(1 + i % 3) : u(rng)});
        std::vector<std::pair<double, double>> sorted;
        double total = 0.0;
        for (const detail::FrequencySample& s : samples) {
            sorted.emplace_back(std::abs(s.spatial), s.energy * detail::aperturePower(s.angular));
            total += sorted.back().second;
        }
        std::sort(sorted.begin(), sorted.end());
        for (const double fraction : {0.0, 0.25, 0.3, 0.5, 0.98, 1.0}) {
            double below = 0.0, expected = sorted.back().first;
            for (const auto& [frequency, power] : sorted)
                if ((below += power) >= fraction * total) {
                    expected = frequency;
                    break;
                }
            EXPECT_EQ(detail::imageBandwidth(samples, fraction), expected) << n << " samples, fraction " << fraction;
        }
    }
}

TEST(FrequencySamples, NearFocusTheVarianceIsTheGradientsOverTheLensAtItsWorstPhase)
{
    // A cosine of power 1 at ω cycles per aperture varies over the lens by 1 − â(ω)² on average over its phase,
    // (πω)²/4 for small ω; the largest over the phase, 1 − â(2ω), is twice that.
    const std::vector<detail::FrequencySample> slow = {{0.01, 0.05, 1.0}};
    const double average = 1.0 - detail::aperturePower(0.05);
    EXPECT_NEAR(average, std::pow(M_PI * 0.05, 2) / 4, 1e-4);
    EXPECT_NEAR(detail::lensVariance(slow), 2.0 * average, 1e-3);
    EXPECT_NEAR(detail::apertureAmplitude(0.7), 2.0 * std::cyl_bessel_j(1.0, M_PI * 0.7) / (M_PI * 0.7), 1e-4);
}

TEST(FrequencySamples, DefocusLowersTheBandwidthOfATwoBandTexture)
{
    auto bandwidthAt = [](double coc) {
        detail::RadialSpectrum s = oneRing(1, 1.0);
        s.power[10] = 1.0;
        std::vector<detail::FrequencySample> samples;
        detail::addSurfaceSamples(samples, s, coc, 512, 7);
        return detail::imageBandwidth(samples, 0.98);
    };
    EXPECT_GT(bandwidthAt(0.0), 9.5 / 32);
    EXPECT_LT(bandwidthAt(8.0), 1.5 / 32);  // |â(8·10/32)|² ≈ 0.004: the fine band is gone
    EXPECT_DOUBLE_EQ(detail::aperturePower(0.0), 1.0);
    EXPECT_NEAR(detail::aperturePower(1.2197), 0.0, 1e-6);  // the first zero of the disc's jinc
}

TEST(FrequencySamples, AnOccluderAddsItsStepAndConvolvesWhatIsBehind)
{
    std::vector<detail::FrequencySample> samples;
    detail::addSurfaceSamples(samples, oneRing(2, 0.5), 0.0, 100, 3);
    const std::vector<detail::FrequencySample> before = samples;
    detail::RadialSpectrum blocker{32, std::vector<double>(24, 0.0)};
    for (int r = 1; r < 24; ++r)
        blocker.power[size_t(r)] = 1.0 / r;
    detail::addOccluder(samples, 10.0, 2.0, blocker, 100, 4);
    ASSERT_EQ(samples.size(), 200u);
    for (size_t i = 0; i < 100; ++i) {  // the texture, each sample shifted by a blocker frequency sheared from c = 10
        const double shift = samples[i].spatial - before[i].spatial;
        EXPECT_GE(std::abs(shift), 0.5 / 32 - 1e-12);
        EXPECT_LE(std::abs(shift), 23.5 / 32 + 1e-12);
        EXPECT_NEAR(samples[i].angular - before[i].angular, 10.0 * shift, 1e-12);
    }
    for (size_t i = 100; i < 200; ++i) {  // the step itself: a Dirac in angle at the occluder
        EXPECT_NEAR(samples[i].angular, 10.0 * samples[i].spatial, 1e-12);
        EXPECT_NEAR(samples[i].energy, 0.02, 1e-12);
    }
    // A blurred step over an in-focus surface: the lens sees it, the image keeps only its low frequencies.
    EXPECT_GT(detail::lensVariance(samples), 0.8 * 2.5);
    EXPECT_LT(detail::imageBandwidth(samples, 0.98), 0.4);
}

TEST(FrequencySpectrum, WithoutThePixelFilterTheRadiancesSpectrumRemains)
{
    // A box pixel keeps sinc²(f) of the radiance's power at f cycles per pixel: (2/π)² at Nyquist.
    const detail::RadialSpectrum radiance = detail::withoutPixelFilter({16, std::vector<double>(13, 1.0)});
    EXPECT_EQ(radiance.power[0], 1.0);
    const double sinc = std::sin(M_PI / 4) / (M_PI / 4);
    EXPECT_NEAR(radiance.power[4], 1.0 / (sinc * sinc), 1e-12);
    EXPECT_NEAR(radiance.power[8], M_PI * M_PI / 4, 1e-12);
    EXPECT_NEAR(radiance.power[12], M_PI * M_PI / 4, 1e-12);  // the diagonal's rings, past Nyquist: as at it
}

TEST(FrequencySpectrum, ConservativeExtensionsOfTheInputsSpectrum)
{
    // Power past Nyquist: the top octave's again, ∝ 1/ω, up to the bound.
    detail::RadialSpectrum s{16, std::vector<double>(13, 0.0)};
    s.power[2] = 1.0;
    s.power[5] = 0.5;  // 5/16 lies in the top octave, ¼–½
    const detail::RadialSpectrum extended = detail::withPowerPastNyquist(s, 1.0);
    ASSERT_EQ(extended.power.size(), 17u);
    EXPECT_NEAR(extended.acPower(), 2.0, 1e-12);
    EXPECT_GT(extended.power[8], extended.power[16]);
    EXPECT_EQ(detail::withPowerPastNyquist(detail::RadialSpectrum{16, {0.0, 1.0, 0.0}}, 1.0).acPower(), 1.0);
    // One order slower: a step's 1/ω² rings become the paper's 1/ω.
    detail::RadialSpectrum step{16, std::vector<double>(13, 0.0)};
    for (int r = 1; r < 13; ++r)
        step.power[size_t(r)] = 1.0 / (r * r);
    const detail::RadialSpectrum tilted = detail::withSlowerFallOff(step);
    for (int r = 1; r < 13; ++r)
        EXPECT_NEAR(tilted.power[size_t(r)], 1.0 / r, 1e-12);
}

// ---- The occlusion buffer ------------------------------------------------------------------------------------

/// 32×32: left of x = 12 a surface at CoC `nearCoc` in front, right of it one at `farCoc`; colours 1 and 0.
detail::VisibleSurfaces twoLayers(double nearCoc, double farCoc)
{
    detail::VisibleSurfaces s;
    s.colour = planes(32, 32, 1, [](int x, int, int) { return x < 12 ? 1.0f : 0.0f; });
    for (int y = 0; y < 32; ++y)
        for (int x = 0; x < 32; ++x) {
            s.depth.push_back(x < 12 ? 1.0 : 2.0);
            s.coc_px.push_back(x < 12 ? nearCoc : farCoc);
        }
    return s;
}

TEST(FrequencyOcclusion, TheDoubleConeMeetsABlurredOccluderOnly)
{
    const detail::VisibleSurfaces blurredFront = twoLayers(10.0, 0.0);
    const detail::OcclusionBuffer buffer(blurredFront);
    EXPECT_EQ(buffer.silhouettes(), 32u);  // the column x = 11
    // Background pixels whose lens rays pass within the front layer's CoC disc (radius 5, +1 for the pixel).
    const auto near = buffer.occludersOf(blurredFront, 16, 16, 0);
    ASSERT_EQ(near.size(), 1u);
    EXPECT_DOUBLE_EQ(near[0].coc_px, 10.0);
    EXPECT_DOUBLE_EQ(near[0].contrast, 1.0);  // a step of 1 between the layers' colours
    EXPECT_TRUE(buffer.occludersOf(blurredFront, 18, 16, 0).empty());
    // The occluder's own pixels see past their silhouette too.
    EXPECT_EQ(buffer.occludersOf(blurredFront, 8, 16, 0).size(), 1u);

    // In focus in front of a blurred background: the rays of a background pixel meet the front layer's depth
    // where their cone is a point, so only the silhouette's neighbours see it.
    const detail::VisibleSurfaces sharpFront = twoLayers(0.0, 10.0);
    const detail::OcclusionBuffer sharp(sharpFront);
    EXPECT_EQ(sharp.occludersOf(sharpFront, 12, 16, 0).size(), 1u);
    EXPECT_TRUE(sharp.occludersOf(sharpFront, 14, 16, 0).empty());
    // A grid pixel speaks for the pixels up to its footprint away: it gathers what any of them meets.
    EXPECT_EQ(sharp.occludersOf(sharpFront, 14, 16, 2).size(), 1u);
    EXPECT_EQ(buffer.occludersOf(blurredFront, 18, 16, 1).size(), 1u);
}

TEST(FrequencyOcclusion, ConeCoverageIsTheLayersShareOfEachPixelsDisc)
{
    // A scattered layer (CoC 12 px) among other pixels; the fractions of discs of radius 6.5 ∓ reach it covers,
    // counted pixel by pixel, give each pixel's f(1 − f) (0.25 where the fractions straddle one half).
    std::mt19937 rng(5);
    std::bernoulli_distribution inLayer(0.3);
    detail::VisibleSurfaces s;
    s.colour = planes(40, 40, 1, [](int, int, int) { return 0.0f; });
    for (int i = 0; i < 40 * 40; ++i) {
        s.depth.push_back(1.0);
        s.coc_px.push_back(inLayer(rng) ? 12.0 : 0.0);
    }
    const auto expected = [&](int px, int py, double reach) {
        const double radius = 6.5, area = M_PI * radius * radius;
        double inner = 0, outer = 0;
        for (int qy = 0; qy < 40; ++qy)
            for (int qx = 0; qx < 40; ++qx) {
                const double r2 = double(qx - px) * (qx - px) + double(qy - py) * (qy - py);
                if (s.coc_px[s.index(qx, qy)] == 12.0) {
                    inner += radius - reach >= 0 && r2 <= (radius - reach) * (radius - reach) ? 1 : 0;
                    outer += r2 <= (radius + reach) * (radius + reach) ? 1 : 0;
                }
            }
        const double low = std::min(1.0, inner / area), high = std::min(1.0, outer / area);
        return low <= 0.5 && high >= 0.5 ? 0.25 : std::max(low * (1 - low), high * (1 - high));
    };
    for (const auto& [x, y] : {std::make_pair(20, 20), std::make_pair(1, 2), std::make_pair(38, 30)}) {
        const detail::ConeCoverage coverage(s, x, y, 12.0, 3);
        EXPECT_DOUBLE_EQ(coverage.stepVariance(x, y, 3 * std::sqrt(2.0)), expected(x, y, 3 * std::sqrt(2.0)));
        for (int py = std::max(0, y - 3); py <= std::min(39, y + 3); ++py)
            for (int px = std::max(0, x - 3); px <= std::min(39, x + 3); ++px)
                for (const double reach : {0.0, std::sqrt(0.5), 2.0})
                    ASSERT_DOUBLE_EQ(coverage.stepVariance(px, py, reach), expected(px, py, reach))
                        << px << "," << py << " reach " << reach;
    }
}

// ---- The maps ------------------------------------------------------------------------------------------------

/// A 64×64 RGBA + Z plane at depth `depth` (m) with a colour pattern.
OIIO::ImageBuf texturedPlane(double depth, const std::function<float(int, int)>& pattern)
{
    OIIO::ImageBuf image = focus::test::makeImage(64, 64, {"R", "G", "B", "A", "Z"});
    for (int y = 0; y < 64; ++y)
        for (int x = 0; x < 64; ++x) {
            const float v = pattern(x, y);
            const float pixel[5] = {v, v, v, 1.0f, float(depth)};
            image.setpixel(x, y, pixel, 5);
        }
    return image;
}

focus::Lens testLens(double fNumber, double focus_m)
{
    focus::Lens lens;
    lens.focalLength_mm = 50;
    lens.fNumber = fNumber;
    lens.focusDistance_mm = 1000 * focus_m;
    return lens;
}

float mapAt(const OIIO::ImageBuf& maps, const char* channel, int x, int y)
{
    return maps.getchannel(x, y, 0, maps.spec().channelindex(channel));
}

TEST(FrequencyMaps, LensSampleCountIsEquationSixClampedToOneAndNl)
{
    focus::FrequencyOptions options;  // k = 1000, N_l = 2500
    EXPECT_EQ(focus::lensSampleCount(0.0, options), 1);
    EXPECT_EQ(focus::lensSampleCount(-1.0, options), 1);
    EXPECT_EQ(focus::lensSampleCount(1e-3, options), 10);  // 1000 · (10⁻³)^(2/3)
    EXPECT_EQ(focus::lensSampleCount(1.0, options), 1000);
    EXPECT_EQ(focus::lensSampleCount(1e3, options), 2500);
    options.quality = 10.0;
    EXPECT_EQ(focus::lensSampleCount(0.125, options), 3);  // ⌈10 · 0.25⌉
}

TEST(FrequencyMaps, AConstantImageNeedsOneSampleEverywhere)
{
    const OIIO::ImageBuf flat = texturedPlane(3.0, [](int, int) { return 0.4f; });
    OIIO::ImageBuf maps;
    ASSERT_TRUE(focus::frequencyMaps(maps, flat, testLens(2, 1), {})) << maps.geterror();
    EXPECT_EQ(maps.spec().channelnames,
              (std::vector<std::string>{"bandwidth", "density", "lensvariance", "lenssamples"}));
    for (const char* channel : {"bandwidth", "density", "lensvariance"})
        EXPECT_EQ(mapAt(maps, channel, 30, 30), 0.0f) << channel;
    EXPECT_EQ(mapAt(maps, "lenssamples", 30, 30), 1.0f);
}

TEST(FrequencyMaps, FocusTradesImageSamplesForLensSamples)
{
    // A gradient and fine stripes (period 4 px) on a plane at 3 m, 64 px across a 50 mm lens at f/2: in focus
    // the stripes are sharp and the lens sees one point; focused at 0.3 m they blur over a CoC of 6.7 px and
    // the gradient is most of what the image keeps, while the lens sees all the stripes' variance.
    const OIIO::ImageBuf stripes = texturedPlane(
        3.0, [](int x, int) { return float(0.5 + 0.3 * std::sin(2 * M_PI * x / 64) + 0.2 * std::sin(M_PI * x / 2)); });
    OIIO::ImageBuf sharp, blurred;
    ASSERT_TRUE(focus::frequencyMaps(sharp, stripes, testLens(2, 3), {})) << sharp.geterror();
    ASSERT_TRUE(focus::frequencyMaps(blurred, stripes, testLens(2, 0.3), {})) << blurred.geterror();
    EXPECT_GT(mapAt(sharp, "bandwidth", 32, 32), 0.25);
    EXPECT_NEAR(mapAt(sharp, "density", 32, 32), 4 * std::pow(mapAt(sharp, "bandwidth", 32, 32), 2), 1e-6);
    EXPECT_EQ(mapAt(sharp, "lensvariance", 32, 32), 0.0f);
    EXPECT_EQ(mapAt(sharp, "lenssamples", 32, 32), 1.0f);
    EXPECT_LT(mapAt(blurred, "bandwidth", 32, 32), 0.5 * mapAt(sharp, "bandwidth", 32, 32));
    EXPECT_GT(mapAt(blurred, "lensvariance", 32, 32), 0.02);  // the stripes' variance, 0.2²/2, and more
    // Eq. 6 with the default k = 1000.
    EXPECT_NEAR(mapAt(blurred, "lenssamples", 32, 32),
                std::ceil(1000 * std::pow(mapAt(blurred, "lensvariance", 32, 32), 1 / 1.5)), 1.0);
}

TEST(FrequencyMaps, DeterministicAndTheSameForDeepInputAndRegions)
{
    std::mt19937 rng(11);
    std::uniform_real_distribution<float> u(0.0f, 1.0f);
    std::vector<float> noise(64 * 64);
    for (float& v : noise)
        v = u(rng);
    OIIO::ImageBuf image = texturedPlane(3.0, [&](int x, int y) { return noise[size_t(y) * 64 + x]; });
    for (int y = 20; y < 30; ++y)  // a nearer square at 0.2 m: an occluder with a CoC of 10 px
        for (int x = 20; x < 30; ++x)
            image.setpixel(x, y, std::array<float, 5>{0.9f, 0.2f, 0.1f, 1.0f, 0.2f}.data(), 5);
    const focus::Lens lens = testLens(2, 3);
    OIIO::ImageBuf one, two, region, deep, fromDeep;
    ASSERT_TRUE(focus::frequencyMaps(one, image, lens, {}, {}, 1));
    ASSERT_TRUE(focus::frequencyMaps(two, image, lens, {}, {}, 2));
    ASSERT_TRUE(focus::frequencyMaps(region, image, lens, {}, OIIO::ROI(10, 30, 5, 50)));
    ASSERT_TRUE(focus::toDeepSamples(deep, image, lens, {}));
    ASSERT_TRUE(focus::frequencyMaps(fromDeep, deep, lens, {}));
    EXPECT_EQ(region.roi(), OIIO::ROI(10, 30, 5, 50, 0, 1, 0, 4));
    for (int y = 0; y < 64; ++y)
        for (int x = 0; x < 64; ++x)
            for (int c = 0; c < 4; ++c) {
                ASSERT_EQ(one.getchannel(x, y, 0, c), two.getchannel(x, y, 0, c));
                ASSERT_EQ(one.getchannel(x, y, 0, c), fromDeep.getchannel(x, y, 0, c));
                if (x >= 10 && x < 30 && y >= 5 && y < 50) {
                    ASSERT_EQ(one.getchannel(x, y, 0, c), region.getchannel(x, y, 0, c));
                }
            }
    // The in-focus plane's lens sees one point; beside the blurred square it sees the square's edge too.
    EXPECT_EQ(mapAt(one, "lensvariance", 50, 50), 0.0f);
    EXPECT_GT(mapAt(one, "lensvariance", 33, 25), 0.01);
}

/// 64² surfaces on one layer (CoC `coc_px`): grey, with a checker of 2-px squares and contrast 1 over the
/// 8×8 pixels from (36, 28).
detail::VisibleSurfaces patchOfChecker(double coc_px)
{
    constexpr int n = 64;
    detail::VisibleSurfaces s{{n, n, 3, std::vector<float>(size_t(n) * n * 3, 0.5f)},
                              std::vector<double>(size_t(n) * n, 1.0), std::vector<double>(size_t(n) * n, coc_px)};
    for (int y = 28; y < 36; ++y)
        for (int x = 36; x < 44; ++x)
            for (int c = 0; c < 3; ++c)
                s.colour.values[s.index(x, y) * 3 + size_t(c)] = ((x / 2 + y / 2) % 2) ? 1.0f : 0.0f;
    return s;
}

TEST(FrequencyMaps, APixelBusierThanItsWindowIsRaisedByItsOwnSpread)
{
    const detail::SpectrumWindow window(16);
    const detail::VisibleSurfaces s = patchOfChecker(6.0);
    const detail::LensSpread spread(s, OIIO::ROI(0, 64, 0, 64), 1);
    // The disc over the checker's middle sees it at both values (variance near ¼), the grey field none.
    EXPECT_GT(spread.at(40, 32), 0.1);
    EXPECT_EQ(spread.at(10, 10), 0.0);
    // The window centred left of the patch holds it at its edge: the patch's pixels are raised (at most 1.5×),
    // the grey ones are not, and nothing is lowered.
    const double mean = spread.windowMean(s, window, 32, 32, 6.0);
    EXPECT_GT(mean, 0.0);
    EXPECT_LT(mean, spread.at(40, 32));
    EXPECT_DOUBLE_EQ(spread.raise(40, 32, mean), detail::LensSpread::kMostRaise);
    EXPECT_DOUBLE_EQ(spread.raise(26, 32, mean), 1.0);
    EXPECT_DOUBLE_EQ(spread.raise(40, 32, 0.0), 1.0);
    // In focus (CoC 0) the disc is the pixel's centre: no spread, whatever the texture.
    const detail::VisibleSurfaces sharp = patchOfChecker(0.0);
    EXPECT_EQ(detail::LensSpread(sharp, OIIO::ROI(0, 64, 0, 64), 1).at(40, 32), 0.0);
    // Points on another layer are not the pixel's surface: a pixel whose disc holds the patch on another layer
    // sees none of it.
    detail::VisibleSurfaces layered = patchOfChecker(6.0);
    for (int y = 28; y < 36; ++y)
        for (int x = 36; x < 44; ++x)
            layered.coc_px[layered.index(x, y)] = 30.0;
    EXPECT_EQ(detail::LensSpread(layered, OIIO::ROI(0, 64, 0, 64), 1).at(34, 32), 0.0);
}

TEST(FrequencyMaps, AnOccludersStepCountsInEachPixelsOwnCone)
{
    // A plain square at 0.2 m (CoC 10 px) over a plain plane in focus at 3 m: only pixels whose cone of lens rays
    // (radius 5.5 px at the square) takes in part of the square see the step; a pixel 8 px beside it does not,
    // though its grid cell's pixels do.
    OIIO::ImageBuf image = texturedPlane(3.0, [](int, int) { return 0.2f; });
    for (int y = 20; y < 30; ++y)
        for (int x = 20; x < 30; ++x)
            image.setpixel(x, y, std::array<float, 5>{0.9f, 0.9f, 0.9f, 1.0f, 0.2f}.data(), 5);
    OIIO::ImageBuf maps;
    ASSERT_TRUE(focus::frequencyMaps(maps, image, testLens(2, 3), {})) << maps.geterror();
    EXPECT_GT(mapAt(maps, "lensvariance", 32, 25), 0.01);
    EXPECT_GT(mapAt(maps, "lensvariance", 34, 25), 0.0f);
    EXPECT_EQ(mapAt(maps, "lensvariance", 37, 25), 0.0f);
    EXPECT_EQ(mapAt(maps, "lenssamples", 37, 25), 1.0f);
}

TEST(FrequencyMaps, ASurfacesPixelsSeeWhatLiesPastItsEdgeWithinTheirCone)
{
    // Stripes of period 4 px on a wall in focus at 3 m, and a plain post at 0.2 m (CoC 10 px, a cone of radius
    // 5.5 px at the post) 8 px wide: the post's middle pixel, 4 px from either edge and 6 px from the nearest
    // grid pixel on the wall, sees the stripes past both edges, and needs the wall's image samples. A post 24 px
    // wide keeps its middle pixel's cone on itself, where the image is plain.
    auto post = [](int halfWidth) {
        OIIO::ImageBuf image =
            texturedPlane(3.0, [](int x, int) { return float(0.5 + 0.4 * std::sin(M_PI * x / 2)); });
        for (int y = 0; y < 64; ++y)
            for (int x = 32 - halfWidth; x < 32 + halfWidth; ++x)
                image.setpixel(x, y, std::array<float, 5>{0.3f, 0.3f, 0.3f, 1.0f, 0.2f}.data(), 5);
        return image;
    };
    OIIO::ImageBuf wall, thin, wide;
    ASSERT_TRUE(focus::frequencyMaps(wall, post(0), testLens(2, 3), {})) << wall.geterror();
    ASSERT_TRUE(focus::frequencyMaps(thin, post(4), testLens(2, 3), {})) << thin.geterror();
    ASSERT_TRUE(focus::frequencyMaps(wide, post(12), testLens(2, 3), {})) << wide.geterror();
    EXPECT_GT(mapAt(wall, "bandwidth", 32, 32), 0.25);
    EXPECT_GE(mapAt(thin, "bandwidth", 32, 32), 0.9 * mapAt(wall, "bandwidth", 32, 32));
    EXPECT_LT(mapAt(wide, "bandwidth", 32, 32), 0.5 * mapAt(wall, "bandwidth", 32, 32));
}

TEST(FrequencyMaps, TheWindowedPredictionPoolsTheGridUnderTheMeasurementsWindow)
{
    // Stripes in focus on the left half, a constant on the right: the measurement's 64 px window mixes them,
    // and so does the windowed prediction, where the per-pixel map does not.
    OIIO::ImageBuf image =
        texturedPlane(3.0, [](int x, int) { return x < 32 ? float(0.5 + 0.4 * std::sin(M_PI * x / 2)) : 0.5f; });
    OIIO::ImageBuf maps, windowed, measured;
    ASSERT_TRUE(focus::frequencyMaps(maps, image, testLens(2, 3), {}));
    ASSERT_TRUE(focus::predictWindowedBandwidth(windowed, image, testLens(2, 3), {}, 32));
    ASSERT_TRUE(focus::measureBandwidth(measured, image, image, 32));
    EXPECT_EQ(measured.roi(), OIIO::ROI(16, 49, 16, 49, 0, 1, 0, 1));
    EXPECT_EQ(mapAt(maps, "bandwidth", 44, 32), 0.0f);
    EXPECT_GT(measured.getchannel(44, 32, 0, 0), 0.2);
    EXPECT_GE(windowed.getchannel(44, 32, 0, 0), measured.getchannel(44, 32, 0, 0));
}

TEST(FrequencyMaps, RefusesWhatItCannotUse)
{
    const OIIO::ImageBuf flat = texturedPlane(3.0, [](int, int) { return 0.4f; });
    OIIO::ImageBuf maps;
    focus::FrequencyOptions options;
    options.window_px = 48;
    EXPECT_FALSE(focus::frequencyMaps(maps, flat, testLens(2, 1), options));
    EXPECT_NE(maps.geterror().find("power of two"), std::string::npos);
    options = {};
    options.grid_px = 0;
    EXPECT_FALSE(focus::frequencyMaps(maps, flat, testLens(2, 1), options));
    OIIO::ImageBuf noDepth = focus::test::makeImage(8, 8, {"R", "G", "B"});
    EXPECT_FALSE(focus::frequencyMaps(maps, noDepth, testLens(2, 1), {}));
}

TEST(FrequencyMaps, LogToneMapSpansThreeDecades)
{
    OIIO::ImageBuf values = focus::test::makeImage(4, 1, {"v"});
    const float v[4] = {0.0f, 1.0f, 31.6f, 1000.0f};
    for (int x = 0; x < 4; ++x)
        values.setpixel(x, 0, &v[x], 1);
    OIIO::ImageBuf grey;
    ASSERT_TRUE(focus::logToneMap(grey, values, 0, 1000.0));
    EXPECT_EQ(grey.getchannel(0, 0, 0, 0), 0.0f);
    EXPECT_NEAR(grey.getchannel(1, 0, 0, 0), std::log1p(1.0) / std::log1p(1000.0), 1e-6);
    EXPECT_NEAR(grey.getchannel(2, 0, 0, 0), 0.5, 0.01);
    EXPECT_EQ(grey.getchannel(3, 0, 0, 0), 1.0f);
}

}  // namespace
