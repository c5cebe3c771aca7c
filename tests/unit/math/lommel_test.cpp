// Tests of src/math/lommel.cpp, src/math/bessel.cpp and src/math/lommel_march.cpp: the defocused diffraction
// pattern (eqs. 14–20).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <complex>
#include <functional>
#include <iostream>
#include <vector>

#include "math/bessel.h"
#include "math/lommel_march.h"
#include "focus/lommel.h"

namespace focus {
namespace {

constexpr double kPi = 3.14159265358979323846;

double sincSquaredQuarter(double u)  // eq. 20
{
    return u == 0.0 ? 1.0 : std::pow(std::sin(u / 4.0) / (u / 4.0), 2);
}

double airy(double v)  // eq. 13 normalised: (2 J1(v)/v)²
{
    return v == 0.0 ? 1.0 : std::pow(2.0 * std::cyl_bessel_j(1.0, v) / v, 2);
}

/// An independent reference for the Fresnel integral: adaptive Simpson on 2 ∫₀¹ J0(vρ) e^{−iuρ²/2} ρ dρ.
std::complex<double> adaptiveSimpson(const std::function<std::complex<double>(double)>& f, double a, double b,
                                     std::complex<double> fa, std::complex<double> fm, std::complex<double> fb,
                                     std::complex<double> whole, double tolerance, int depth)
{
    const double m = 0.5 * (a + b);
    const std::complex<double> flm = f(0.5 * (a + m)), frm = f(0.5 * (m + b));
    const std::complex<double> left = (m - a) / 6.0 * (fa + 4.0 * flm + fm);
    const std::complex<double> right = (b - m) / 6.0 * (fm + 4.0 * frm + fb);
    const std::complex<double> delta = left + right - whole;
    if (depth <= 0 || std::abs(delta) <= 15.0 * tolerance)
        return left + right + delta / 15.0;
    return adaptiveSimpson(f, a, m, fa, flm, fm, left, 0.5 * tolerance, depth - 1)
           + adaptiveSimpson(f, m, b, fm, frm, fb, right, 0.5 * tolerance, depth - 1);
}

double intensityBySimpson(double u, double v)
{
    const auto f = [&](double rho) { return std::cyl_bessel_j(0.0, v * rho) * std::polar(rho, -0.5 * u * rho * rho); };
    const std::complex<double> fa = f(0.0), fm = f(0.5), fb = f(1.0);
    const std::complex<double> integral =
        adaptiveSimpson(f, 0.0, 1.0, fa, fm, fb, (fa + 4.0 * fm + fb) / 6.0, 1e-14, 40);
    return std::norm(2.0 * integral);
}

TEST(LommelBessel, MatchesStdCylBesselJForEveryOrder)
{
    // libstdc++'s cyl_bessel_j switches to the large-argument expansion at x ≥ 1000, which is wrong for orders
    // near x, so it is a reference only below that.
    for (double x : {1e-8, 0.01, 0.5, 1.0, 3.7, 10.0, 37.0, 100.0, 500.0, 999.0}) {
        std::vector<double> j;
        detail::besselJAllOrders(x, j);
        ASSERT_GT(j.size(), size_t(x));
        double worst = 0.0;
        for (size_t n = 0; n < j.size(); ++n)
            worst = std::max(worst, std::abs(j[n] - std::cyl_bessel_j(double(n), x)));
        EXPECT_LT(worst, 1e-12) << "x = " << x;
        EXPECT_LT(std::abs(std::cyl_bessel_j(double(j.size()), x)), 1e-16) << "x = " << x;  // nothing left out
    }
}

TEST(LommelBessel, SatisfiesNeumannSumsAtLargeArguments)
{
    // A&S 9.1.42–9.1.43 and 9.1.76, none of which the recurrence's own normalisation (9.1.46) uses.
    for (double x : {1000.5, 2448.0, 5000.0}) {
        std::vector<double> j;
        detail::besselJAllOrders(x, j);
        double cosSum = j[0], sinSum = 0.0, squares = j[0] * j[0];
        for (size_t n = 1; n < j.size(); ++n) {
            const double sign = (n / 2) % 2 == 0 ? 1.0 : -1.0;
            (n % 2 == 0 ? cosSum : sinSum) += 2.0 * sign * j[n];
            squares += 2.0 * j[n] * j[n];
        }
        EXPECT_NEAR(cosSum, std::cos(x), 1e-12) << "x = " << x;
        EXPECT_NEAR(sinSum, std::sin(x), 1e-12) << "x = " << x;
        EXPECT_NEAR(squares, 1.0, 1e-12) << "x = " << x;
        EXPECT_NEAR(j[0], std::cyl_bessel_j(0.0, x), 1e-12) << "x = " << x;  // low orders: asymptotics are fine
        EXPECT_NEAR(j[1], std::cyl_bessel_j(1.0, x), 1e-12) << "x = " << x;
    }
}

TEST(LommelBessel, J1AgreesWithTheRecurrenceOnBothSidesOfTheHankelSwitch)
{
    // besselJ1 takes Hankel's expansion from x = 25. The backward recurrence rounds to ~1e-15 · √(x/100) over
    // its long descent, so near the switch the comparison is tight and far from it the recurrence sets it.
    double nearSwitch = 0.0, far = 0.0;
    for (double x = 0.0; x <= 3000.0; x += x < 100.0 ? 0.0731 : 1.37) {
        std::vector<double> j;
        detail::besselJAllOrders(x, j);
        double& worst = x < 100.0 ? nearSwitch : far;
        worst = std::max(worst, std::abs(detail::besselJ1(x) - j[1]));
    }
    std::cout << "[ measured ] max |besselJ1 - recurrence|: " << nearSwitch << " for x < 100, " << far
              << " for x in [100, 3000]\n";
    EXPECT_LT(nearSwitch, 1e-15);
    EXPECT_LT(far, 5e-15);
}

/// Largest (u/2)² |I_march − I_series| over every 7th node of a march out to the Lommel PSF's support u + 8π,
/// in panels of at most maxPanel_v.
double marchError(double u, double maxPanel_v)
{
    const double end_v = u + 8.0 * kPi;
    const int panels = int(std::ceil(end_v / maxPanel_v));
    const double width_v = end_v / panels;
    detail::LommelMarch march(u, width_v);
    const detail::GaussLegendre& rule = detail::LommelMarch::rule();
    std::vector<double> intensity(size_t(rule.points()));
    double worst = 0.0;
    for (int p = 0; p < panels; ++p) {
        march.nextPanel(intensity.data());
        for (int i = (p * rule.points()) % 7; i < rule.points(); i += 7) {
            const double v = (p + 0.5 * (1.0 + rule.node[size_t(i)])) * width_v;
            worst = std::max(worst, 0.25 * u * u * std::abs(intensity[size_t(i)] - lommel::intensity(u, v)));
        }
    }
    return worst;
}

TEST(LommelMarch, MatchesTheSeriesOutToThePsfSupport)
{
    // From where the PSF starts to march (u = 25) to u = 7344 (R = 24 px at f/1.4, 480 px wide), in the widest
    // panels and in narrow ones (many panels carry the phases further).
    double worst = 0.0;
    for (double u : {detail::LommelMarch::kMarchFromU, 80.0, 600.0, 2448.0, 7344.0})
        worst = std::max(worst, marchError(u, detail::LommelMarch::kMaxPanel_v));
    for (double u : {80.0, 600.0})
        worst = std::max(worst, marchError(u, 0.1));
    std::cout << "[ measured ] max (u/2)^2 |I_march - I_series| for u in [25, 7344]: " << worst << "\n";
    EXPECT_LT(worst, 1e-11);
}

TEST(LommelIntensity, OnAxisIsEquationTwenty)
{
    double worst = 0.0;
    for (double u = 0.0; u <= 200.0; u += 0.05) {
        worst = std::max(worst, std::abs(lommel::intensity(u, 0.0) - sincSquaredQuarter(u)));
        worst = std::max(worst, std::abs(lommel::intensityByQuadrature(u, 0.0) - sincSquaredQuarter(u)));
        // I is even in v, so just off the axis it differs from eq. 20 by O(v²).
        worst = std::max(worst, std::abs(lommel::intensity(u, 1e-6) - sincSquaredQuarter(u)));
    }
    std::cout << "[ measured ] max |I(u,0) - eq.20| over u in [0,200]: " << worst << "\n";
    EXPECT_LT(worst, 1e-9);
    EXPECT_LT(lommel::intensity(4.0 * kPi, 0.0), 1e-18);  // the first dark centre, u/4 = π
    EXPECT_LT(lommel::intensity(8.0 * kPi, 0.0), 1e-18);
}

TEST(LommelIntensity, InFocusIsTheAiryPattern)
{
    EXPECT_EQ(lommel::intensity(0.0, 0.0), 1.0);
    for (double v = 0.0; v <= 60.0; v += 0.01)
        ASSERT_NEAR(lommel::intensity(0.0, v), airy(v), 1e-12) << "v = " << v;
    EXPECT_LT(lommel::intensity(0.0, 3.8317059702075125), 1e-20);  // the first dark ring
}

TEST(LommelIntensity, AgreesWithQuadratureAcrossFigureSeven)
{
    double worst = 0.0, worstU = 0.0, worstV = 0.0;
    const int steps = 150;
    for (int a = 0; a <= steps; ++a)
        for (int b = 0; b <= steps; ++b) {
            const double u = 6.0 * kPi * a / steps, v = 6.0 * kPi * b / steps;
            const double d = std::abs(lommel::intensity(u, v) - lommel::intensityByQuadrature(u, v));
            if (d > worst) {
                worst = d;
                worstU = u;
                worstV = v;
            }
        }
    std::cout << "[ measured ] max |I - quadrature| over u, v in [0, 6pi]: " << worst << " at u=" << worstU
              << " v=" << worstV << "\n";
    EXPECT_LT(worst, 1e-9);  // the issue asks for 1e-6 of I(0, 0) = 1
    // Close to focus, where the V-series divides by u².
    for (double u : {1e-8, 1e-5, 1e-3, 0.1})
        for (double v : {0.0, 0.3 * u, 0.99 * u, u, 2.0 * u})
            EXPECT_NEAR(lommel::intensity(u, v), lommel::intensityByQuadrature(u, v), 1e-12) << u << ", " << v;
}

TEST(LommelIntensity, AgreesWithQuadratureFarFromFocus)
{
    // Where a defocused CoC of tens of pixels puts u: the pattern is ~(2/u)² there, so compare on that scale,
    // across the disc, at the geometric edge v = u where both series converge slowest, and beyond it.
    double worst = 0.0;
    for (double u : {50.0, 500.0, 2448.0})
        for (double f : {0.0, 0.1, 0.5, 0.9, 0.99, 1.0, 1.01, 1.1})
            for (double dv : {0.0, 0.37, 2.9}) {
                const double v = f * u + dv;
                const double scale = u * u / 4.0;
                worst =
                    std::max(worst, scale * std::abs(lommel::intensity(u, v) - lommel::intensityByQuadrature(u, v)));
            }
    std::cout << "[ measured ] max (u/2)^2 |I - quadrature| for u in {50, 500, 2448}: " << worst << "\n";
    EXPECT_LT(worst, 1e-9);
}

TEST(LommelQuadrature, MatchesAdaptiveSimpson)
{
    for (double u : {0.0, 1.0, kPi, 4.0 * kPi, 6.0 * kPi})
        for (double v : {0.0, 2.0, 3.8317, 7.5, 6.0 * kPi})
            EXPECT_NEAR(lommel::intensityByQuadrature(u, v), intensityBySimpson(u, v), 1e-10) << u << ", " << v;
}

TEST(LommelSeries, UAndVSatisfyBornAndWolfRelationsWhereBothConverge)
{
    // B&W §8.8: U1 = sin φ − V1 and U2 = V0 − cos φ with φ = ½(u + v²/u). Each series converges for every
    // (u, v), but past ratio 1 its terms grow to ~ratio^v before J_n(v) cuts them off, so both are accurate
    // only while ratio^max(u, v) stays small: here below e^10, where rounding costs ~1e-16 · e^10.
    double worst = 0.0;
    for (double u = 0.5; u <= 40.0; u += 0.5)
        for (double logRatio = -0.7; logRatio <= 0.7; logRatio += 0.035) {
            const double v = u * std::exp(logRatio), phi = 0.5 * (u + v * v / u);
            if (std::abs(logRatio) * std::max(u, v) > 10.0)
                continue;
            worst = std::max(worst, std::abs(lommel::lommelU(1, u, v) - (std::sin(phi) - lommel::lommelV(1, u, v))));
            worst = std::max(worst, std::abs(lommel::lommelU(2, u, v) - (lommel::lommelV(0, u, v) - std::cos(phi))));
            worst = std::max(worst, std::abs(lommel::intensityFromU(u, v) - lommel::intensityFromV(u, v)));
        }
    std::cout << "[ measured ] max U/V series disagreement for u in [0.5,40], |ln(v/u)| max(u,v) <= 10: " << worst
              << "\n";
    EXPECT_LT(worst, 1e-10);
}

TEST(LommelSeries, GeometricEdgeValues)
{
    // On the shadow edge v = u (B&W §8.8): U1(u, u) = ½ sin u, U2(u, u) = ½ (J0(u) − cos u).
    for (double u : {0.3, 1.0, 5.0, 30.0, 300.0}) {
        EXPECT_NEAR(lommel::lommelU(1, u, u), 0.5 * std::sin(u), 1e-12) << u;
        EXPECT_NEAR(lommel::lommelU(2, u, u), 0.5 * (std::cyl_bessel_j(0.0, u) - std::cos(u)), 1e-12) << u;
    }
}

TEST(LommelIntensity, FigureSevenShapes)
{
    // Symmetric in u (Fig. 7 labels each panel ±u): the Fresnel integral of −u is the conjugate.
    for (double u : {kPi, 4.0 * kPi})
        for (double v : {0.0, 3.0, 11.0}) {
            EXPECT_EQ(lommel::intensity(-u, v), lommel::intensity(u, v));
            EXPECT_NEAR(lommel::intensityByQuadrature(-u, v), lommel::intensity(u, v), 1e-12);
        }
    // The centre dims as u grows to 4π (eq. 20) while the light moves into rings: at u = 4π the centre is
    // dark and the brightest point of the pattern lies on a ring away from it.
    double previous = 2.0;
    for (int k = 0; k <= 4; ++k) {
        const double centre = lommel::intensity(k * kPi, 0.0);
        EXPECT_LT(centre, previous) << "u = " << k << "π";
        previous = centre;
    }
    double brightest = 0.0, brightestV = 0.0;
    for (double v = 0.0; v <= 6.0 * kPi; v += 0.01) {
        const double i = lommel::intensity(4.0 * kPi, v);
        if (i > brightest) {
            brightest = i;
            brightestV = v;
        }
    }
    EXPECT_GT(brightest, 0.04);  // Fig. 7e: a ring of about 1/20 of the focused peak
    EXPECT_GT(brightestV, 2.0);
}

TEST(LommelIntensity, EnergyIsConserved)
{
    // ∫ I(u, v) 2πv dv = 4π for every u (the pupil's energy, normalised so that I(0, 0) = 1); at u = 0 the
    // share inside v is Rayleigh's 1 − J0(v)² − J1(v)².
    const auto energyWithin = [](double u, double vmax) {
        const int steps = int(std::lround(vmax / 0.01));
        const double dv = vmax / steps;
        double sum = 0.0;
        for (int k = 0; k < steps; ++k) {
            const double v = (k + 0.5) * dv;
            sum += lommel::intensity(u, v) * 2.0 * kPi * v * dv;
        }
        return sum;
    };
    const double v = 20.0;
    const double rayleigh =
        4.0 * kPi * (1.0 - std::pow(std::cyl_bessel_j(0.0, v), 2) - std::pow(std::cyl_bessel_j(1.0, v), 2));
    EXPECT_NEAR(energyWithin(0.0, v), rayleigh, 1e-4);
    for (double u : {kPi, 4.0 * kPi, 40.0}) {
        const double share = energyWithin(u, u + 200.0) / (4.0 * kPi);
        EXPECT_GT(share, 0.99) << "u = " << u;
        EXPECT_LT(share, 1.0) << "u = " << u;
    }
}

}  // namespace
}  // namespace focus
