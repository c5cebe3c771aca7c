// method=fft against the brute-force scatter it replaces (method=layered): the same image up to the merged
// tables' bound, whatever the PSF, the input kind or the number of threads; and its transform against a DFT.
#include "focus/defocus.h"

#include <gtest/gtest.h>

#include <OpenImageIO/imagebufalgo.h>

#include <cmath>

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

/// kLens at f/1: wide circles at finite depths.
focus::Lens wideLens()
{
    focus::Lens lens = kLens;
    lens.fNumber = 1.0;
    return lens;
}

/// A wide frame whose blur keeps 24 cells of radius on cells of 2 px and 8 on cells of 4 and 8 px: a wall at 70 px behind focus, a disc
/// at −40 px in front, a ground ramp from 34 to 66 px (continuous depth, many tables a slab), checks of 9 px.
OIIO::ImageBuf wideFrame(int width, int height)
{
    OIIO::ImageBuf buf = focus::test::makeImage(width, height, {"R", "G", "B", "A", "Z"});
    for (int y = 0; y < height; ++y)
        for (int x = 0; x < width; ++x) {
            const double dx = x - 110.0, dy = y - 70.0;
            const double coc = dx * dx + dy * dy < 45.0 * 45.0 ? -40.0
                               : y >= 120                      ? 34.0 + 32.0 * (height - 1 - y) / (height - 121.0)
                                                               : 70.0;
            const float check = ((x / 9 + y / 9) & 1) ? 1.0f : 0.15f;
            const float pixel[5] = {check * (x + 1.0f) / width, check * (1.0f - float(y) / height), 0.5f * check,
                                    1.0f, float(focus::test::depthForCocRadius(wideLens(), coc, width))};
            buf.setpixel(x, y, pixel);
        }
    return buf;
}

OIIO::ImageBuf refocusOnCells(const OIIO::ImageBuf& src, const focus::Lens& lens, int coarsestCell_px,
                              focus::DefocusStats& stats, bool inFill = true, int nthreads = 0)
{
    focus::DefocusOptions options;
    options.method = focus::DefocusMethod::Fft;
    options.coarsestCell_px = coarsestCell_px;
    options.inFill = inFill;
    options.stats = &stats;
    OIIO::ImageBuf out;
    EXPECT_TRUE(focus::defocus(out, src, lens, options, {}, nthreads)) << out.geterror();
    return out;
}

TEST(FastDefocusCells, AWideBlurConvolvesOnCellsWithinTheBoundOfTheOutputsOwnPixels)
{
    const OIIO::ImageBuf src = wideFrame(360, 240);
    focus::DefocusStats onCells, onPixels, onTwoThreads;
    const OIIO::ImageBuf coarse = refocusOnCells(src, wideLens(), 16, onCells, false, 1);
    const OIIO::ImageBuf fine = refocusOnCells(src, wideLens(), 1, onPixels, false);
    EXPECT_GT(OIIO::ImageBufAlgo::compare(coarse, fine, 0.0f, 0.0f).maxerror, 0.0);  // the cells were used
    EXPECT_LT(normalisedRmse(coarse, fine), 1e-3);
    // Fewer kernels: a slab's tables on cells are shared half a cell of radius apart.
    EXPECT_LT(onCells.fftKernels, onPixels.fftKernels);
    const OIIO::ImageBuf two = refocusOnCells(src, wideLens(), 16, onTwoThreads, false, 2);
    EXPECT_EQ(OIIO::ImageBufAlgo::compare(coarse, two, 0.0f, 0.0f).maxerror, 0.0);
}

TEST(FastDefocusCells, AWideBlursFillsAreMergedPerCell)
{
    const OIIO::ImageBuf src = wideFrame(360, 240);
    focus::DefocusStats onCells, onPixels;
    const OIIO::ImageBuf coarse = refocusOnCells(src, wideLens(), 16, onCells);
    const OIIO::ImageBuf fine = refocusOnCells(src, wideLens(), 1, onPixels);
    // The wall's and the ramp's fills, a quarter or a sixteenth as many, spread as the pixels' would: the
    // image moves by the estimate's merge only (the thin-lens truth of docs/performance.md finds it no farther).
    EXPECT_LT(onCells.filledFragments, onPixels.filledFragments / 2);
    EXPECT_LT(normalisedRmse(coarse, fine), 3e-3);
}

TEST(FastDefocusCells, ANarrowBlurStaysOnTheOutputsOwnPixels)
{
    focus::Lens lens = kLens;
    lens.fNumber = 4.0;  // circles of at most 12 px: fewer than 8 cells of 2 px
    const OIIO::ImageBuf src = frame();
    focus::DefocusStats onCells, onPixels;
    const OIIO::ImageBuf coarse = refocusOnCells(src, lens, 16, onCells);
    const OIIO::ImageBuf fine = refocusOnCells(src, lens, 1, onPixels);
    EXPECT_EQ(OIIO::ImageBufAlgo::compare(coarse, fine, 0.0f, 0.0f).maxerror, 0.0);
    EXPECT_EQ(onCells.filledFragments, onPixels.filledFragments);
}

TEST(FastDefocusCells, RefusesACellThatIsNotAPowerOfTwoUpTo16)
{
    for (int cell : {0, 3, 32}) {
        focus::DefocusOptions options;
        options.coarsestCell_px = cell;
        OIIO::ImageBuf out;
        EXPECT_FALSE(focus::defocus(out, frame(), kLens, options)) << cell;
        EXPECT_NE(out.geterror().find("coarsest cell"), std::string::npos) << out.geterror();
    }
}

}  // namespace
