// Tests of src/cli/psf_plot.cpp: the Fig. 7 plot of I(u, v)/I0.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <vector>

#include "focus/lommel.h"
#include "focus/cli/psf_plot.h"

namespace focus {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr int kWidth = 800, kHeight = 500;

/// Rows of `column` holding a curve: saturated pixels, where the background, grid and axes are grey.
std::vector<int> curveRows(const OIIO::ImageBuf& plot, int column)
{
    std::vector<int> rows;
    for (int y = 0; y < plot.spec().height; ++y) {
        float rgb[3];
        plot.getpixel(column, y, rgb, 3);
        if (*std::max_element(rgb, rgb + 3) - *std::min_element(rgb, rgb + 3) > 0.2f)
            rows.push_back(y);
    }
    return rows;
}

bool hasColour(const OIIO::ImageBuf& plot, const std::vector<float>& colour)
{
    for (int y = 0; y < plot.spec().height; ++y)
        for (int x = 0; x < plot.spec().width; ++x) {
            float rgb[3];
            plot.getpixel(x, y, rgb, 3);
            if (std::abs(rgb[0] - colour[0]) + std::abs(rgb[1] - colour[1]) + std::abs(rgb[2] - colour[2]) < 1e-3f)
                return true;
        }
    return false;
}

TEST(PsfPlot, InFocusCurveStartsAtThePeakAndFallsToTheFirstDarkRing)
{
    OIIO::ImageBuf plot;
    ASSERT_TRUE(plotLommelProfiles(plot, {0.0}, 6.0 * kPi, kWidth, kHeight)) << plot.geterror();
    ASSERT_EQ(plot.spec().width, kWidth);
    ASSERT_EQ(plot.spec().height, kHeight);
    const LommelPlotLayout layout = lommelPlotLayout(kWidth, kHeight, 6.0 * kPi);
    const std::vector<int> atZero = curveRows(plot, layout.column(0.0));
    ASSERT_FALSE(atZero.empty());
    EXPECT_NEAR(atZero.front(), layout.row(1.0), 1);  // I(0, 0) = I0: the top of the plot
    const std::vector<int> atDarkRing = curveRows(plot, layout.column(3.8317059702075125));
    ASSERT_FALSE(atDarkRing.empty());
    EXPECT_NEAR(atDarkRing.back(), layout.row(0.0), 1);
}

TEST(PsfPlot, CurveForFourPiStartsAtZero)
{
    OIIO::ImageBuf plot;
    ASSERT_TRUE(plotLommelProfiles(plot, {4.0 * kPi}, 6.0 * kPi, kWidth, kHeight));
    const LommelPlotLayout layout = lommelPlotLayout(kWidth, kHeight, 6.0 * kPi);
    const std::vector<int> atZero = curveRows(plot, layout.column(0.0));
    ASSERT_FALSE(atZero.empty());
    EXPECT_NEAR(atZero.front(), layout.row(0.0), 1);  // eq. 20: dark at u/4 = π
    EXPECT_NEAR(atZero.back(), layout.row(0.0), 1);
    // Along v the curve follows I(4π, v): check it wherever it changes slowly between columns.
    for (double v : {2.0, 5.0, 9.0, 14.0}) {
        const std::vector<int> rows = curveRows(plot, layout.column(v));
        ASSERT_FALSE(rows.empty()) << v;
        const int expected = layout.row(lommel::intensity(4.0 * kPi, v));
        EXPECT_LE(rows.front(), expected + 1) << v;
        EXPECT_GE(rows.back(), expected - 1) << v;
    }
}

TEST(PsfPlot, EachCurveHasItsOwnColour)
{
    OIIO::ImageBuf plot;
    const std::vector<double> u = {0.0, kPi, 2.0 * kPi};
    ASSERT_TRUE(plotLommelProfiles(plot, u, 6.0 * kPi, kWidth, kHeight));
    for (size_t i = 0; i < u.size(); ++i) {
        EXPECT_TRUE(hasColour(plot, lommelPlotColour(i))) << i;
        for (size_t j = 0; j < i; ++j)
            EXPECT_NE(lommelPlotColour(i), lommelPlotColour(j));
    }
}

TEST(PsfPlot, RejectsUnplottableRequests)
{
    OIIO::ImageBuf plot;
    EXPECT_FALSE(plotLommelProfiles(plot, {0.0}, 0.0, kWidth, kHeight));
    EXPECT_NE(plot.geterror().find("vmax"), std::string::npos);
    EXPECT_FALSE(plotLommelProfiles(plot, {}, 6.0 * kPi, kWidth, kHeight));
    EXPECT_FALSE(plot.geterror().empty());
    EXPECT_FALSE(plotLommelProfiles(plot, {0.0}, 6.0 * kPi, 40, 30));
    EXPECT_FALSE(plot.geterror().empty());
}

}  // namespace
}  // namespace focus
