// The focus processor: a linear space-variant scatter of every sample with its depth's PSF table, normalised
// per pixel (Potmesil & Chakravarty §3.2, eq. 22). ImageBufAlgo style: errors go to dst.errorfmt().
#pragma once
#include <functional>
#include <string>
#include <vector>

#include <OpenImageIO/imagebuf.h>

#include "focus/lens.h"
#include "focus/psf.h"
#include "focus/psf_bank.h"

namespace focus {

struct DefocusStats {
    int bankLevels = 0;                   ///< levels of the bank (the largest, with per-channel wavelengths)
    double bankSeconds = 0.0;             ///< building every bank (eqs. 23–24)
    double scatterSeconds = 0.0;          ///< the per-sample lookup and the scatter (eq. 22)
    double maxCocDiameter_px = 0.0;       ///< largest circle of confusion, in output pixels
    double maxNeighbourDifference = 0.0;  ///< largest L1 between neighbouring tables of any bank
    size_t bankBytes = 0;
    long long samples = 0;                ///< input samples spread
    long long skippedSamples = 0;         ///< input samples whose depth is not a positive finite number
};

struct DefocusOptions {
    PsfParams psf;
    /// The tables' ladder and interpolation; defocus() sets subpixelPhases to `supersample` and nthreads to its own.
    PsfBankOptions bank;
    /// Lommel only: per-colour-channel wavelengths (R, G, B order, e.g. 610/550/465 nm); empty = psf.wavelength_nm
    /// for every channel. Each wavelength has its own bank and its own eq. 22 denominator.
    std::vector<double> channelWavelengths_nm;
    /// Input samples per output pixel along each axis (the paper's 1025² samples → 512² pixels is ≈ 2).
    int supersample = 1;
    /// Depth channel name; empty = "Z", else "depth.Z".
    std::string depthChannel;
    /// true: eq. 22, divide the numerators by the common denominator. false: keep the numerators (flux-preserving).
    bool normalize = true;
    /// Called with the fraction done (0–1) from the calling thread; may be empty.
    std::function<void(float)> progress;
    DefocusStats* stats = nullptr;
};

/// Index of the depth channel of `spec`: `requested` when given, else "Z", else "depth.Z". −1 when none, with
/// a one-line reason in *error.
int findDepthChannel(const OIIO::ImageSpec& spec, const std::string& requested, std::string* error);

/// True for channels that are carried through unchanged rather than spread: depth (a last component Z, ZBack or
/// depth: "Z", "depth.Z") and ids ("id", "objectId", "object_id", "mask.ID", cryptomatte layers).
bool isDataChannel(const std::string& channelName);

/// Signed radius, in output pixels, of the circle of confusion of a sample at planar depth `sceneDepth` (in
/// lens.sceneUnits) of an input `inputWidth_px` wide (its full, display width) that holds `supersample` samples
/// per output pixel along each axis: the film pitch is sensor/inputWidth for the sample, and an output pixel
/// spans `supersample` input pixels. Negative in front of the focus plane; NaN when the depth is not a positive
/// finite number.
double sampleCocRadius_px(const Lens& lens, double sceneDepth, int inputWidth_px, int supersample);

/// dst ← src refocused through `lens`. Every channel but depth and ids (alpha included) is spread with the PSF
/// table of its sample's circle of confusion; depth and ids are passed through from the pinhole samples (each
/// output pixel takes the sample nearest its centre, the lower-left one of the central four when supersample is
/// even). Samples whose depth is not a positive finite number spread nothing. A pixel no sample reaches is 0.
/// With supersample = s the input is s× the output along each axis (its size and origin multiples of s) and
/// input sample ix lands at output x = (ix + 0.5)/s − 0.5. `roi` selects output pixels (all channels are
/// computed); an uninitialised dst gets the input's spec scaled by 1/s, in float. A circle of confusion wider
/// than the output's diagonal is refused (almost always depth in the wrong units).
/// Deterministic: the result does not depend on nthreads, bit for bit.
bool defocus(OIIO::ImageBuf& dst, const OIIO::ImageBuf& src, const Lens& lens, const DefocusOptions& options,
             OIIO::ROI roi = {}, int nthreads = 0);

}  // namespace focus
