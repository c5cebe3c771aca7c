// The defocused diffraction pattern I(u, v) along v for one u, in O(1) per point: eq. 14 rewritten as a single
// integral in v, accumulated panel by panel from the centre outward.
#pragma once
#include <complex>
#include <vector>

#include "math/gauss_legendre.h"

namespace focus::detail {

/// From eq. 15, ∂U1/∂v = −(v/u) U2 and ∂U2/∂v = (v/u) U1 − J1(v) (with U1 + U3 = (u/v) J1), so W = U1 + iU2
/// solves W' = i (v/u) W − i J1(v), and
///     |W(u, v)| = |W(u, 0) − i C(v)|,   C(v) = ∫₀^v e^(−is²/2u) J1(s) ds,   W(u, 0) = sin(u/2) + i (1 − cos(u/2)),
/// whence I = (2/u)² |W|² (eq. 14). Where a Lommel series costs O(v) per point, this costs O(1) per node: C
/// grows panel by panel, integrated at every node by the rule's interpolating polynomial (spectral
/// integration), with the phases e^(−is²/2u) and e^(is) carried from panel to panel by multiplication.
class LommelMarch {
public:
    /// Below this u, the integrand's chirp turns faster than panels of kMaxPanel_v resolve near v ≈ u + 8π.
    static constexpr double kMarchFromU = 25.0;
    /// Panels of this width in v hold at most ~4.5 radians of the integrand's phase (its frequency is 1 ± s/u,
    /// at most 3 out to v = u + 8π for u ≥ kMarchFromU): the rule's polynomial then meets it to ~1e-13.
    static constexpr double kMaxPanel_v = 3.0;

    /// panelWidth_v ≤ kMaxPanel_v.
    LommelMarch(double u, double panelWidth_v);

    /// The nodes at which nextPanel() evaluates.
    static const GaussLegendre& rule();

    /// intensity[i] ← I(u, v)/I0 at rule()'s nodes mapped onto the p-th call's panel [p, p + 1] · panelWidth_v.
    void nextPanel(double* intensity);

private:
    /// f(s) = e^(−is²/2u) J1(s) at the nodes s = start + offset_j of the panel at `start`.
    void integrand(double start);

    double u_, panelWidth_v_;
    int panel_ = 0;
    std::complex<double> w0_;                 ///< W(u, 0)
    std::complex<double> accumulated_ = 0.0;  ///< C at the current panel's start
    /// Per node j at offset δ_j into the panel: e^(iδ_j), e^(−iδ_j²/2u), e^(−iδ_j·panelWidth/u), and
    /// e^(−iδ_j·start/u), advanced by the third factor per panel: with these, e^(−is²/2u) and e^(iχ) of
    /// Hankel's form take a few multiplications per node and two sines and cosines per panel.
    std::vector<std::complex<double>> shift_, chirpOfOffset_, crossStep_, cross_;
    std::vector<std::complex<double>> values_;
};

}  // namespace focus::detail
