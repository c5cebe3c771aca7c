// Bessel functions J_n(x) of every order at one argument: the Lommel series (eq. 15) need J_n(v) for all orders
// n up to about v at every point of a radial profile.
#pragma once
#include <vector>

namespace focus::detail {

/// j ← J_0(x), J_1(x), …, J_N(x) for x ≥ 0, where N (= j.size() − 1) is the first order past which every
/// |J_n(x)| < 1e-17, so a series over the orders may stop at the end of `j`.
/// Miller's backward recurrence, normalised by J_0 + 2 Σ J_2k = 1 (Abramowitz & Stegun 9.1.46): one pass of
/// O(x) multiply-adds for all orders, where std::cyl_bessel_j costs a full evaluation per order.
void besselJAllOrders(double x, std::vector<double>& j);

}  // namespace focus::detail
