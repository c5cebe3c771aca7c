#include "focus/coc_radius_set.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

namespace {

TEST(CocRadiusSet, MeetsTheIntervalsThatHoldARadius)
{
    focus::CocRadiusSet set(64.0);
    set.insert(3.25);
    EXPECT_TRUE(set.meets(3.0, 3.5));
    EXPECT_TRUE(set.meets(3.25, 3.25));
    EXPECT_FALSE(set.meets(3.3, 9.0));
    EXPECT_FALSE(set.meets(0.0, 3.2));
    EXPECT_FALSE(set.meets(3.5, 3.0));  // an empty interval
}

TEST(CocRadiusSet, ErrsTowardsYesWithinOneBin)
{
    focus::CocRadiusSet set(4.0);
    const double bin = focus::CocRadiusSet::kBinWidth_px;
    set.insert(1.0 + 0.25 * bin);
    EXPECT_TRUE(set.meets(1.0 + 0.5 * bin, 2.0));  // the same bin, above the radius
    EXPECT_FALSE(set.meets(1.0 + 1.5 * bin, 2.0));
}

TEST(CocRadiusSet, FindsRadiiAcrossWordBoundaries)
{
    focus::CocRadiusSet set(10.0);
    const double bin = focus::CocRadiusSet::kBinWidth_px;
    set.insert(63.5 * bin);   // the last bin of the first word
    set.insert(128.5 * bin);  // the first bin of the third
    EXPECT_TRUE(set.meets(0.0, 64.0 * bin - 1e-9));
    EXPECT_FALSE(set.meets(64.0 * bin, 128.0 * bin - 1e-9));
    EXPECT_TRUE(set.meets(64.0 * bin, 200.0 * bin));
}

TEST(CocRadiusSet, KeepsSizesAndClampsAtItsLargestRadius)
{
    focus::CocRadiusSet set(8.0);
    set.insert(-2.0);
    set.insert(100.0);
    set.insert(std::numeric_limits<double>::quiet_NaN());
    EXPECT_TRUE(set.meets(1.9, 2.1));
    EXPECT_FALSE(set.meets(-3.0, -1.0));
    EXPECT_TRUE(set.meets(7.99, std::numeric_limits<double>::infinity()));
    EXPECT_FALSE(set.meets(2.5, 7.9));
}

TEST(CocRadiusSet, MergeIsTheUnion)
{
    focus::CocRadiusSet a(8.0), b(8.0);
    EXPECT_TRUE(a.empty());
    a.insert(1.0);
    b.insert(6.0);
    a.merge(b);
    EXPECT_FALSE(a.empty());
    EXPECT_TRUE(a.meets(0.9, 1.1));
    EXPECT_TRUE(a.meets(5.9, 6.1));
    EXPECT_FALSE(a.meets(2.0, 5.0));
}

}  // namespace
