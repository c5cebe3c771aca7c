// The layered defocus's depth-to-circle conversion: DepthCoc gives the very doubles sampleCocRadius_px gives
// (the layered and the eq. 22 processors must agree on every circle), and its depth() undoes it.
#include "detail/slabs.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <vector>

#include "focus/defocus.h"

namespace {

std::vector<focus::Lens> lenses()
{
    std::vector<focus::Lens> all;
    for (focus::CocModel model : {focus::CocModel::FixedFieldOfView, focus::CocModel::Potmesil})
        for (focus::LengthUnit unit : {focus::LengthUnit::Metre, focus::LengthUnit::Inch, focus::LengthUnit::Millimetre}) {
            focus::Lens lens;
            lens.focalLength_mm = 35.0, lens.fNumber = 1.7, lens.focusDistance_mm = 1234.5;
            lens.sensorWidth_mm = 24.89, lens.cocModel = model, lens.sceneUnits = unit;
            all.push_back(lens);
        }
    return all;
}

TEST(DepthCoc, RadiusIsSampleCocRadiusToTheBit)
{
    for (const focus::Lens& lens : lenses())
        for (int supersample : {1, 3}) {
            const int width = 1917 * supersample;
            const focus::detail::DepthCoc coc(lens, width, supersample);
            const double unit_mm = focus::millimetresPer(lens.sceneUnits);
            for (double depth_mm = 40.0; depth_mm < 1e7; depth_mm *= 1.0137) {
                const double depth = depth_mm / unit_mm;
                const double expected = focus::sampleCocRadius_px(lens, depth, width, supersample);
                ASSERT_EQ(coc.radius_px(depth), expected) << "depth " << depth << " supersample " << supersample;
                EXPECT_NEAR(coc.depth(expected), depth, 1e-9 * depth);
            }
            for (double bad : {0.0, -1.0, std::numeric_limits<double>::quiet_NaN(),
                               -std::numeric_limits<double>::infinity()})
                EXPECT_TRUE(std::isnan(coc.radius_px(bad))) << bad;
            const double infinity = std::numeric_limits<double>::infinity();
            EXPECT_DOUBLE_EQ(coc.radius_px(infinity), coc.radius_px(1e300));  // r∞, where sampleCocRadius_px says NaN
            EXPECT_EQ(coc.depth(coc.radius_px(infinity)), infinity);
        }
}

}  // namespace
