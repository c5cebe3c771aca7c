// The layered defocus's samples a band of rows at a time: the same samples, split edges and counts as the whole
// frame converted at once, also where an edge lies on the boundary of two bands.
#include "samples/sample_bands.h"

#include <gtest/gtest.h>

#include <OpenImageIO/deepdata.h>

#include <cmath>
#include <map>
#include <mutex>
#include <utility>
#include <vector>

#include "defocus_helpers.h"
#include "samples/edge_split.h"
#include "focus/defocus.h"
#include "test_support.h"

namespace {

constexpr int kWidth = 40, kHeight = 100;
const focus::Lens kLens = focus::test::smallFilmLens();

/// A far background (blue, 6 px circles) with two sharp red rectangles in front, their border pixels the half
/// and half mix an anti-aliased render gives: the bottom edge of one on rows 31 | 32, the top of the other on
/// rows 63 | 64 — each side of a band boundary. A pixel of unusable depth and an empty one beside them.
OIIO::ImageBuf edgesOnBandBoundaries()
{
    OIIO::ImageBuf buf = focus::test::makeImage(kWidth, kHeight, {"R", "G", "B", "A", "Z"});
    const float far = float(focus::test::depthForCocRadius(kLens, 6.0, kWidth));
    const float near = float(focus::test::depthForCocRadius(kLens, 0.0, kWidth));
    const auto inside = [](int x, int y, int y0, int y1) { return x >= 10 && x <= 25 && y >= y0 && y <= y1; };
    for (int y = 0; y < kHeight; ++y)
        for (int x = 0; x < kWidth; ++x) {
            const bool front = inside(x, y, 12, 32) || inside(x, y, 63, 70);
            const bool border = front && !(inside(x, y, 13, 31) || inside(x, y, 64, 69)) && x > 10 && x < 25;
            float pixel[5] = {0.0f, 0.0f, 1.0f, 1.0f, far};
            if (front)
                pixel[0] = border ? 0.5f : 1.0f, pixel[2] = border ? 0.5f : 0.0f, pixel[4] = near;
            buf.setpixel(x, y, pixel);
        }
    const float unusable[5] = {0.3f, 0.3f, 0.3f, 1.0f, NAN}, empty[5] = {0.0f, 0.0f, 0.0f, 0.0f, 0.0f};
    buf.setpixel(5, 31, unusable);
    buf.setpixel(6, 64, empty);
    buf.set_origin(3, -7);
    return buf;
}

using PixelSamples = std::map<std::pair<int, int>, std::vector<float>>;

void collect(const OIIO::ImageBuf& samples, int ybegin, int yend, PixelSamples& out)
{
    const OIIO::DeepData& deep = *samples.deepdata();
    for (int y = ybegin; y < yend; ++y)
        for (int x = samples.xbegin(); x < samples.xend(); ++x) {
            const int64_t p = samples.pixelindex(x, y, 0);
            std::vector<float>& values = out[{x, y}];
            for (int s = 0; s < deep.samples(p); ++s)
                for (int c = 0; c < deep.channels(); ++c)
                    values.push_back(deep.deep_value(p, c, s));
        }
}

}  // namespace

TEST(SampleBands, GiveTheWholeFramesSamplesAndSplitsAcrossBandBoundaries)
{
    const OIIO::ImageBuf src = edgesOnBandBoundaries();
    const focus::DefocusOptions defaults;
    const focus::detail::DepthCoc coc(kLens, kWidth, 1);
    const focus::detail::SlabScale slabs(defaults.slabWidth_px, defaults.slabRelativeWidth);

    OIIO::ImageBuf whole;
    focus::SampleStats wholeStats;
    ASSERT_TRUE(focus::toDeepSamples(whole, src, kLens, {}, &wholeStats)) << whole.geterror();
    const long long wholeSplit = focus::detail::splitMixedEdges(whole, coc, slabs, whole.spec().alpha_channel, 0);
    PixelSamples expected;
    collect(whole, whole.ybegin(), whole.yend(), expected);

    focus::detail::SampleBands bands(src, kLens, {}, &coc, &slabs);
    std::string error;
    ASSERT_TRUE(bands.prepare(error)) << error;
    EXPECT_EQ(bands.spec().channelnames, whole.spec().channelnames);
    EXPECT_EQ(bands.spec().alpha_channel, whole.spec().alpha_channel);
    PixelSamples banded;
    std::vector<std::pair<int, int>> rows;
    focus::detail::BandStats stats;
    ASSERT_TRUE(bands.forEach(
        [&](const OIIO::ImageBuf& samples, int y0, int y1) {
            static std::mutex lock;
            std::lock_guard<std::mutex> guard(lock);
            collect(samples, y0, y1, banded);
            rows.emplace_back(y0, y1);
        },
        2, error, &stats))
        << error;

    EXPECT_GE(rows.size(), 3u);  // the edges lie on boundaries only if the frame is more than one band
    EXPECT_EQ(banded, expected);
    EXPECT_EQ(stats.samples.samples, wholeStats.samples);
    EXPECT_EQ(stats.samples.skipped, wholeStats.skipped);
    EXPECT_EQ(wholeStats.skipped, 1);
    EXPECT_EQ(stats.splitEdges, wholeSplit);
    int splitOnBoundaries = 0;  // the test means something only if the boundary rows' edges split
    for (int y : {31 - 7, 32 - 7, 63 - 7, 64 - 7})
        for (int x = 3; x < 3 + kWidth; ++x)
            splitOnBoundaries += expected[{x, y}].size() == 2 * size_t(whole.nchannels());
    EXPECT_GT(splitOnBoundaries, 20);
}

TEST(SampleBands, NameTheFileLessErrorOfAnUnusableInput)
{
    const OIIO::ImageBuf noDepth = focus::test::makeImage(8, 8, {"R", "G", "B", "A"});
    focus::detail::SampleBands bands(noDepth, kLens, {});
    std::string error;
    EXPECT_FALSE(bands.prepare(error));
    EXPECT_NE(error.find("depth"), std::string::npos) << error;
}
