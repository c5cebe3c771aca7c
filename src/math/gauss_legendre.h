// Gauss–Legendre quadrature on [−1, 1]: the rule behind the Fresnel-integral reference, the radial profiles'
// shell moments and the Lommel march (eq. 14 integrated along v).
#pragma once
#include <vector>

namespace focus::detail {

/// The n-point rule: ∫₋₁¹ f ≈ Σ weight[i] f(node[i]), exact for polynomials of degree < 2n. Nodes ascend.
struct GaussLegendre {
    explicit GaussLegendre(int points);

    int points() const { return int(node.size()); }

    std::vector<double> node, weight;
};

}  // namespace focus::detail
