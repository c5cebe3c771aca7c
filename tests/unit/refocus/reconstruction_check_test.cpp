// The check that keeps shared image samples honest: where the reconstruction from sparse samples would miss the
// proxy image, the pixels are listed; where the proxy is smooth, none are.
#include "refocus/reconstruction_check.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <functional>

namespace {

OIIO::ImageBuf proxyOf(int w, int h, const std::function<float(int, int)>& f)
{
    OIIO::ImageBuf proxy(OIIO::ImageSpec(w, h, 3, OIIO::TypeFloat));
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) {
            const float v[3] = {f(x, y), 0.5f * f(x, y), 0.25f};
            proxy.setpixel(x, y, v, 3);
        }
    return proxy;
}

focus::detail::ImageSamples quarterDensity(const OIIO::ROI& roi)
{
    return focus::detail::drawImageSamples([](int, int) { return 0.25; }, roi, 0);
}

TEST(ReconstructionCheck, ASharpEdgeBetweenFlatPatchesIsMissedAlongTheEdgeOnly)
{
    // A checker of 16 px squares, in focus: its power lies mostly below a tenth of a cycle per pixel, so ρ = 4ξ²
    // lets it be sampled a quarter as densely; rebuilt so, its edges are soft.
    const OIIO::ROI roi(0, 64, 0, 64);
    const OIIO::ImageBuf proxy = proxyOf(64, 64, [](int x, int y) { return float(((x / 16) + (y / 16)) % 2); });
    const std::vector<Imath::V2i> missed = focus::detail::missedByReconstruction(
        proxy, quarterDensity(roi), 8, [](int, int) { return 1e-4; }, roi, 0);
    EXPECT_GT(missed.size(), 64u);
    for (const Imath::V2i& p : missed) {
        const int toEdgeX = std::min(p.x % 16, 15 - p.x % 16), toEdgeY = std::min(p.y % 16, 15 - p.y % 16);
        EXPECT_LE(std::min(toEdgeX, toEdgeY), 3) << p.x << "," << p.y;
    }
}

TEST(ReconstructionCheck, ASmoothProxyNeedsNoSampleOfItsOwnButWhereItMustExtrapolate)
{
    // A ramp is fitted exactly wherever samples surround the pixel; past the last samples, at the far corner,
    // the fit's clamp to the range its samples saw stops it short of the ramp.
    const OIIO::ROI roi(0, 64, 0, 48);
    const OIIO::ImageBuf proxy = proxyOf(64, 48, [](int x, int y) { return 0.2f + 0.01f * x + 0.005f * y; });
    const std::vector<Imath::V2i> missed = focus::detail::missedByReconstruction(
        proxy, quarterDensity(roi), 8, [](int, int) { return 1e-10; }, roi, 0);
    EXPECT_LE(missed.size(), 4u);
    for (const Imath::V2i& p : missed)
        EXPECT_GE(std::min(p.x - 61, p.y - 45), 0) << p.x << "," << p.y;
}

TEST(ReconstructionCheck, AToleranceAsLargeAsTheMissLetsItPass)
{
    const OIIO::ROI roi(0, 64, 0, 64);
    const OIIO::ImageBuf proxy = proxyOf(64, 64, [](int x, int y) { return float(((x / 16) + (y / 16)) % 2); });
    EXPECT_TRUE(focus::detail::missedByReconstruction(proxy, quarterDensity(roi), 8,
                                                      [](int, int) { return 1.0; }, roi, 0)
                    .empty());
}

}  // namespace
