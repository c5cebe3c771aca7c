#include "math/lommel_march.h"

#include <cmath>

#include "math/bessel.h"

namespace focus::detail {
namespace {

constexpr int kPoints = 20;
/// e^(−3πi/4): χ = s − 3π/4 turned by a constant, as s − 3π/4 itself would round to ulp(s).
constexpr std::complex<double> kThreeQuarterTurnBack(-0.70710678118654752440, -0.70710678118654752440);

/// Spectral integration on the rule's nodes: ∫₋₁^(x_i) p = Σ_j matrix[i][j] p(x_j) for every polynomial p of
/// degree < kPoints, i.e. matrix[i][j] = ∫₋₁^(x_i) ℓ_j with ℓ_j the Lagrange basis of the nodes, integrated by
/// the same rule on [−1, x_i] (exact: ℓ_j has degree kPoints − 1).
struct IndefiniteIntegral {
    GaussLegendre rule{kPoints};
    double matrix[kPoints][kPoints] = {};
    double transposed[kPoints][kPoints] = {};  ///< transposed[j][i] = matrix[i][j]

    IndefiniteIntegral()
    {
        for (int i = 0; i < kPoints; ++i) {
            const double halfLength = 0.5 * (rule.node[size_t(i)] + 1.0);
            for (int k = 0; k < kPoints; ++k) {
                const double t = -1.0 + halfLength * (1.0 + rule.node[size_t(k)]);
                for (int j = 0; j < kPoints; ++j)
                    matrix[i][j] += halfLength * rule.weight[size_t(k)] * lagrange(j, t);
            }
        }
        for (int i = 0; i < kPoints; ++i)
            for (int j = 0; j < kPoints; ++j)
                transposed[j][i] = matrix[i][j];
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

LommelMarch::LommelMarch(double u, double panelWidth_v)
    : u_(u), panelWidth_v_(panelWidth_v), w0_(std::sin(0.5 * u), 1.0 - std::cos(0.5 * u)), shift_(kPoints),
      chirpOfOffset_(kPoints), crossStep_(kPoints), cross_(kPoints, 1.0), values_(kPoints)
{
    const GaussLegendre& nodes = rule();
    for (int j = 0; j < kPoints; ++j) {
        const double offset = 0.5 * panelWidth_v * (1.0 + nodes.node[size_t(j)]);
        shift_[size_t(j)] = std::polar(1.0, offset);
        chirpOfOffset_[size_t(j)] = std::polar(1.0, -0.5 * offset * offset / u);
        crossStep_[size_t(j)] = std::polar(1.0, -offset * panelWidth_v / u);
    }
}

const GaussLegendre& LommelMarch::rule() { return indefiniteIntegral().rule; }

void LommelMarch::integrand(double start)
{
    // s = start + δ: s²/2u = start²/2u + δ·start/u + δ²/2u, and e^(iχ) = e^(i·start) e^(−3πi/4) e^(iδ).
    const std::complex<double> chirpOfStart = std::polar(1.0, -0.5 * start * start / u_);
    const std::complex<double> phaseOfStart = std::polar(1.0, start) * kThreeQuarterTurnBack;
    const GaussLegendre& nodes = rule();
    for (size_t j = 0; j < size_t(kPoints); ++j) {
        const double s = start + 0.5 * panelWidth_v_ * (1.0 + nodes.node[j]);
        double j1;
        if (s >= kHankelFrom) {
            const HankelForm hankel = besselJ1Hankel(s);
            const std::complex<double> phase = phaseOfStart * shift_[j];  // e^(iχ)
            j1 = hankel.amplitude * (hankel.p * phase.real() - hankel.q * phase.imag());
        } else {
            j1 = besselJ1(s);
        }
        values_[j] = j1 * (chirpOfStart * cross_[j] * chirpOfOffset_[j]);
        cross_[j] *= crossStep_[j];
    }
}

void LommelMarch::nextPanel(double* intensity)
{
    const IndefiniteIntegral& integral = indefiniteIntegral();
    integrand(panel_ * panelWidth_v_);
    ++panel_;
    const double halfWidth = 0.5 * panelWidth_v_;
    const double scale = 4.0 / (u_ * u_);  // (2/u)², eq. 14
    // Σ_j matrix[i][j]·values_j for every node i at once, j outermost: the nodes are independent lanes (which
    // the compiler vectorises) and each sum runs over j in the same order as row by row.
    double re[kPoints] = {}, im[kPoints] = {};
    for (int j = 0; j < kPoints; ++j) {
        const double valueRe = values_[size_t(j)].real(), valueIm = values_[size_t(j)].imag();
        for (int i = 0; i < kPoints; ++i) {
            re[i] += integral.transposed[j][i] * valueRe;
            im[i] += integral.transposed[j][i] * valueIm;
        }
    }
    for (int i = 0; i < kPoints; ++i) {
        const std::complex<double> c = accumulated_ + halfWidth * std::complex<double>(re[i], im[i]);
        intensity[i] = scale * std::norm(w0_ - std::complex<double>(0.0, 1.0) * c);
    }
    std::complex<double> total = 0.0;
    for (int j = 0; j < kPoints; ++j)
        total += integral.rule.weight[size_t(j)] * values_[size_t(j)];
    accumulated_ += halfWidth * total;
}

}  // namespace focus::detail
