// The local light-field spectrum of one primary ray as 2-D frequency samples (Soler et al. 2009 §3.2–3.4), in
// the sensor's own coordinates: x, the image position in pixels (where the ray meets the plane in focus), and
// v, the position on the lens in aperture diameters. A surface at signed CoC diameter c (pixels) sends the ray
// (x, v) the radiance its pinhole image shows at x + c·v, so transport from it to the plane in focus is the
// shear (ωs, ωa) → (ωs, ωa + c·ωs) of §3.3.1 with c as the distance; at the plane in focus (c = 0) the
// aperture is a box in v and a Dirac in x (§2.2), and the image is the integral over v.
#pragma once
#include <cstdint>
#include <vector>

#include "frequency/spectrum.h"

namespace focus::detail {

struct FrequencySample {
    double spatial;  ///< ωs, cycles per pixel (signed: a 1-D slice of the isotropic 2-D spectrum)
    double angular;  ///< ωa, cycles per aperture diameter, at the plane in focus
    double energy;   ///< the power the sample stands for (radiance²)
};

/// `count` signed frequencies, cycles per pixel, from the AC rings of `spectrum`: stratified in the rings'
/// power, jittered within a ring, each of random sign (a 1-D slice of the isotropic 2-D spectrum), in a
/// random order.
std::vector<double> drawFrequencies(const RadialSpectrum& spectrum, int count, uint32_t seed);

/// Adds `count` samples of a surface's spectrum, carrying `spectrum.acPower()` between them, sheared from the
/// surface (signed CoC `coc_px`) to the plane in focus. Angular frequency 0 at the surface: a Lambertian or
/// emitting surface sends the same radiance every way (a BRDF of angular bandwidth Ω_p would spread it to
/// |ωa| < Ω_p). Power below 1e-12 (float rounding of a constant) adds nothing.
void addSurfaceSamples(std::vector<FrequencySample>& samples, const RadialSpectrum& spectrum, double coc_px,
                       int count, uint32_t seed);

/// An occluder between the surface and the lens (§3.3.2) at signed CoC `coc_px`, whose visibility has the
/// spatial spectrum `blocker` and is a Dirac in angle at its depth. Every sample is convolved with it — the sum
/// of independent random variables: each shifted by its own draw, sheared from the occluder's depth — after
/// `count` samples carrying `contrastEnergy` are added at frequency 0: the step between the occluder and what
/// it hides, which the convolution spreads into the blocker's spectrum.
void addOccluder(std::vector<FrequencySample>& samples, double coc_px, double contrastEnergy,
                 const RadialSpectrum& blocker, int count, uint32_t seed);

/// â(ωa): the transform of an aperture disc of unit diameter at angular frequency ωa, 2J₁(πω)/(πω): the
/// mean of e^(2πiωa·v) over the lens (§2.2, §3.3.3: the cut-off at the plane in focus).
double apertureAmplitude(double angular);

/// |â(ωa)|²: the power the aperture's average passes.
double aperturePower(double angular);

/// ξ (§3.4.1): the |ωs| below which `fraction` of the power the aperture passes lies, cycles per pixel (the
/// aperture's rejection of §3.3.3 taken as a weight, its expectation).
double imageBandwidth(const std::vector<FrequencySample>& samples, double fraction);

/// σ² (§3.4.2, Parseval): the variance of the radiance over the aperture at the pixel's centre — the power the
/// aperture's average does not keep, Σ e·(1 − |â(ωa)|²) over phases. The spectrum holds no phase (§4.6), so
/// each sample counts at the phase that makes it vary most over the lens, max(1 + â(2ωa) − 2â(ωa)², 1 − â(2ωa)):
/// near focus twice the phase average, far from it the same.
double lensVariance(const std::vector<FrequencySample>& samples);
/// The same over the samples [first, last): what one part of a spectrum contributes.
double lensVariance(const FrequencySample* first, const FrequencySample* last);

}  // namespace focus::detail
