#include "focus/non_finite.h"

#include <gtest/gtest.h>

#include <OpenImageIO/deepdata.h>
#include <OpenImageIO/imagebufalgo.h>

#include <cmath>
#include <limits>

#include "test_support.h"

namespace {

constexpr float kNaN = std::numeric_limits<float>::quiet_NaN();
constexpr float kInf = std::numeric_limits<float>::infinity();

/// 4×1 pixels of R, A, id, Z: R = 1, 2, 3, 4; A = 1; id = 7; Z = 5.
OIIO::ImageBuf rampImage()
{
    OIIO::ImageBuf buf = focus::test::makeImage(4, 1, {"R", "A", "id", "Z"});
    for (int x = 0; x < 4; ++x) {
        const float pixel[] = {float(x + 1), 1.0f, 7.0f, 5.0f};
        buf.setpixel(x, 0, pixel);
    }
    return buf;
}

void setChannel(OIIO::ImageBuf& buf, int x, int c, float v)
{
    float pixel[4];
    buf.getpixel(x, 0, pixel);
    pixel[c] = v;
    buf.setpixel(x, 0, pixel);
}

TEST(NonFinite, PoliciesParse)
{
    EXPECT_EQ(focus::parseNonFinitePolicy("drop"), focus::NonFinitePolicy::Drop);
    EXPECT_EQ(focus::parseNonFinitePolicy("clamp"), focus::NonFinitePolicy::Clamp);
    EXPECT_FALSE(focus::parseNonFinitePolicy("black"));
}

TEST(NonFinite, FiniteImagesAreLeftAlone)
{
    OIIO::ImageBuf src = rampImage(), dst;
    EXPECT_EQ(focus::fixNonFinite(dst, src, 3, focus::NonFinitePolicy::Drop), 0);
    EXPECT_FALSE(dst.initialized());
}

TEST(NonFinite, DataChannelsAreNotColour)
{
    OIIO::ImageBuf src = rampImage(), dst;
    setChannel(src, 0, 2, kNaN);  // an id
    setChannel(src, 1, 3, kInf);  // depth: defocus() counts that itself
    EXPECT_EQ(focus::fixNonFinite(dst, src, 3, focus::NonFinitePolicy::Drop), 0);
}

TEST(NonFinite, DropMakesTheDepthUnusable)
{
    OIIO::ImageBuf src = rampImage(), dst;
    setChannel(src, 1, 0, kNaN);
    setChannel(src, 2, 1, -kInf);
    EXPECT_EQ(focus::fixNonFinite(dst, src, 3, focus::NonFinitePolicy::Drop), 2);
    EXPECT_EQ(dst.getchannel(0, 0, 0, 3), 5.0f);
    EXPECT_TRUE(std::isnan(dst.getchannel(1, 0, 0, 3)));
    EXPECT_TRUE(std::isnan(dst.getchannel(2, 0, 0, 3)));
    EXPECT_TRUE(std::isnan(src.getchannel(1, 0, 0, 0)));  // src is untouched
}

TEST(NonFinite, ClampFindsTheRangeAcrossTheSurveysChunks)
{
    // 512×512: surveyed in several chunks on two threads; the extremes lie at the two ends of the frame.
    OIIO::ImageBuf src = focus::test::makeImage(512, 512, {"R", "A", "id", "Z"}), dst;
    const float pixel[] = {1.0f, 1.0f, 7.0f, 5.0f};
    OIIO::ImageBufAlgo::fill(src, pixel);
    const auto setR = [&](int x, int y, float r) {
        const float p[] = {r, 1.0f, 7.0f, 5.0f};
        src.setpixel(x, y, p);
    };
    setR(0, 0, -3.0f), setR(511, 511, 9.0f), setR(5, 0, kInf), setR(506, 511, -kInf);
    for (int nthreads : {1, 2}) {
        EXPECT_EQ(focus::fixNonFinite(dst, src, 3, focus::NonFinitePolicy::Clamp, nthreads), 2);
        EXPECT_EQ(dst.getchannel(5, 0, 0, 0), 9.0f) << nthreads << " threads";
        EXPECT_EQ(dst.getchannel(506, 511, 0, 0), -3.0f) << nthreads << " threads";
    }
}

TEST(NonFinite, ClampUsesTheChannelsFiniteRange)
{
    OIIO::ImageBuf src = rampImage(), dst;
    setChannel(src, 0, 0, kInf);
    setChannel(src, 1, 0, -kInf);
    setChannel(src, 2, 0, kNaN);
    EXPECT_EQ(focus::fixNonFinite(dst, src, 3, focus::NonFinitePolicy::Clamp), 3);
    EXPECT_EQ(dst.getchannel(0, 0, 0, 0), 4.0f);  // the largest finite R
    EXPECT_EQ(dst.getchannel(1, 0, 0, 0), 4.0f);  // and the smallest: only pixel 3 is finite
    EXPECT_EQ(dst.getchannel(2, 0, 0, 0), 0.0f);
    EXPECT_EQ(dst.getchannel(2, 0, 0, 3), 5.0f);  // depth kept
}

TEST(NonFinite, HalfImagesAreFixedInFloat)
{
    OIIO::ImageBuf src = rampImage(), half, dst;
    setChannel(src, 3, 0, kInf);
    half.copy(src, OIIO::TypeHalf);
    EXPECT_EQ(focus::fixNonFinite(dst, half, 3, focus::NonFinitePolicy::Clamp), 1);
    EXPECT_EQ(dst.spec().format, OIIO::TypeFloat);
    EXPECT_EQ(dst.getchannel(3, 0, 0, 0), 3.0f);
}

TEST(NonFinite, DeepSamplesAreDroppedOneByOne)
{
    OIIO::ImageSpec spec(2, 1, 3, OIIO::TypeFloat);
    spec.channelnames = {"R", "A", "Z"};
    spec.deep = true;
    OIIO::ImageBuf src(spec), dst;
    OIIO::DeepData& deep = *src.deepdata();
    for (int p = 0; p < 2; ++p) {
        deep.set_samples(p, 2);
        for (int s = 0; s < 2; ++s) {
            deep.set_deep_value(p, 0, s, 0.5f);
            deep.set_deep_value(p, 1, s, 0.5f);
            deep.set_deep_value(p, 2, s, 1.0f + s);
        }
    }
    deep.set_deep_value(1, 0, 1, kNaN);
    EXPECT_EQ(focus::fixNonFinite(dst, src, -1, focus::NonFinitePolicy::Drop), 1);
    ASSERT_TRUE(dst.deep());
    EXPECT_EQ(dst.deepdata()->deep_value(1, 2, 0), 1.0f);
    EXPECT_TRUE(std::isnan(dst.deepdata()->deep_value(1, 2, 1)));
    EXPECT_EQ(dst.deepdata()->deep_value(0, 2, 1), 2.0f);
}

}  // namespace
