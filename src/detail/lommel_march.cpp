#include "detail/lommel_march.h"

#include <cmath>

#include "detail/bessel.h"

namespace focus::detail {
namespace {

constexpr int kPoints = 20;

/// Spectral integration on the rule's nodes: ∫₋₁^(x_i) p = Σ_j matrix[i][j] p(x_j) for every polynomial p of
/// degree < kPoints, i.e. matrix[i][j] = ∫₋₁^(x_i) ℓ_j with ℓ_j the Lagrange basis of the nodes, integrated by
/// the same rule on [−1, x_i] (exact: ℓ_j has degree kPoints − 1).
struct IndefiniteIntegral {
    GaussLegendre rule{kPoints};
    std::vector<std::vector<double>> matrix;

    IndefiniteIntegral() : matrix(kPoints, std::vector<double>(kPoints, 0.0))
    {
        for (int i = 0; i < kPoints; ++i) {
            const double halfLength = 0.5 * (rule.node[size_t(i)] + 1.0);
            for (int k = 0; k < kPoints; ++k) {
                const double t = -1.0 + halfLength * (1.0 + rule.node[size_t(k)]);
                for (int j = 0; j < kPoints; ++j)
                    matrix[size_t(i)][size_t(j)] += halfLength * rule.weight[size_t(k)] * lagrange(j, t);
            }
        }
    }

    double lagrange(int j, double t) const
    {
        double value = 1.0;
        for (int m = 0; m < kPoints; ++m)
            if (m != j)
                value *= (t - rule.node[size_t(m)]) / (rule.node[size_t(j)] - rule.node[size_t(m)]);
        return value;
    }
};

const IndefiniteIntegral& indefiniteIntegral()
{
    static const IndefiniteIntegral integral;
    return integral;
}

}  // namespace

LommelMarch::LommelMarch(double u)
    : u_(u), start_(std::sin(0.5 * u), 1.0 - std::cos(0.5 * u)), integrand_(size_t(kPoints))
{
}

const GaussLegendre& LommelMarch::rule() { return indefiniteIntegral().rule; }

void LommelMarch::panel(double v0, double v1, double* intensity)
{
    const IndefiniteIntegral& integral = indefiniteIntegral();
    const double halfWidth = 0.5 * (v1 - v0);
    for (int j = 0; j < kPoints; ++j) {
        const double s = v0 + halfWidth * (1.0 + integral.rule.node[size_t(j)]);
        integrand_[size_t(j)] = besselJ1(s) * std::polar(1.0, -0.5 * s * s / u_);
    }
    const double scale = 4.0 / (u_ * u_);  // (2/u)², eq. 14
    for (int i = 0; i < kPoints; ++i) {
        std::complex<double> c = accumulated_;
        for (int j = 0; j < kPoints; ++j)
            c += halfWidth * integral.matrix[size_t(i)][size_t(j)] * integrand_[size_t(j)];
        intensity[i] = scale * std::norm(start_ - std::complex<double>(0.0, 1.0) * c);
    }
    for (int j = 0; j < kPoints; ++j)
        accumulated_ += halfWidth * integral.rule.weight[size_t(j)] * integrand_[size_t(j)];
}

}  // namespace focus::detail
