// Lommel functions of two variables and the defocused diffraction pattern of a circular aperture
// (Potmesil & Chakravarty eqs. 14–20; Born & Wolf, Principles of Optics, §8.8).
#pragma once

namespace focus::lommel {

/// U_n(u, v) = Σ_s (−1)^s (u/v)^(n+2s) J_(n+2s)(v)   (eq. 15). Usable for |u/v| < 1 (beyond, its terms grow to
/// ~|u/v|^v before they fall, and rounding grows with them); at v = 0 it is the limit Σ (−1)^s (u/2)^(n+2s)/(n+2s)!.
double lommelU(int n, double u, double v);

/// V_n(u, v) = Σ_s (−1)^s (v/u)^(n+2s) J_(n+2s)(v)   (Born & Wolf 8.8 (23)). Usable for |v/u| < 1; NaN at u = 0
/// except V_0(0, 0) = 1.
double lommelV(int n, double u, double v);

/// I(u, v) / I0 from the U-series (eq. 14). I(0, v) is the Airy pattern [2 J1(v)/v]².
double intensityFromU(double u, double v);

/// I(u, v) / I0 from the V-series: (2/u)² [1 + V0² + V1² − 2 V0 cos(½(u + v²/u)) − 2 V1 sin(½(u + v²/u))].
/// NaN at u = 0.
double intensityFromV(double u, double v);

/// I(u, v) / I0 by direct quadrature of the Fresnel integral |2 ∫₀¹ J₀(vρ) e^{−iuρ²/2} ρ dρ|².
double intensityByQuadrature(double u, double v);

/// I(u, v) / I0, accurate everywhere (to ~1e-15, and ~1e-12 · (2/u)² at u in the thousands): the U-series
/// where v ≥ u, the V-series where v < u, with J_n(v) for all orders from one backward recurrence.
/// Normalised so I(0, 0) = 1; I(u, 0) = [sin(u/4)/(u/4)]² (eq. 20).
double intensity(double u, double v);

}  // namespace focus::lommel
