#include "math/bessel.h"

#include <cmath>

namespace focus::detail {
namespace {

/// Past order x, J_n(x) falls off like Ai(2^(1/3) t) at n = x + t·x^(1/3): at t = 12 it is below 1e-17.
int lastSignificantOrder(double x) { return int(std::ceil(x + 12.0 * std::cbrt(x) + 25.0)); }

/// The backward recurrence converges to J_n (the minimal solution) with an error ~ J_start / Y_start, so it
/// starts well past the last order it must return.
int recurrenceStartOrder(double x) { return int(std::ceil(x + 20.0 * std::cbrt(x) + 40.0)); }

constexpr double kRescaleAbove = 1e200;

constexpr double kPi = 3.14159265358979323846;
constexpr double kSqrtHalf = 0.70710678118654752440;  // cos(3π/4) = −sin(3π/4)
constexpr double kNegligibleHankelTerm = 1e-17;

/// Hankel's terms a_k(1, x) = a_(k−1) · factor[k] / x with factor[k] = (4 − (2k − 1)²) / (8k) (A&S 9.2.9–9.2.10);
/// at x = kHankelFrom about 25 of them reach kNegligibleHankelTerm.
constexpr int kHankelTerms = 40;
struct HankelFactors {
    double value[kHankelTerms + 1] = {};
    constexpr HankelFactors()
    {
        for (int k = 1; k <= kHankelTerms; ++k)
            value[k] = (4.0 - (2.0 * k - 1.0) * (2.0 * k - 1.0)) / (8.0 * k);
    }
};
constexpr HankelFactors kHankelFactors;

}  // namespace

void besselJAllOrders(double x, std::vector<double>& j)
{
    const int last = lastSignificantOrder(x);
    if (x == 0.0) {
        j.assign(size_t(last) + 1, 0.0);
        j[0] = 1.0;
        return;
    }
    const int start = recurrenceStartOrder(x);
    const double twoOverX = 2.0 / x;
    j.assign(size_t(start) + 2, 0.0);
    j[size_t(start)] = 1e-30;
    double evenSum = 0.0;  // J_0 + 2 Σ J_2k of the unnormalised sequence, built as the recurrence descends
    for (int n = start; n >= 1; --n) {
        // J_(n−1) = (2n/x) J_n − J_(n+1)   (A&S 9.1.27)
        j[size_t(n) - 1] = (n * twoOverX) * j[size_t(n)] - j[size_t(n) + 1];
        if (n % 2 == 0)
            evenSum += 2.0 * j[size_t(n)];
        if (std::abs(j[size_t(n) - 1]) > kRescaleAbove) {
            // The orders above x grow by ~2n/x per step going down: keep the sequence finite.
            for (int m = n - 1; m <= start; ++m)
                j[size_t(m)] /= kRescaleAbove;
            evenSum /= kRescaleAbove;
        }
    }
    evenSum += j[0];
    j.resize(size_t(last) + 1);
    for (double& value : j)
        value /= evenSum;
}

HankelForm besselJ1Hankel(double x)
{
    // P = a_0 − a_2 + a_4 − …, Q = a_1 − a_3 + a_5 − …: the signs run +, −, −, +, +, … from a_1.
    const double inverseX = 1.0 / x;
    double p = 1.0, q = 0.0, term = 1.0;
    for (int k = 1; k <= kHankelTerms && std::abs(term) >= kNegligibleHankelTerm; ++k) {
        term *= kHankelFactors.value[k] * inverseX;
        const double signedTerm = (k / 2) % 2 == 0 ? term : -term;
        (k % 2 == 0 ? p : q) += signedTerm;
    }
    return {std::sqrt(2.0 / (kPi * x)), p, q};
}

double besselJ1(double x)
{
    if (x >= kHankelFrom) {
        // cos χ and sin χ from those of x, which is exact, where x − 3π/4 would round to ulp(x).
        const HankelForm hankel = besselJ1Hankel(x);
        const double sine = std::sin(x), cosine = std::cos(x);
        return hankel.amplitude * kSqrtHalf * (hankel.p * (sine - cosine) + hankel.q * (sine + cosine));
    }
    thread_local std::vector<double> j;  // keeps its capacity: no allocation per call
    besselJAllOrders(x, j);
    return j[1];
}

}  // namespace focus::detail
