// The occlusion-aware frequency estimator of Soler et al. 2009, "Fourier Depth of Field" (§2–§4): from a
// pinhole image with depth (flat or deep), the local bandwidth of its thin-lens image and the variance of the
// radiance over the lens, as maps an adaptive sampler can use — and the measurements of §4.1 that check them.
// ImageBufAlgo style: errors go to dst.errorfmt(), results never depend on nthreads.
#pragma once
#include <functional>

#include <OpenImageIO/imagebuf.h>

#include "focus/lens.h"
#include "focus/samples.h"

namespace focus {

struct FrequencyStats {
    int gridPoints = 0;          ///< pixels whose spectrum was propagated
    long long silhouettes = 0;   ///< pixels of the occlusion buffer (near sides of depth discontinuities)
    long long occluders = 0;     ///< occluders met, over all grid points
    double seconds = 0.0;
};

struct FrequencyOptions {
    /// Spacing of the sparse grid of analysed pixels (§3.1: one-tenth to one-hundredth of them is 3–10).
    int grid_px = 4;
    /// Side of the Hann window of the input's local spectrum around each grid pixel; a power of two, 8–64.
    /// Smaller is more local (the texture's power varies at the scale of its features), larger resolves lower
    /// frequencies (which matter for CoCs past the window).
    int window_px = 16;
    /// Frequency samples drawn per spectrum: the surface's, and as many again per occluder (§3.2).
    int spectrumSamples = 1024;
    /// N_s: image samples per square pixel at most, which bounds ξ ≤ √N_s / 2 (§3.2); the paper's 4.
    double maxImageDensity = 4.0;
    /// k of eq. 6, n = k·(σ²)^(1/1.5): stratified sampling's error falls as n^−1.5 (Mitchell 1996), so a target
    /// RMS error ε per pixel asks for k = ε^(−4/3) (1000 ≈ ε of 0.0056).
    double quality = 1000.0;
    int maxLensSamples = 2500;  ///< N_l: the most lens samples per pixel (§4.5)
    SampleOptions samples;      ///< how the input's depth is read
    /// Called with the share done (0–1), by one thread at a time, the last call with 1; may be empty.
    std::function<void(float)> progress;
    FrequencyStats* stats = nullptr;
};

/// dst ← the frequency maps of `src` (flat RGBA + depth, or deep) seen through `lens`, float channels
///   bandwidth     ξ, cycles per pixel: the 98th percentile of the thin-lens image's local power (§3.4.1)
///   density       ρ = 4ξ², image samples per square pixel (eq. 5 with ξ per pixel rather than per field of view)
///   lensvariance  σ², the variance of the radiance over the aperture at the pixel's centre (Parseval, §3.4.2),
///                 the mean over the colour channels
///   lenssamples   n = ⌈k·(σ²)^(1/1.5)⌉ in [1, N_l] (eq. 6)
/// For every pixel of a grid of spacing grid_px, the light-field spectrum of its visible surface (the sample
/// that makes it half opaque) is drawn from the input's Hann-windowed local spectrum over the pixels of that
/// surface's layer, sheared to the plane in focus (§3.3.1), convolved with each occluder its double cone of lens
/// rays meets in the depth map (§3.3.2, Fig. 5) and cut off by the aperture (§3.3.3); where the cone passes
/// the visible surface's own silhouette, the farther surface beside it too, seen through the visible one as an
/// occluder (its ξ if wider: a blurred post's pixels show the sharp wall past its edges). Each grid pixel
/// speaks for the pixels of the four grid cells around it, which keep the largest ξ and σ² that reach them
/// (§3.1), each σ² raised (up to 1.5×) where the pixel's own spread — the variance of the input over its CoC
/// disc, on its layer — exceeds that spread's mean over the window its spectrum was taken from: the spectrum
/// predicts its window's mean, the pixels over the busy parts of an uneven texture see more.
/// What keeps it conservative where the input is all it knows: the input's pixels taken as box means of the
/// radiance, whose power at the pixel scale the lens rays see undimmed (sinc² undone); power past the input's
/// Nyquist frequency as much as its top octave holds (an antialiased input has lost it); an occluder's
/// visibility spectrum taken from its silhouette in the depth map, one order of ω slower (the paper's ∝ 1/ω for
/// a step); its step's variance f(1 − f) for each pixel's own cone (f: the share of it the occluder's pixels
/// cover, at its largest between the disc shrunk and grown by half a pixel's diagonal), a pixel whose cone no
/// step reaches seeing its surface alone; the texture behind an occluder convolved with it (§4.6); every
/// frequency sample at the phase that varies most over the lens. What it cannot see: a semi-transparent
/// surface's pixels carry what shows through it at its own depth; a source smaller than a pixel hides its
/// radiance in the pixel's mean.
/// `roi` selects output pixels of src's data window (default: all); dst is reset to it, its display window and
/// metadata src's.
bool frequencyMaps(OIIO::ImageBuf& dst, const OIIO::ImageBuf& src, const Lens& lens, const FrequencyOptions& options,
                   OIIO::ROI roi = {}, int nthreads = 0);

/// Eq. 6: n = ⌈k·(σ²)^(1/1.5)⌉ lens samples for a radiance variance σ² over the lens, k = options.quality,
/// clamped to [1, N_l].
int lensSampleCount(double variance, const FrequencyOptions& options);

/// The measurement of §4.1 (Fig. 6): dst ← "bandwidth", per pixel the frequency (cycles per pixel) below which
/// 98% of the AC power of the window_px² Hann-windowed spectrum of `render`'s R, G, B around it lies (radially).
/// `renderAgain` is the same image rendered with other random numbers: their cross-spectrum is used, whose
/// expectation is the power of the image without its Monte Carlo noise (pass `render` twice for a noiseless
/// image). `roi` defaults to the pixels whose window lies inside the image, its interior; dst covers it.
bool measureBandwidth(OIIO::ImageBuf& dst, const OIIO::ImageBuf& render, const OIIO::ImageBuf& renderAgain,
                      int window_px = 64, OIIO::ROI roi = {}, int nthreads = 0);

/// The bandwidth the measurement would find, predicted, so that the two compare like with like: dst ←
/// "bandwidth", per pixel the frequency below which 98% of the power lies in the Hann²-weighted sum of the
/// image spectra that frequencyMaps predicts at the grid pixels of the window_px² window around it (the
/// windowed FFT cannot tell where in its window the power lies, §4.1). `roi` defaults to src's data window.
bool predictWindowedBandwidth(OIIO::ImageBuf& dst, const OIIO::ImageBuf& src, const Lens& lens,
                              const FrequencyOptions& options, int window_px = 64, OIIO::ROI roi = {},
                              int nthreads = 0);

/// dst ← one channel "Y": log(1 + v/s) / log(1 + maxValue/s) of channel `channel` of src with s = maxValue ·
/// 10^−decades, clamped to [0, 1]: a grey preview of a map whose values span decades (Fig. 12(d)(e)). Images
/// tone-mapped with one maxValue and decades can be compared side by side.
bool logToneMap(OIIO::ImageBuf& dst, const OIIO::ImageBuf& src, int channel, double maxValue, double decades = 3.0,
                OIIO::ROI roi = {}, int nthreads = 0);

}  // namespace focus
