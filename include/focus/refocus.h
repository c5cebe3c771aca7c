// Refocusing a deep image by tracing thin-lens rays through it (layered-depth-image ray marching), with
// uniform stratified lens sampling or the adaptive image and lens sampling of Soler et al. 2009 (§3.4): image
// samples drawn by the estimator's density ρ (eq. 5), lens samples per image sample by eq. 6, Gaussian
// reconstruction from a constant number of neighbours (§3.4.3). ImageBufAlgo style: errors go to
// dst.errorfmt(), results never depend on nthreads.
#pragma once
#include <functional>

#include <OpenImageIO/imagebuf.h>

#include "focus/frequency.h"
#include "focus/lens.h"
#include "focus/non_finite.h"
#include "focus/samples.h"

namespace focus {

struct RefocusStats {
    long long image_samples = 0;  ///< radiance estimates: pixels (uniform) or importance-drawn points (adaptive)
    long long lens_rays = 0;      ///< thin-lens rays marched through the deep image
    double seconds = 0.0;         ///< wall time, the frequency maps included
    long long nonFiniteSamples = 0;  ///< samples (flat: pixels) with NaN or infinite colour, fixed by nonFinite
};

/// The most lens rays a uniform refocus of one frame traces (pixels × spp): hours of work, past which a
/// request is a mistake rather than a render.
constexpr double kMostLensRays = 1e10;

struct RefocusOptions {
    /// false: every pixel integrates `spp` stratified film-and-lens samples. true: §3.4's adaptive sampling.
    bool adaptive = false;
    int spp = 64;
    /// Adaptive: the estimator's settings; `frequency.quality` is k of eq. 6, `maxLensSamples` its N_l. A quarter
    /// of the maps' frequency samples per spectrum (256): the maps only guide where the rays go, and the pilot
    /// rays measure the variance again; refocus_bench finds the same rays at equal error with 256 as with 1024,
    /// the maps in about half the time.
    FrequencyOptions frequency = [] {
        FrequencyOptions guide;
        guide.spectrumSamples = 256;
        return guide;
    }();
    /// Adaptive: the reconstruction's constant number of neighbours (§3.4.3).
    int neighbours = 8;
    /// Adaptive: the least image-sample density, per square pixel, wherever ρ is lower. Below 1, pixels without
    /// a sample of their own are rebuilt from their neighbours' (gaussian_splat.h), rays shared between pixels;
    /// 1 keeps every pixel an unbiased estimate of its own. Sparser than a quarter, the shared samples' noise and
    /// the fits' bias cost more than the rays saved (refocus_bench: potmesil k=1000 2.4× at 0.1, 3.5× at 0.25).
    double minDensity = 0.25;
    /// Adaptive: ρ is scaled by this (0–1) before minDensity floors it, so that more pixels are rebuilt from their
    /// neighbours' samples and the reconstruction check alone says where that would show; each pixel that draws
    /// samples still draws at least ⌊ρ⌋ (the strata its area's texture asks for). The maps' ρ is conservative
    /// (its ξ ~3.6× the measured one at the median on potmesil): refocus_bench at 0.1, k=1000: Weta 10.1× fewer
    /// rays than uniform (6.8× at 1), potmesil 4.5× (3.5×), but edges 1.5× (2.1×), whose sharp checker seen
    /// through a blurred glass pane the check is blind to.
    double densityScale = 1.0;
    /// Adaptive, minDensity < 1: a pixel whose reconstruction from the drawn samples would miss a defocused proxy
    /// of the result by more than its estimate's predicted noise draws a sample of its own (reconstruction_check.h).
    bool checkReconstruction = true;
    /// Adaptive: the most rays a pixel traces before the variance they measure re-decides eq. 6's n (refine).
    int pilotRays = 16;
    /// Adaptive: true (default) refines n by the pilot rays' measured variance; false traces the predicted n.
    bool refine = true;
    /// Half-thickness of a point sample relative to its depth; ≤ 0: 0.5·tan 75° / f_px (see refocus()).
    double depthTolerance = 0.0;
    uint32_t seed = 0;
    SampleOptions samples;  ///< how the input's depth is read (a flat input is one point sample per pixel)
    /// Samples whose colour holds NaN or infinity, which one ray would carry into its pixel and the frequency
    /// maps into every pixel near it: dropped (their depth made unusable) or clamped, as defocus() sees them
    /// (non_finite.h); RefocusStats::nonFiniteSamples counts them.
    NonFinitePolicy nonFinite = NonFinitePolicy::Drop;
    /// Called with the share of the rays traced (0–1), by one thread at a time, the last call with 1; may be empty.
    std::function<void(float)> progress;
    RefocusStats* stats = nullptr;
};

/// dst ← deepSrc seen through `lens`: for a film point p and a lens point l on the unit disc, the thin-lens ray
/// through the point of the focus plane that p sees projects into the pinhole image as the segment
/// p + l·r(z), r the signed CoC radius (sampleCocRadius_px) at depth z, from the nearest sample's depth to the
/// farthest. The ray marches that segment pixel by pixel (a 2-D DDA); in each pixel it meets the samples whose
/// depth range overlaps the depths the ray spans there, composited front to back with `over` until opaque:
/// a volume sample [Z, ZBack) by the share of it crossed (alpha 1 − (1 − α)^share), a point sample when its
/// depth ± depthTolerance·Z overlaps. The tolerance is the depth a surface patch one pixel wide spans when seen
/// at up to 75° from the view direction (±½ px · tan 75° / f_px, f_px the focal length in pixels): without it a
/// ray crossing a sloped surface can pass between the depths of two neighbouring pixels. Nothing is guessed:
/// what the deep image holds is all the ray sees.
///
/// First the samples with NaN or infinite colour are dropped or clamped (options.nonFinite). Uniform: at most
/// kMostLensRays rays (pixels × spp), spp at most 1048576. Each output pixel is the mean of `spp` rays from correlated multi-jittered film points in the pixel
/// and lens points on the disc. Adaptive: the frequency maps of deepSrc (frequencyMaps) give ρ, σ² and n per
/// pixel; pixels draw max(densityScale·ρ, minDensity) image samples by a hierarchical (Bayer-ordered) threshold,
/// those drawing any at least ⌊ρ⌋; a pixel's m samples are its value's estimate, m·⌈n/m⌉ rays over its area and
/// the lens (the box its reference value integrates), of which at most pilotRays are traced first and, with
/// `refine`, the variance they measure (no less than σ²/16) sets n by eq. 6 once more; with checkReconstruction,
/// pixels whose reconstruction would miss a defocus() of deepSrc by more than σ²/n draw their own sample first.
/// Each pixel is then rebuilt from its `neighbours` nearest estimates: their Gaussian-weighted mean where they are
/// dense (σ 0.2–0.7 of their spacing: a pixel with its own keeps it), a Gaussian-weighted quadratic fit over twice
/// as many where sparse.
///
/// Output: the colour and alpha channels of deepSrc (all but Z and ZBack), premultiplied, float, covering `roi`
/// (default: deepSrc's display window), its display window and metadata deepSrc's.
bool refocus(OIIO::ImageBuf& dst, const OIIO::ImageBuf& deepSrc, const Lens& lens, const RefocusOptions& options,
             OIIO::ROI roi = {}, int nthreads = 0);

}  // namespace focus
