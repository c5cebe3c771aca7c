// Opaque in, opaque out (src/defocus/opacity.cpp): which output pixels every reaching sample makes opaque, and the
// refocus keeping a transparent region's partial coverage while it closes the opaque one's.
#include "defocus/opacity.h"

#include <gtest/gtest.h>

#include <OpenImageIO/imagebufalgo.h>

#include "focus/defocus.h"
#include "test_support.h"
#include "util/roi_index.h"

namespace {

/// 40×20 RGBA+Z at 2 m: opaque where x < 20, alpha `rightAlpha` (colour premultiplied) where x ≥ 20.
OIIO::ImageBuf halfOpaque(float rightAlpha)
{
    OIIO::ImageBuf image = focus::test::makeImage(40, 20, {"R", "G", "B", "A", "Z"});
    for (int y = 0; y < 20; ++y)
        for (int x = 0; x < 40; ++x) {
            const float a = x < 20 ? 1.0f : rightAlpha;
            const float pixel[5] = {0.5f * a, 0.4f * a, 0.3f * a, a, 2.0f};
            image.setpixel(x, y, pixel, 5);
        }
    return image;
}

TEST(Opacity, AnOutputPixelIsOpaqueWhenEverySampleWithinReachIs)
{
    const OIIO::ImageBuf image = halfOpaque(0.5f);
    const OIIO::ROI region = image.roi();
    const std::vector<uint8_t> opaque = focus::detail::opaqueSupport(image, 1, region, 3, {}, 0);
    for (int y = 0; y < 20; ++y)
        for (int x = 0; x < 40; ++x)
            EXPECT_EQ(opaque[focus::detail::pixelIndex(region, x, y)], x + 3 < 20 ? 1 : 0) << x << "," << y;
    // Supersampled: output pixel x covers input pixels 2x and 2x + 1.
    const OIIO::ROI half(0, 20, 0, 10);
    const std::vector<uint8_t> coarse = focus::detail::opaqueSupport(image, 2, half, 1, {}, 0);
    for (int x = 0; x < 20; ++x)
        EXPECT_EQ(coarse[focus::detail::pixelIndex(half, x, 4)], 2 * x + 1 + 1 < 20 ? 1 : 0) << x;
    // Without an alpha channel a flat pixel is opaque where it holds light (a black one holds no sample).
    OIIO::ImageBuf rgbz = focus::test::makeImage(8, 8, {"R", "G", "B", "Z"});
    OIIO::ImageBufAlgo::fill(rgbz, {0.5f, 0.5f, 0.5f, 3.0f});
    const std::vector<uint8_t> all = focus::detail::opaqueSupport(rgbz, 1, rgbz.roi(), 2, {}, 0);
    EXPECT_EQ(std::count(all.begin(), all.end(), uint8_t(1)), 64);
    const float black[4] = {0.0f, 0.0f, 0.0f, 3.0f};
    rgbz.setpixel(0, 0, black, 4);
    const std::vector<uint8_t> corner = focus::detail::opaqueSupport(rgbz, 1, rgbz.roi(), 2, {}, 0);
    EXPECT_EQ(std::count(corner.begin(), corner.end(), uint8_t(1)), 64 - 9);
}

TEST(Opacity, TheRefocusKeepsATransparentRegionsCoverage)
{
    focus::Lens lens;
    lens.focalLength_mm = 50, lens.fNumber = 1, lens.focusDistance_mm = 300, lens.sensorWidth_mm = 36;  // CoC 9 px
    for (focus::DefocusMethod method : {focus::DefocusMethod::Fft, focus::DefocusMethod::Layered}) {
        focus::DefocusOptions opt;
        opt.method = method;
        OIIO::ImageBuf out;
        ASSERT_TRUE(focus::defocus(out, halfOpaque(0.25f), lens, opt)) << out.geterror();
        const int a = out.spec().alpha_channel;
        EXPECT_FLOAT_EQ(out.getchannel(2, 10, 0, a), 1.0f);                 // opaque, far from the edge
        EXPECT_NEAR(out.getchannel(37, 10, 0, a), 0.25f, 1e-4f);           // the transparent half keeps its alpha
        const float edge = out.getchannel(20, 10, 0, a);                    // the blur mixes the two
        EXPECT_GT(edge, 0.3f);
        EXPECT_LT(edge, 0.95f);
    }
}

}  // namespace
