// The defocused diffraction pattern I(u, v) along v for one u, in O(1) per point: eq. 14 rewritten as a single
// integral in v, accumulated panel by panel from the centre outward.
#pragma once
#include <complex>
#include <vector>

#include "detail/gauss_legendre.h"

namespace focus::detail {

/// From eq. 15, ∂U1/∂v = −(v/u) U2 and ∂U2/∂v = (v/u) U1 − J1(v) (with U1 + U3 = (u/v) J1), so W = U1 + iU2
/// solves W' = i (v/u) W − i J1(v), and
///     |W(u, v)| = |W(u, 0) − i C(v)|,   C(v) = ∫₀^v e^(−is²/2u) J1(s) ds,   W(u, 0) = sin(u/2) + i (1 − cos(u/2)),
/// whence I = (2/u)² |W|² (eq. 14). Where a Lommel series costs O(v) per point, this costs one J1 and one
/// phase per node. Accurate to ~1e-12 · (2/u)² for u ≥ kMarchFromU over the Lommel PSF's support.
class LommelMarch {
public:
    /// Below this u, the integrand's chirp turns faster than panels of kMaxPanel_v resolve near v ≈ u + 8π.
    static constexpr double kMarchFromU = 25.0;
    /// Panels of this width in v hold at most ~4.5 radians of the integrand's phase (its frequency is 1 ± s/u,
    /// at most 3 out to v = u + 8π for u ≥ kMarchFromU): the rule's polynomial then meets it to ~1e-13.
    static constexpr double kMaxPanel_v = 3.0;

    explicit LommelMarch(double u);

    /// The nodes at which panel() evaluates.
    static const GaussLegendre& rule();

    /// intensity[i] ← I(u, v)/I0 at rule()'s nodes mapped onto [v0, v1], which starts where the last panel ended
    /// (at v0 = 0 the first time) and is at most kMaxPanel_v wide.
    void panel(double v0, double v1, double* intensity);

private:
    double u_;
    std::complex<double> start_;  ///< W(u, 0)
    std::complex<double> accumulated_ = 0.0;  ///< C(v0)
    std::vector<std::complex<double>> integrand_;
};

}  // namespace focus::detail
