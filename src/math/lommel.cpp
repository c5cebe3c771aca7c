#include "focus/lommel.h"

#include <algorithm>
#include <cmath>
#include <complex>
#include <limits>
#include <vector>

#include "math/bessel.h"
#include "math/gauss_legendre.h"

namespace focus::lommel {
namespace {

using detail::GaussLegendre;

constexpr double kPi = 3.14159265358979323846;

/// Terms of a Lommel series below this (relative to the O(1) sum) no longer change a double.
constexpr double kNegligibleTerm = 1e-18;

/// Σ_s (−1)^s r^(power + 2s) J_(order + 2s)(v), with J from `j`: the common shape of eq. 15 and of
/// Born & Wolf's V-series (§8.8), where r = u/v or v/u. `power` differs from `order` where a factor r is divided out.
double alternatingBesselSum(int order, int power, double r, const std::vector<double>& j)
{
    double sum = 0.0;
    double rPower = std::pow(r, power);
    double sign = 1.0;
    const double r2 = r * r;
    for (size_t m = size_t(order); m < j.size(); m += 2) {
        sum += sign * rPower * j[m];
        rPower *= r2;
        sign = -sign;
        if (std::abs(rPower) < kNegligibleTerm)
            break;
    }
    return sum;
}

/// U_n(u, 0), the limit of eq. 15 as v → 0, where each term (u/v)^m J_m(v) tends to (u/2)^m / m!.
double lommelUOnAxis(int n, double u)
{
    const double half = 0.5 * u;
    double term = std::pow(half, n) / std::tgamma(n + 1.0);
    double sum = 0.0;
    for (int m = n;; m += 2) {
        sum += term;
        if (std::abs(term) < kNegligibleTerm * std::max(1.0, std::abs(sum)))
            return sum;
        term *= -half * half / ((m + 1.0) * (m + 2.0));
    }
}

const GaussLegendre& gaussLegendre20()
{
    static const GaussLegendre rule(20);
    return rule;
}

}  // namespace

double lommelU(int n, double u, double v)
{
    v = std::abs(v);  // (u/v)^m J_m(v) is even in v
    if (v == 0.0)
        return lommelUOnAxis(n, u);
    std::vector<double> j;
    detail::besselJAllOrders(v, j);
    return alternatingBesselSum(n, n, u / v, j);
}

double lommelV(int n, double u, double v)
{
    if (u == 0.0)
        return v == 0.0 && n == 0 ? 1.0 : std::numeric_limits<double>::quiet_NaN();
    v = std::abs(v);
    std::vector<double> j;
    detail::besselJAllOrders(v, j);
    return alternatingBesselSum(n, n, v / u, j);
}

double intensityFromU(double u, double v)
{
    u = std::abs(u);
    v = std::abs(v);
    if (v == 0.0) {
        // The v → 0 limit of eq. 14: (2/u)² [sin²(u/2) + (1 − cos(u/2))²], which is eq. 20.
        const double quarter = 0.25 * u;
        return quarter == 0.0 ? 1.0 : std::pow(std::sin(quarter) / quarter, 2);
    }
    // Eq. 14 with (2/u) folded into the sums, so u = 0 gives the Airy pattern (2 J1(v)/v)² without 0/0:
    // (2/u) U_1 = (2/v) Σ (−1)^s r^(2s) J_(1+2s),  (2/u) U_2 = (2/v) Σ (−1)^s r^(2s+1) J_(2+2s),  r = u/v.
    std::vector<double> j;
    detail::besselJAllOrders(v, j);
    const double r = u / v;
    const double scaledU1 = 2.0 / v * alternatingBesselSum(1, 0, r, j);
    const double scaledU2 = 2.0 / v * alternatingBesselSum(2, 1, r, j);
    return scaledU1 * scaledU1 + scaledU2 * scaledU2;
}

double intensityFromV(double u, double v)
{
    u = std::abs(u);
    v = std::abs(v);
    if (u == 0.0)
        return std::numeric_limits<double>::quiet_NaN();  // a series in powers of v/u
    std::vector<double> j;
    detail::besselJAllOrders(v, j);
    const double r = v / u;
    const double v0 = alternatingBesselSum(0, 0, r, j);
    const double v1 = alternatingBesselSum(1, 1, r, j);
    const double phase = 0.5 * (u + v * v / u);
    // Born & Wolf §8.8: 1 + V0² + V1² − 2 V0 cos φ − 2 V1 sin φ, written as a sum of squares (cos² + sin² = 1)
    // so rounding can never make the intensity negative.
    const double c = v0 - std::cos(phase);
    const double s = v1 - std::sin(phase);
    return 4.0 / (u * u) * (c * c + s * s);
}

double intensityByQuadrature(double u, double v)
{
    // The integrand J0(vρ) e^{−iuρ²/2} ρ turns by at most v + u radians per unit ρ: panels of at most one
    // turn each leave the 20-point rule's error far below 1e-15.
    const double speed = std::abs(u) + std::abs(v);
    const int panels = 1 + int(std::ceil(speed / (2.0 * kPi)));
    const GaussLegendre& rule = gaussLegendre20();
    std::complex<double> sum = 0.0;
    for (int p = 0; p < panels; ++p) {
        const double a = double(p) / panels, halfWidth = 0.5 / panels;
        for (int i = 0; i < rule.points(); ++i) {
            const double rho = a + halfWidth * (1.0 + rule.node[size_t(i)]);
            const double amplitude = rule.weight[size_t(i)] * halfWidth * std::cyl_bessel_j(0.0, v * rho) * rho;
            sum += amplitude * std::polar(1.0, -0.5 * u * rho * rho);
        }
    }
    return std::norm(2.0 * sum);
}

double intensity(double u, double v)
{
    u = std::abs(u);  // I(−u, v) = I(u, v): the Fresnel integral is conjugated
    v = std::abs(v);
    // Either way every term is bounded by |J_n(v)|, and the sums run until J_n(v) vanishes past n ≈ v, so
    // they converge even on the geometric edge v = u. Near focus the V-series stays accurate too: there
    // (2/u)² multiplies (V1 − sin φ)² ≈ u²/4, which has no cancellation.
    if (v >= u)
        return intensityFromU(u, v);  // |u/v| ≤ 1
    return intensityFromV(u, v);      // |v/u| < 1
}

}  // namespace focus::lommel
