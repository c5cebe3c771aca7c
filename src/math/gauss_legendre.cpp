#include "math/gauss_legendre.h"

#include <cmath>

namespace focus::detail {
namespace {

constexpr double kPi = 3.14159265358979323846;

struct LegendreValue {
    double p, derivative;  ///< P_n(x) and P_n'(x)
};

/// P_n(x) by the three-term recurrence (A&S 22.7.10), and its derivative from P_n and P_(n−1) (A&S 22.8.5).
LegendreValue legendre(int n, double x)
{
    double p0 = 1.0, p1 = x;
    for (int k = 2; k <= n; ++k) {
        const double p2 = ((2.0 * k - 1.0) * x * p1 - (k - 1.0) * p0) / k;
        p0 = p1;
        p1 = p2;
    }
    return {p1, n * (x * p1 - p0) / (x * x - 1.0)};
}

}  // namespace

GaussLegendre::GaussLegendre(int points) : node(size_t(points)), weight(size_t(points))
{
    for (int i = 0; i < points; ++i) {
        // Newton's method on P_n from Tricomi's estimate of the i-th largest root (A&S 25.4.29).
        double x = std::cos(kPi * (i + 0.75) / (points + 0.5));
        LegendreValue value = legendre(points, x);
        for (int iteration = 0; iteration < 100; ++iteration) {
            const double step = value.p / value.derivative;
            x -= step;
            value = legendre(points, x);
            if (std::abs(step) < 1e-16)
                break;
        }
        const size_t ascending = size_t(points - 1 - i);
        node[ascending] = x;
        weight[ascending] = 2.0 / ((1.0 - x * x) * value.derivative * value.derivative);
    }
}

}  // namespace focus::detail
