// method=fft against the brute-force scatter it replaces (method=layered): the same image up to the merged
// tables' bound, whatever the PSF, the input kind or the number of threads; and its transform against a DFT.
#include "focus/defocus.h"

#include <gtest/gtest.h>

#include <OpenImageIO/imagebufalgo.h>

#include <cmath>
#include <complex>

#include "math/fft_float.h"
#include "defocus_helpers.h"
#include "test_support.h"

namespace {

constexpr int kWidth = 160, kHeight = 96;
const focus::Lens kLens = focus::test::smallFilmLens();

float depthOf(double cocRadius_px) { return float(focus::test::depthForCocRadius(kLens, cocRadius_px, kWidth)); }

/// Signed CoC radius (px) of the generated frame at (x, y): a wall far behind focus, a disc in front, a band in
/// focus, and a ground ramp whose circles grow continuously (so that tables get merged).
double cocAt(int x, int y)
{
    const double dx = x - 50.0, dy = y - 36.0;
    if (dx * dx + dy * dy < 22.0 * 22.0)
        return -16.0;
    if (x >= 100 && x < 112)
        return 0.0;
    return y >= 64 ? 2.0 + 18.0 * (y - 64) / 31.0 : 24.0;
}

/// The frame: R, G, B, A, Z, opaque, checks of 6 px in colours that differ per channel: edges everywhere.
OIIO::ImageBuf frame()
{
    OIIO::ImageBuf buf = focus::test::makeImage(kWidth, kHeight, {"R", "G", "B", "A", "Z"});
    for (int y = 0; y < kHeight; ++y)
        for (int x = 0; x < kWidth; ++x) {
            const float check = ((x / 6 + y / 6) & 1) ? 1.0f : 0.2f;
            const float pixel[5] = {check * (x + 1.0f) / kWidth, check * (1.0f - float(y) / kHeight), 0.5f * check,
                                    1.0f, depthOf(cocAt(x, y))};
            buf.setpixel(x, y, pixel);
        }
    return buf;
}

OIIO::ImageBuf refocus(const OIIO::ImageBuf& src, focus::DefocusMethod method, focus::PsfKind psf,
                       const focus::Lens& lens = kLens, int nthreads = 0)
{
    focus::DefocusOptions options;
    options.method = method;
    options.psf.kind = psf;
    OIIO::ImageBuf out;
    EXPECT_TRUE(focus::defocus(out, src, lens, options, {}, nthreads)) << out.geterror();
    return out;
}

/// RMSE of the colour channels over their mean in `reference` (linear light).
double normalisedRmse(const OIIO::ImageBuf& image, const OIIO::ImageBuf& reference)
{
    const OIIO::ROI rgb(reference.xbegin(), reference.xend(), reference.ybegin(), reference.yend(), 0, 1, 0, 3);
    const auto stats = OIIO::ImageBufAlgo::computePixelStats(reference, rgb);
    const double mean = (stats.avg[0] + stats.avg[1] + stats.avg[2]) / 3.0;
    return OIIO::ImageBufAlgo::compare(image, reference, 0.0f, 0.0f, rgb).rms_error / mean;
}

class FastDefocus : public testing::TestWithParam<focus::PsfKind> {};

TEST_P(FastDefocus, MatchesTheBruteForceScatterAtLargeCircles)
{
    const OIIO::ImageBuf src = frame();
    const OIIO::ImageBuf fast = refocus(src, focus::DefocusMethod::Fft, GetParam());
    const OIIO::ImageBuf slow = refocus(src, focus::DefocusMethod::Layered, GetParam());
    EXPECT_LT(normalisedRmse(fast, slow), 1e-3);
}

INSTANTIATE_TEST_SUITE_P(Psfs, FastDefocus,
                         testing::Values(focus::PsfKind::Disc, focus::PsfKind::Blades, focus::PsfKind::Lommel),
                         [](const auto& info) { return std::string(focus::psfKindName(info.param)); });

TEST(FastDefocusExact, UnmergedTablesGiveTheScatterUpToRounding)
{
    const OIIO::ImageBuf src = frame();
    focus::DefocusOptions options;
    options.method = focus::DefocusMethod::Fft;
    options.fftMergedLevels = 0;
    focus::DefocusStats stats;
    options.stats = &stats;
    OIIO::ImageBuf fast;
    ASSERT_TRUE(focus::defocus(fast, src, kLens, options)) << fast.geterror();
    EXPECT_GT(stats.fftKernels, 0);
    const OIIO::ImageBuf slow = refocus(src, focus::DefocusMethod::Layered, focus::PsfKind::Disc);
    EXPECT_LT(OIIO::ImageBufAlgo::compare(fast, slow, 0.0f, 0.0f).maxerror, 1e-4);
}

TEST(FastDefocusExact, DeepInputMatchesTheScatter)
{
    // Three samples a pixel: a veil in front, a half-transparent layer in focus's far side, an opaque wall.
    const OIIO::ImageBuf src = focus::test::makeDeep(kWidth, kHeight, [](int x, int y) {
        const float check = ((x / 5 + y / 7) & 1) ? 0.9f : 0.1f;
        return std::vector<focus::test::DeepValues>{
            {0.3f * check, 0.1f, 0.2f, 0.3f, depthOf(-12.0), depthOf(-12.0)},
            {0.4f, 0.5f * check, 0.1f, 0.5f, depthOf(8.0), depthOf(8.0)},
            {check, 0.6f, 1.0f - check, 1.0f, depthOf(20.0), depthOf(20.0)}};
    });
    const OIIO::ImageBuf fast = refocus(src, focus::DefocusMethod::Fft, focus::PsfKind::Disc);
    const OIIO::ImageBuf slow = refocus(src, focus::DefocusMethod::Layered, focus::PsfKind::Disc);
    EXPECT_LT(normalisedRmse(fast, slow), 1e-3);
}

TEST(FastDefocusExact, ThreadsChangeNoPixel)
{
    const OIIO::ImageBuf src = frame();
    const OIIO::ImageBuf one = refocus(src, focus::DefocusMethod::Fft, focus::PsfKind::Blades, kLens, 1);
    const OIIO::ImageBuf two = refocus(src, focus::DefocusMethod::Fft, focus::PsfKind::Blades, kLens, 2);
    EXPECT_EQ(OIIO::ImageBufAlgo::compare(one, two, 0.0f, 0.0f).maxerror, 0.0);
}

TEST(FastDefocusExact, ReportsTheSlabsAndFragmentsItSpreadAndFreed)
{
    // The fft composite frees each slab's fragments once spread; what it reports must still be what it spread.
    const OIIO::ImageBuf src = frame();
    focus::DefocusStats stats[2];
    const focus::DefocusMethod methods[2] = {focus::DefocusMethod::Layered, focus::DefocusMethod::Fft};
    for (int m = 0; m < 2; ++m) {
        focus::DefocusOptions options;
        options.method = methods[m];
        options.stats = &stats[m];
        OIIO::ImageBuf out;
        ASSERT_TRUE(focus::defocus(out, src, kLens, options)) << out.geterror();
    }
    EXPECT_GT(stats[0].slabs, 3);
    EXPECT_EQ(stats[1].slabs, stats[0].slabs);
    EXPECT_EQ(stats[1].fragments, stats[0].fragments);
    EXPECT_GT(stats[1].filledFragments, 0);
    EXPECT_EQ(stats[1].filledFragments, stats[0].filledFragments);
    EXPECT_GT(stats[1].fftKernels, 0);
}

TEST(FastDefocusExact, TinyApertureGivesBackTheInput)
{
    const OIIO::ImageBuf src = frame();
    focus::Lens lens = kLens;
    lens.fNumber = 1e4;
    const OIIO::ImageBuf out = refocus(src, focus::DefocusMethod::Fft, focus::PsfKind::Disc, lens);
    EXPECT_LT(OIIO::ImageBufAlgo::compare(out, src, 0.0f, 0.0f).maxerror, 2e-6);
}

TEST(FftFloat, MatchesTheDefinitionAtMixedRadixSizes)
{
    for (int n : {1, 2, 3, 5, 12, 60, 64, 90}) {
        std::vector<focus::detail::Cf> data(static_cast<size_t>(n)), scratch(static_cast<size_t>(n));
        for (int j = 0; j < n; ++j)
            data[size_t(j)] = {float(std::sin(1.3 * j)), float(std::cos(0.7 * j * j))};
        const std::vector<focus::detail::Cf> input = data;
        focus::detail::FftPlan(n).forward(data.data(), scratch.data());
        for (int k = 0; k < n; ++k) {
            std::complex<double> sum;
            for (int j = 0; j < n; ++j)
                sum += std::complex<double>(input[size_t(j)].re, input[size_t(j)].im)
                       * std::polar(1.0, -2.0 * M_PI * j * k / n);
            EXPECT_NEAR(data[size_t(k)].re, sum.real(), 1e-4 * n) << "n " << n << " k " << k;
            EXPECT_NEAR(data[size_t(k)].im, sum.imag(), 1e-4 * n) << "n " << n << " k " << k;
        }
    }
    EXPECT_EQ(focus::detail::fftSize(97), 100);
    EXPECT_EQ(focus::detail::fftSize(257), 270);
}

TEST(FftFloat, TwoDimensionalTransformsMatchTheDefinition)
{
    // Sizes that leave rows and columns over after the batches of four, and one that does not.
    for (int n : {15, 18, 20}) {
        const focus::detail::FftPlan plan(n);
        std::vector<focus::detail::Cf> data(size_t(n) * n), scratch(8 * size_t(n));
        for (size_t j = 0; j < data.size(); ++j)
            data[j] = {float(std::sin(0.9 * double(j))), float(std::cos(0.013 * double(j * j)))};
        const std::vector<focus::detail::Cf> input = data;
        plan.forward2d(data.data(), scratch.data());
        for (int ky = 0; ky < n; ++ky)
            for (int kx = 0; kx < n; ++kx) {
                std::complex<double> sum;
                for (int y = 0; y < n; ++y)
                    for (int x = 0; x < n; ++x) {
                        const focus::detail::Cf v = input[size_t(y) * n + size_t(x)];
                        sum += std::complex<double>(v.re, v.im) * std::polar(1.0, -2.0 * M_PI * (x * kx + y * ky) / n);
                    }
                const focus::detail::Cf got = data[size_t(ky) * n + size_t(kx)];
                EXPECT_NEAR(got.re, sum.real(), 1e-5 * n * n) << "n " << n << " k " << kx << "," << ky;
                EXPECT_NEAR(got.im, sum.imag(), 1e-5 * n * n) << "n " << n << " k " << kx << "," << ky;
            }
    }
}

TEST(FftFloat, PrunedTransformsEqualTheFullOne)
{
    using focus::detail::Cf;
    const int n = 30;
    const focus::detail::FftPlan plan(n);
    std::vector<Cf> full(size_t(n) * n), scratch(8 * size_t(n));
    std::vector<uint8_t> rowNonzero(size_t(n), 0);
    for (int y = 7; y < 19; ++y) {
        rowNonzero[size_t(y)] = 1;
        for (int x = 0; x < n; ++x)
            full[size_t(y) * n + size_t(x)] = {float(std::sin(0.3 * x + y)), float(std::cos(0.11 * x * y))};
    }
    std::vector<Cf> masked = full, rows = full;
    plan.forward2d(full.data(), scratch.data());
    plan.forward2d(masked.data(), scratch.data(), rowNonzero.data());
    plan.forward2dRows(rows.data(), scratch.data(), 4, 21);
    for (int y = 0; y < n; ++y)
        for (int x = 0; x < n; ++x) {
            const Cf f = full[size_t(y) * n + size_t(x)], m = masked[size_t(y) * n + size_t(x)];
            EXPECT_EQ(f.re, m.re);  // the same arithmetic on the nonzero rows, zeros elsewhere
            EXPECT_EQ(f.im, m.im);
            if (y < 4 || y >= 21)
                continue;
            const Cf r = rows[size_t(y) * n + size_t(x)];
            EXPECT_NEAR(f.re, r.re, 1e-4 * n) << x << "," << y;
            EXPECT_NEAR(f.im, r.im, 1e-4 * n) << x << "," << y;
        }
}

}  // namespace
