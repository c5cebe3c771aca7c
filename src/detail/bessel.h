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

/// J_1(x) for x ≥ 0 to ~1e-16 absolute: Hankel's asymptotic expansion (A&S 9.2.5, 9.2.9–9.2.10) from x = 25,
/// where its smallest term is below 1e-17, and besselJAllOrders below. std::cyl_bessel_j costs O(x) there.
double besselJ1(double x);

}  // namespace focus::detail
