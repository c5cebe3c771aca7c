#include "detail/bessel.h"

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
/// From here Hankel's expansion reaches 1e-17 before its terms start to grow (term k ≈ k!/(2x)^k).
constexpr double kHankelFrom = 25.0;
constexpr double kNegligibleHankelTerm = 1e-17;

/// J_1(x) = √(2/(πx)) (P cos χ − Q sin χ), χ = x − 3π/4, with P = Σ (−1)^k a_2k, Q = Σ (−1)^k a_(2k+1) and
/// a_k = a_(k−1) (4 − (2k − 1)²) / (8 k x)   (A&S 9.2.5, 9.2.9, 9.2.10 for order 1).
double besselJ1ByHankel(double x)
{
    double p = 1.0, q = 0.0, term = 1.0;
    for (int k = 1; std::abs(term) >= kNegligibleHankelTerm; ++k) {
        term *= (4.0 - (2.0 * k - 1.0) * (2.0 * k - 1.0)) / (8.0 * k * x);
        const double sign = (k / 2) % 2 == 0 ? 1.0 : -1.0;  // a_1, −a_2, −a_3, a_4, a_5, −a_6, …
        (k % 2 == 0 ? p : q) += sign * term;
    }
    const double chi = x - 0.75 * kPi;
    return std::sqrt(2.0 / (kPi * x)) * (p * std::cos(chi) - q * std::sin(chi));
}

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
    j.assign(size_t(start) + 2, 0.0);
    j[size_t(start)] = 1e-30;
    double evenSum = 0.0;  // J_0 + 2 Σ J_2k of the unnormalised sequence, built as the recurrence descends
    for (int n = start; n >= 1; --n) {
        // J_(n−1) = (2n/x) J_n − J_(n+1)   (A&S 9.1.27)
        j[size_t(n) - 1] = (2.0 * n / x) * j[size_t(n)] - j[size_t(n) + 1];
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

double besselJ1(double x)
{
    if (x >= kHankelFrom)
        return besselJ1ByHankel(x);
    std::vector<double> j;
    besselJAllOrders(x, j);
    return j[1];
}

}  // namespace focus::detail
