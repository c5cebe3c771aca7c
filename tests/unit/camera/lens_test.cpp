#include "focus/lens.h"

#include <gtest/gtest.h>

#include <cmath>

namespace {

focus::Lens potmesilLens(double fNumber, double focus_mm)
{
    focus::Lens lens;
    lens.focalLength_mm = 55.0;
    lens.fNumber = fNumber;
    lens.focusDistance_mm = focus_mm;
    lens.sensorWidth_mm = 30.0;  // the paper's 30 × 30 mm image area
    return lens;
}

struct Table1Row {
    const char* figure;
    double fNumber, focus_mm, far_mm, near_mm, depth_mm;
};

// Potmesil & Chakravarty 1982, Table 1 (55 mm lens), as printed.
const Table1Row kTable1[] = {
    {"12a", 5.6, 2000, 2511, 1662, 849}, {"12b", 5.6, 980, 1089, 891, 198}, {"12c", 5.6, 550, 583, 521, 62},
    {"12d", 5.6, 290, 299, 282, 17},     {"13a", 11, 2000, 3333, 1429, 1904}, {"13b", 11, 980, 1219, 819, 400},
    {"13c", 11, 550, 618, 495, 123},     {"13d", 11, 290, 308, 274, 34},    {"14a", 22, 2000, 10000, 1111, 8889},
    {"14b", 22, 980, 1612, 704, 908},    {"14c", 22, 550, 705, 451, 254},   {"14d", 22, 290, 328, 260, 68},
};

TEST(Lens, Table1DepthOfFieldLimitsWithinOneMillimetre)
{
    for (const Table1Row& row : kTable1) {
        const focus::DepthOfField dof = focus::depthOfField(potmesilLens(row.fNumber, row.focus_mm));
        EXPECT_NEAR(dof.far_mm, row.far_mm, 1.0) << "Fig. " << row.figure;
        EXPECT_NEAR(dof.near_mm, row.near_mm, 1.0) << "Fig. " << row.figure;
        // The printed depth is the difference of the rounded limits, so allow their two roundings.
        EXPECT_NEAR(dof.depth_mm, row.depth_mm, 1.5) << "Fig. " << row.figure;
    }
}

TEST(Lens, Table1FootnoteLensDiameters)
{
    EXPECT_NEAR(potmesilLens(5.6, 2000).apertureDiameter_mm(), 9.82, 0.005);
    EXPECT_NEAR(potmesilLens(11, 2000).apertureDiameter_mm(), 5.00, 0.005);
    EXPECT_NEAR(potmesilLens(22, 2000).apertureDiameter_mm(), 2.50, 0.005);
}

TEST(Lens, HyperfocalFocusGivesInfiniteFarLimitAndHalfHNear)
{
    focus::Lens lens = potmesilLens(5.6, 0);
    lens.focusDistance_mm = focus::hyperfocalDistance_mm(lens);
    const focus::DepthOfField dof = focus::depthOfField(lens);
    EXPECT_TRUE(std::isinf(dof.far_mm));
    EXPECT_NEAR(dof.near_mm, lens.focusDistance_mm / 2.0, 1e-9);  // §2.2 observation (1): D⁻ → (F/n)·500
}

TEST(Lens, FilmPlaneCriterionMatchesTextbookFormulas)
{
    focus::Lens lens = potmesilLens(8, 3000);
    lens.acceptableCoc_mm = 0.03;
    const double H = 55.0 * 55.0 / (8 * 0.03) + 55.0;
    EXPECT_NEAR(focus::hyperfocalDistance_mm(lens), H, 1e-9);
    const focus::DepthOfField dof = focus::depthOfField(lens);
    // At its near and far limits the circle of confusion (film at V_P) equals the criterion.
    lens.cocModel = focus::CocModel::Potmesil;
    EXPECT_NEAR(focus::circleOfConfusion_mm(lens, dof.near_mm), 0.03, 1e-3);
    EXPECT_NEAR(focus::circleOfConfusion_mm(lens, dof.far_mm), 0.03, 1e-3);
}

TEST(Lens, ThinLensEquation)
{
    const focus::Lens lens = potmesilLens(5.6, 2000);
    const double V = focus::imageDistance_mm(lens, 550.0);
    EXPECT_NEAR(1.0 / 550.0 + 1.0 / V, 1.0 / 55.0, 1e-15);  // eq. 2
    EXPECT_DOUBLE_EQ(focus::imageDistance_mm(lens, INFINITY), 55.0);
}

TEST(Lens, PotmesilModelIsEquationNineLiterally)
{
    focus::Lens lens = potmesilLens(2.8, 550);
    lens.cocModel = focus::CocModel::Potmesil;
    for (double D : {290.0, 549.0, 980.0, 5000.0}) {
        const double VD = 55.0 * D / (D - 55.0), VP = 55.0 * 550.0 / (550.0 - 55.0);
        EXPECT_NEAR(focus::circleOfConfusion_mm(lens, D), std::abs(VD - VP) * 55.0 / (2.8 * VD), 1e-12);  // eq. 9
    }
    // Points at infinity approach (V_P/n·F)·F − F/n … i.e. (F/n)(V_P/F − 1) (§2.3).
    const double VP = 55.0 * 550.0 / 495.0;
    EXPECT_NEAR(focus::circleOfConfusion_mm(lens, INFINITY), (55.0 / 2.8) * (VP / 55.0 - 1.0), 1e-12);
}

TEST(Lens, FieldOfViewModelKeepsThePinholeScale)
{
    focus::Lens lens = potmesilLens(2.8, 550);
    const double fixed = focus::circleOfConfusion_px(lens, 980.0, 1920);
    // C_px = (F/n) · f_px · |1/z − 1/z_f| with f_px = F · width / sensor.
    const double f_px = 55.0 * 1920 / 30.0;
    EXPECT_NEAR(fixed, (55.0 / 2.8) * f_px * std::abs(1 / 980.0 - 1 / 550.0), 1e-9);
    lens.cocModel = focus::CocModel::Potmesil;
    EXPECT_NEAR(focus::circleOfConfusion_px(lens, 980.0, 1920), fixed * 550.0 / (550.0 - 55.0), 1e-9);
}

TEST(Lens, SignTellsFrontFromBack)
{
    const focus::Lens lens = potmesilLens(2.8, 2000);
    EXPECT_LT(focus::signedCircleOfConfusion_mm(lens, 1000.0), 0.0);
    EXPECT_GT(focus::signedCircleOfConfusion_mm(lens, 4000.0), 0.0);
    EXPECT_EQ(focus::signedCircleOfConfusion_mm(lens, 2000.0), 0.0);
}

TEST(Lens, ValidationNamesTheBadValue)
{
    focus::Lens lens = potmesilLens(0.0, 2000);
    EXPECT_NE(focus::validateLens(lens).find("f-number"), std::string::npos);
    lens = potmesilLens(2.8, 40);  // focused inside the focal length
    EXPECT_NE(focus::validateLens(lens).find("focus distance"), std::string::npos);
    EXPECT_EQ(focus::validateLens(potmesilLens(2.8, 2000)), "");
}

TEST(Lens, SceneUnits)
{
    focus::Lens lens;
    lens.sceneUnits = focus::LengthUnit::Foot;
    EXPECT_DOUBLE_EQ(focus::sceneToMillimetres(lens, 2.0), 609.6);
    EXPECT_EQ(focus::parseLengthUnit("cm"), focus::LengthUnit::Centimetre);
    EXPECT_FALSE(focus::parseLengthUnit("furlong").has_value());
}

}  // namespace

