// The scattered-sample reconstruction of the adaptive refocus (Soler et al. 2009 §3.4.3): a pixel holding a
// sample keeps it, sparse samples of a smooth image come back without the Gaussian's own blur, and nothing
// overshoots what the samples saw.
#include "refocus/gaussian_splat.h"

#include <gtest/gtest.h>

#include <OpenImageIO/imagebufalgo.h>

#include <algorithm>
#include <cmath>
#include <functional>
#include <vector>

#include "refocus/importance_sampling.h"

namespace {

struct Scattered {
    std::vector<Imath::V2d> positions;
    std::vector<float> values;
};

/// f at the centres of the pixels of a w × h image that `density` (per square pixel) draws, one channel.
Scattered sampled(int w, int h, double density, const std::function<double(double, double)>& f)
{
    const OIIO::ROI roi(0, w, 0, h);
    const focus::detail::ImageSamples drawn =
        focus::detail::drawImageSamples([&](int, int) { return density; }, roi, 0);
    Scattered s;
    for (const Imath::V2i& p : drawn.pixels) {
        s.positions.emplace_back(p.x + 0.5, p.y + 0.5);
        s.values.push_back(float(f(p.x + 0.5, p.y + 0.5)));
    }
    return s;
}

OIIO::ImageBuf rebuilt(const Scattered& s, int w, int h, int neighbours = 8)
{
    OIIO::ImageBuf out(OIIO::ImageSpec(w, h, 1, OIIO::TypeFloat));
    focus::detail::gaussianReconstruct(out, s.positions, s.values, neighbours, OIIO::ROI(0, w, 0, h), 0);
    return out;
}

TEST(GaussianSplat, APixelHoldingASampleKeepsItsValue)
{
    // Every pixel sampled, values a thousandfold apart next to each other (a highlight beside its background).
    auto f = [](double x, double y) { return (int(x) + int(y)) % 7 == 0 ? 1000.0 : 0.5 + 0.01 * x; };
    const Scattered s = sampled(32, 32, 1.0, f);
    ASSERT_EQ(s.positions.size(), 32u * 32u);
    const OIIO::ImageBuf out = rebuilt(s, 32, 32);
    // To 10⁻⁷ of each neighbour's value inside; on the border, where the spacing is read from a disc the image's
    // edge cuts, to 10⁻⁴ (a Gaussian over a half disc read as half the density once leaked 5 % there).
    for (int y = 0; y < 32; ++y)
        for (int x = 0; x < 32; ++x) {
            const bool border = x == 0 || y == 0 || x == 31 || y == 31;
            EXPECT_NEAR(out.getchannel(x, y, 0, 0), f(x + 0.5, y + 0.5), (border ? 1e-4 : 1e-6) * 1000.0)
                << x << "," << y;
        }
}

TEST(GaussianSplat, ASmoothImageSampledAQuarterAsDenselyComesBackWithoutTheGaussiansBlur)
{
    // A quadratic bowl sampled at a quarter per pixel (spacing 2 px): its Laplacian is 0.08 a px², so a Gaussian
    // mean at σ = 0.7 spacings (1.4 px) would be off by σ²/2·∇² ≈ 0.078; the quadratic fit is exact.
    auto f = [](double x, double y) { return 1.0 + ((x - 32) * (x - 32) + (y - 30) * (y - 30)) / 50.0; };
    const Scattered s = sampled(64, 64, 0.25, f);
    ASSERT_LT(s.positions.size(), 64u * 64u / 3);
    const OIIO::ImageBuf out = rebuilt(s, 64, 64);
    double worst = 0.0;
    for (int y = 8; y < 56; ++y)
        for (int x = 8; x < 56; ++x)
            worst = std::max(worst, std::abs(out.getchannel(x, y, 0, 0) - f(x + 0.5, y + 0.5)));
    EXPECT_LT(worst, 1e-3);
}

TEST(GaussianSplat, ASparseFitStaysWithinWhatItsSamplesSawBesideAnEdge)
{
    // A step from 0 to 1 sampled at a quarter per pixel: a quadratic through it rings, the clamp keeps every
    // pixel in [0, 1], and pixels far from the step keep its sides' values.
    auto f = [](double x, double) { return x < 31.0 ? 0.0 : 1.0; };
    const Scattered s = sampled(64, 32, 0.25, f);
    const OIIO::ImageBuf out = rebuilt(s, 64, 32);
    for (int y = 0; y < 32; ++y)
        for (int x = 0; x < 64; ++x) {
            const float v = out.getchannel(x, y, 0, 0);
            EXPECT_GE(v, 0.0f) << x << "," << y;
            EXPECT_LE(v, 1.0f) << x << "," << y;
            if (x < 24 || x > 38) {
                EXPECT_NEAR(v, f(x + 0.5, y + 0.5), 1e-6) << x << "," << y;
            }
        }
}

TEST(GaussianSplat, TheResultDoesNotDependOnTheThreadCount)
{
    auto f = [](double x, double y) { return std::sin(x / 5.0) * std::cos(y / 7.0); };
    const Scattered s = sampled(48, 40, 0.3, f);
    OIIO::ImageBuf one(OIIO::ImageSpec(48, 40, 1, OIIO::TypeFloat)), two(one.spec());
    focus::detail::gaussianReconstruct(one, s.positions, s.values, 8, OIIO::ROI(0, 48, 0, 40), 1);
    focus::detail::gaussianReconstruct(two, s.positions, s.values, 8, OIIO::ROI(0, 48, 0, 40), 2);
    EXPECT_EQ(OIIO::ImageBufAlgo::compare(one, two, 0.0f, 0.0f).maxerror, 0.0);
}

}  // namespace
