// Lommel functions of two variables and the defocused diffraction pattern of a circular aperture
// (Potmesil & Chakravarty eqs. 14–20; Born & Wolf, Principles of Optics, §8.8).
#pragma once

namespace focus::lommel {

/// U_n(u, v) = Σ_s (−1)^s (u/v)^(n+2s) J_(n+2s)(v)   (eq. 15). Usable for |u/v| < 1.
double lommelU(int n, double u, double v);

/// V_n(u, v) = Σ_s (−1)^s (v/u)^(n+2s) J_(n+2s)(v)   (Born & Wolf 8.8 (23)). Usable for |v/u| < 1.
double lommelV(int n, double u, double v);

/// I(u, v) / I0 from the U-series (eq. 14). I(0, v) is the Airy pattern [2 J1(v)/v]².
double intensityFromU(double u, double v);

/// I(u, v) / I0 from the V-series: (2/u)² [1 + V0² + V1² − 2 V0 cos(½(u + v²/u)) − 2 V1 sin(½(u + v²/u))].
double intensityFromV(double u, double v);

/// I(u, v) / I0 by direct quadrature of the Fresnel integral |2 ∫₀¹ J₀(vρ) e^{−iuρ²/2} ρ dρ|².
double intensityByQuadrature(double u, double v);

/// I(u, v) / I0, accurate everywhere: the series that converges at (u, v), quadrature where neither does well.
/// Normalised so I(0, 0) = 1; I(u, 0) = [sin(u/4)/(u/4)]² (eq. 20).
double intensity(double u, double v);

}  // namespace focus::lommel