// Blender's sensor fit: the film back spans the width, the height, or (auto, Blender's default) the larger side.
TEST(Lens, SensorFitSaysWhichSideTheFilmBackSpans)
{
    focus::Lens lens;
    lens.sensorWidth_mm = 36.0;
    EXPECT_DOUBLE_EQ(focus::lensForImage(lens, 1080, 1920).sensorWidth_mm, 36.0);
    lens.sensorFit = focus::SensorFit::Auto;
    EXPECT_DOUBLE_EQ(focus::lensForImage(lens, 1920, 1080).sensorWidth_mm, 36.0);     // landscape: the width
    EXPECT_DOUBLE_EQ(focus::lensForImage(lens, 1080, 1920).sensorWidth_mm, 20.25);    // portrait: the height
    EXPECT_EQ(focus::lensForImage(lens, 1080, 1920).sensorFit, focus::SensorFit::Horizontal);
    lens.sensorFit = focus::SensorFit::Vertical;
    EXPECT_DOUBLE_EQ(focus::lensForImage(lens, 1920, 1080).sensorWidth_mm, 64.0);
    for (const char* name : {"horizontal", "vertical", "auto"})
        EXPECT_STREQ(focus::sensorFitName(*focus::parseSensorFit(name)), name);
    EXPECT_FALSE(focus::parseSensorFit("fill"));
}
