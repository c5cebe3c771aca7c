// The layered defocus's slabs and depth-to-circle conversion: SlabScale::slab is the rounded position its header
// defines, also a hair either side of every edge; DepthCoc gives the very doubles sampleCocRadius_px gives (the
// layered and the eq. 22 processors must agree on every circle), and its depth() undoes it.
#include "defocus/slabs.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <utility>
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

/// The slab of r as slabs.h defines it, round(u(r)) half away from zero, in the doubles of its logarithm.
int definedSlab(double r, double width_px, double kappa)
{
    const double a = std::abs(r), knee_px = width_px / kappa;
    const double u = a <= knee_px ? a / width_px : (1.0 + std::log(a / knee_px)) / kappa;
    return int(std::lround(std::copysign(u, r)));
}

TEST(SlabScale, SlabIsTheRoundedPositionAlsoBesideEveryEdge)
{
    for (const auto& [width_px, kappa] : {std::pair(1.0, 0.125), std::pair(0.5, 0.3), std::pair(2.0, 0.01)}) {
        const focus::detail::SlabScale slabs(width_px, kappa);
        std::vector<double> radii{0.0, -0.0, width_px / kappa, 1e6, 1e12};
        for (double r = 1e-3; r < 1e5; r *= 1.0021)
            radii.push_back(r);
        for (int k = 0; k < 120; ++k)
            for (double edge : {slabs.lowerRadius_px(k), slabs.upperRadius_px(k)})
                for (double r = std::nextafter(edge, 0.0), i = 0; i < 5; ++i, r = std::nextafter(r, 1e300))
                    radii.push_back(r);
        for (double r : radii)
            for (double signedR : {r, -r})
                ASSERT_EQ(slabs.slab(signedR), definedSlab(signedR, width_px, kappa))
                    << "r " << signedR << " width " << width_px << " kappa " << kappa;
        for (int k = -40; k <= 40; ++k) {  // each slab holds its own edges' interior
            const double mid = 0.5 * (slabs.lowerRadius_px(k) + slabs.upperRadius_px(k));
            EXPECT_EQ(slabs.slab(mid), k) << k;
        }
    }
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
