// Depth from a separate file (attachDepth) and the depth conventions renderers use (DepthDecoder, convertDepth).
#include "focus/read.h"

#include <gtest/gtest.h>

#include <cmath>

#include "focus/depth.h"
#include "test_support.h"

namespace {

using focus::test::makeImage;

TEST(ReadDepth, AttachesTheDepthAovAsZ)
{
    OIIO::ImageBuf beauty = makeImage(4, 3, {"R", "G", "B", "A"});
    OIIO::ImageBuf aov = makeImage(4, 3, {"depth"});
    const float d = 2.5f;
    aov.setpixel(1, 2, &d);
    OIIO::ImageBuf joined;
    ASSERT_TRUE(focus::attachDepth(joined, beauty, aov)) << joined.geterror();  // the only channel, whatever its name
    EXPECT_EQ(joined.spec().channelnames, (std::vector<std::string>{"R", "G", "B", "A", "Z"}));
    EXPECT_EQ(joined.spec().z_channel, 4);
    EXPECT_EQ(joined.getchannel(1, 2, 0, 4), 2.5f);
}

TEST(ReadDepth, NamedChannelReplacesAnExistingZ)
{
    OIIO::ImageBuf beauty = makeImage(2, 2, {"R", "Z", "A"});
    OIIO::ImageBuf aovs = makeImage(2, 2, {"N.x", "P.z", "zdepth"});
    const float v[3] = {9, 8, 7};
    aovs.setpixel(0, 0, v);
    OIIO::ImageBuf joined;
    ASSERT_TRUE(focus::attachDepth(joined, beauty, aovs, "zdepth")) << joined.geterror();
    EXPECT_EQ(joined.spec().channelnames, (std::vector<std::string>{"R", "Z", "A"}));
    EXPECT_EQ(joined.getchannel(0, 0, 0, 1), 7.0f);
    EXPECT_FALSE(focus::attachDepth(joined, beauty, aovs, "depth"));
    EXPECT_NE(joined.geterror().find("N.x, P.z, zdepth"), std::string::npos) << joined.geterror();
}

TEST(ReadDepth, WindowsMustAgree)
{
    OIIO::ImageBuf beauty = makeImage(4, 4, {"R", "G", "B", "A"});
    OIIO::ImageBuf small = makeImage(4, 3, {"Z"});
    OIIO::ImageBuf joined;
    EXPECT_FALSE(focus::attachDepth(joined, beauty, small));
    const std::string error = joined.geterror();
    EXPECT_NE(error.find("data window 4x3+0+0"), std::string::npos) << error;
    EXPECT_NE(error.find("data window 4x4+0+0"), std::string::npos) << error;
}

/// 36 mm film, 36 mm lens on a 100 px wide image: focal length 100 px.
focus::Lens wideLens()
{
    focus::Lens lens;
    lens.focalLength_mm = 36.0;
    lens.sensorWidth_mm = 36.0;
    return lens;
}

TEST(ReadDepth, DepthConventionsBecomePlanarDepthInLensUnits)
{
    OIIO::ImageSpec spec(100, 100, 1, OIIO::TypeFloat);
    const focus::Lens lens = wideLens();  // metres
    focus::DepthInterpretation radial;
    radial.mode = focus::DepthMode::Radial;
    // Pixel (99, 49): its centre is 49.5 px right of the principal point (50, 50), ≈ 0.495 of the focal length.
    const double u = 49.5 / 100.0, w = 0.5 / 100.0;
    EXPECT_NEAR(focus::DepthDecoder(radial, lens, spec).planar(3.0, 99, 49), 3.0 / std::sqrt(1 + u * u + w * w), 1e-12);
    focus::DepthInterpretation inverse;
    inverse.mode = focus::DepthMode::Inverse;
    inverse.units = focus::LengthUnit::Millimetre;
    EXPECT_NEAR(focus::DepthDecoder(inverse, lens, spec).planar(0.002, 0, 0), 0.5, 1e-12);  // 1/0.002 mm = 0.5 m
    EXPECT_TRUE(std::isinf(focus::DepthDecoder(inverse, lens, spec).planar(0.0, 0, 0)));
    focus::DepthInterpretation normalized;
    normalized.mode = focus::DepthMode::Normalized;
    normalized.near = 1.0, normalized.far = 11.0;
    EXPECT_NEAR(focus::DepthDecoder(normalized, lens, spec).planar(0.25, 0, 0), 3.5, 1e-12);
    focus::DepthInterpretation premultiplied;
    premultiplied.premultiplied = true;
    EXPECT_NEAR(focus::DepthDecoder(premultiplied, lens, spec).planar(1.0, 0, 0, 0.25), 4.0, 1e-12);
    EXPECT_TRUE(std::isnan(focus::DepthDecoder(premultiplied, lens, spec).planar(1.0, 0, 0, 0.0)));
    normalized.far = 0.5;
    EXPECT_NE(focus::validateDepthInterpretation(normalized).find("near < far"), std::string::npos);
    EXPECT_EQ(focus::parseDepthMode("radial"), focus::DepthMode::Radial);
    EXPECT_FALSE(focus::parseDepthMode("log"));
}

TEST(ReadDepth, ConvertDepthRewritesOnlyTheDepthChannel)
{
    OIIO::ImageBuf src = makeImage(2, 1, {"R", "A", "Z"});
    const float edge[3] = {0.3f, 0.5f, 1.0f};  // an anti-aliased edge pixel whose depth was filtered with alpha
    src.setpixel(0, 0, edge);
    focus::DepthInterpretation depth;
    depth.premultiplied = true;
    OIIO::ImageBuf dst;
    ASSERT_TRUE(focus::convertDepth(dst, src, 2, depth, wideLens())) << dst.geterror();
    EXPECT_EQ(dst.getchannel(0, 0, 0, 0), 0.3f);
    EXPECT_EQ(dst.getchannel(0, 0, 0, 2), 2.0f);
}

}  // namespace
