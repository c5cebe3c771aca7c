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

}  // namespace focus::detail
