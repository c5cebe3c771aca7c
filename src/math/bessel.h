// Bessel functions J_n(x): of every order at one argument, as the Lommel series (eq. 15) need them, and J_1
// alone at many arguments, as the Lommel march along v (eq. 14) needs it.
#pragma once
#include <vector>

namespace focus::detail {

/// j ← J_0(x), J_1(x), …, J_N(x) for x ≥ 0, where N (= j.size() − 1) is the first order past which every
/// |J_n(x)| < 1e-17, so a series over the orders may stop at the end of `j`.
/// Miller's backward recurrence, normalised by J_0 + 2 Σ J_2k = 1 (Abramowitz & Stegun 9.1.46): one pass of
/// O(x) multiply-adds for all orders, where std::cyl_bessel_j costs a full evaluation per order.
void besselJAllOrders(double x, std::vector<double>& j);

/// From here Hankel's expansion of J_1 reaches terms below 1e-17 before they start to grow (term k ≈ k!/(2x)^k).
constexpr double kHankelFrom = 25.0;

/// Hankel's asymptotic form for x ≥ kHankelFrom (A&S 9.2.5, 9.2.9–9.2.10 for order 1):
/// J_1(x) = amplitude · (p cos χ − q sin χ) with χ = x − 3π/4, split off the cosine and sine so that a caller
/// tracking e^(iχ) along a grid need not evaluate them.
struct HankelForm {
    double amplitude, p, q;
};
HankelForm besselJ1Hankel(double x);

/// J_1(x) for x ≥ 0 to ~1e-16 absolute: Hankel's form from kHankelFrom, besselJAllOrders below it.
/// (std::cyl_bessel_j costs O(x) below x = 1000.)
double besselJ1(double x);

}  // namespace focus::detail
