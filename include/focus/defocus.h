// The focus processor: every sample spread with the PSF table of its depth's circle of confusion (Potmesil &
// Chakravarty §3.2). Two ways to put the spread samples together: eq. 22's normalised sum (the paper's, blind to
// occlusion), and depth-slab layers composited front to back with `over`, which keeps occlusion and uses what
// deep images hold behind the visible surface. ImageBufAlgo style: errors go to dst.errorfmt().
#pragma once
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include <OpenImageIO/imagebuf.h>

#include "focus/data_channels.h"
#include "focus/depth.h"
#include "focus/lens.h"
#include "focus/non_finite.h"
#include "focus/psf.h"
#include "focus/psf_bank.h"

namespace focus {

enum class DefocusMethod {
    /// Samples sorted into slabs of similar circle of confusion; each slab spreads flux-preserving (every sample
    /// scattered with its table: the reference, its cost grows with the circles' area) and the slabs composite
    /// front to back with `over`. Deep and flat input; where the input lacks the surfaces a blur
    /// uncovers (flat images, deep renders that stop at the first opaque surface), they are in-filled from
    /// neighbouring pixels of the same slab: an estimate.
    Layered,
    /// Eq. 22: Σ h·f / Σ h per pixel, every sample of a flat image. Exact for a single depth plane; at
    /// silhouettes a blurred foreground stays hard-edged and a blurred background bleeds over a sharp one.
    Potmesil,
    /// Layered's slabs, fragments and compositing, but within each slab the fragments that spread wide are
    /// convolved with their PSF tables in the frequency domain, tile by tile (Potmesil & Chakravarty §5), so the
    /// cost barely grows with the circles of confusion. Fragments of one slab whose tables are at most
    /// fftMergedLevels ladder steps apart share one table; otherwise equal to Layered up to float rounding.
    /// The default: within 1e-3 RMSE (over the mean) of Layered on the bench and test frames.
    Fft,
};

/// "layered", "potmesil", "fft"; nullopt otherwise.
std::optional<DefocusMethod> parseDefocusMethod(const std::string& name);
const char* defocusMethodName(DefocusMethod method);  ///< the name parseDefocusMethod takes

/// The transform method=fft runs on, for --version: "FFTW 3.3.10 (GPL-2+: …)" where the build found FFTW, else
/// "built-in" (the project's own, under its licence).
const char* fftEngineDescription();

struct DefocusStats {
    int bankLevels = 0;                   ///< levels of the bank (the largest, with per-channel wavelengths)
    double bankSeconds = 0.0;             ///< building every bank (eqs. 23–24)
    double scatterSeconds = 0.0;          ///< the per-sample lookup and the scatter (eq. 22)
    double maxCocDiameter_px = 0.0;       ///< largest circle of confusion, in output pixels
    double maxNeighbourDifference = 0.0;  ///< largest L1 between neighbouring tables of any bank
    size_t bankBytes = 0;
    long long samples = 0;                ///< input samples spread
    long long skippedSamples = 0;         ///< input samples whose depth is not a positive finite number
    long long nonFiniteSamples = 0;       ///< input samples with NaN/Inf colour, handled by options.nonFinite
    // Layered only:
    int slabs = 0;                        ///< depth slabs holding fragments
    long long fragments = 0;              ///< samples after volume samples were cut where slabs meet
    long long filledFragments = 0;        ///< in-filled estimates of surfaces the input does not hold
    long long splitEdges = 0;             ///< anti-aliased edge pixels of a flat input split into two samples
    double sampleSeconds = 0.0;           ///< reading the input into tidy deep samples
    double fragmentSeconds = 0.0;         ///< sorting the samples into slabs
    double inFillSeconds = 0.0;
    int fftKernels = 0;                   ///< Fft only: (slab, table) pairs convolved in the frequency domain
    /// What was refocused by what: per layer of the input (one, named "", unless it is a multi-layer image),
    /// its depth channel and the channels it spread.
    struct Layer {
        std::string name;
        std::string depthChannel;
        std::vector<std::string> spread;
    };
    std::vector<Layer> layers;
};

struct DefocusOptions {
    DefocusMethod method = DefocusMethod::Fft;
    PsfParams psf;
    /// The tables' ladder and interpolation; defocus() sets subpixelPhases to `supersample` and nthreads to its own.
    PsfBankOptions bank;
    /// psf.aspect is the kernel's own (anamorphic bokeh); defocus() divides it by the input's pixel aspect ratio
    /// (camera.h's pixelAspectRatio), since on non-square pixels a circle on the film spans fewer pixels across
    /// than down.
    /// Lommel only: per-colour-channel wavelengths (R, G, B order, e.g. 610/550/465 nm); empty = psf.wavelength_nm
    /// for every channel. Each wavelength has its own bank and its own eq. 22 denominator.
    std::vector<double> channelWavelengths_nm;
    /// Input samples per output pixel along each axis (the paper's 1025² samples → 512² pixels is ≈ 2).
    int supersample = 1;
    /// Depth channel name of a flat input; empty = "Z", else "depth.Z", else the first "*.Z" — or, in a
    /// multi-layer image (two or more layers with a depth of their own, samples/layers.h), each layer's own.
    std::string depthChannel;
    /// A multi-layer flat input: refocus this layer alone (the output holds its channels only); empty = every
    /// layer by its own depth, refused when a channel belongs to no layer with a depth.
    std::string layer;
    /// How the input stores depth (flat and deep); the processors see planar depth in the lens's units.
    DepthInterpretation depth;
    /// The channels carried through rather than spread (data_channels.h): the table's, or a list of one's own.
    DataChannels data;
    /// Layered and Fft: the slabs' width in CoC radius near focus (px), and relative to the radius far from it.
    double slabWidth_px = 1.0;
    double slabRelativeWidth = 0.125;
    /// Fft only: within a slab, fragments whose tables are at most this many ladder steps apart share the
    /// middle table, so each spreads with a table within fftMergedLevels·ε of its own in L1 (ε: the bank's
    /// maxNeighbourDifference) and within a factor (1 + ε/4)^fftMergedLevels of its CoC radius. 0 (the
    /// default) = every fragment its own table, as Layered: more convolutions where depth varies continuously,
    /// but never more costly than the scatter (each table takes the cheaper way); 1 already exceeds 1e-3 RMSE
    /// against Layered on the bench's blades frame at 64 px.
    int fftMergedLevels = 0;
    /// Layered and Fft: the widest cell, px a side (1, 2, 4, 8 or 16), that a slab of wide blur works on. A
    /// spread of CoC radius r leaves little finer than about 1/r cycles a pixel, so a slab whose radii keep 8
    /// cells of radius has its in-filled estimates merged per cell (one fragment at their centroid), and with
    /// Fft one whose tables keep 24 cells of radius convolves on them where that costs less (the cells' splat,
    /// mean and bilinear read-back blur a further ≈ 0.65 cell, under 3 % of the radius). 1 = every slab on the
    /// output's own pixels.
    int coarsestCell_px = 16;
    /// Layered and Fft: estimate what the input lacks from neighbouring pixels (false: leave it empty): surfaces
    /// hidden behind opaque samples and outside the frame, and, for flat input, the far side of anti-aliased
    /// edge pixels (split into a partial near sample over the far one).
    bool inFill = true;
    /// Layered only: add a channel "coc", the signed CoC diameter (px, negative in front of focus) of what each
    /// output pixel shows (alpha-weighted), and "focus", the coverage of the pixel by surfaces within the lens's
    /// depth of field (depthOfField()), premultiplied like colour.
    bool cocChannel = false;
    bool focusMatte = false;
    /// true: eq. 22, divide the numerators by the common denominator. false: keep the numerators (flux-preserving).
    bool normalize = true;
    /// Samples with NaN or infinite colour (non_finite.h): dropped (the default: they spread nothing) or clamped,
    /// and counted in stats.nonFiniteSamples. A dropped sample counts among the skipped ones too.
    NonFinitePolicy nonFinite = NonFinitePolicy::Drop;
    /// Layered and Fft: between passes, hand the heap's freed memory back to the kernel (glibc's malloc_trim), so
    /// that what one pass freed is not resident under the next one's peak. Process-wide, hence off by default: a
    /// tool that owns its process sets it (focustool does), a host application decides for itself.
    bool releaseFreedMemory = false;
    /// Called with the fraction done (0–1) from the calling thread; may be empty.
    std::function<void(float)> progress;
    DefocusStats* stats = nullptr;
};

/// Index of the depth channel of `spec`: `requested` when given, else "Z", else "depth.Z", else the first
/// channel named "*.Z". −1 when none, with a one-line reason in *error.
int findDepthChannel(const OIIO::ImageSpec& spec, const std::string& requested, std::string* error);

/// Signed radius, in output pixels, of the circle of confusion of a sample at planar depth `sceneDepth` (in
/// lens.sceneUnits) of an input `inputWidth_px` wide (its full, display width) that holds `supersample` samples
/// per output pixel along each axis: the film pitch is sensor/inputWidth for the sample, and an output pixel
/// spans `supersample` input pixels. Negative in front of the focus plane; NaN when the depth is not a positive
/// finite number.
double sampleCocRadius_px(const Lens& lens, double sceneDepth, int inputWidth_px, int supersample);

/// dst ← src refocused through `lens`, by options.method.
///
/// Potmesil (flat src only): every channel but depth and ids (alpha included) is spread with the PSF table of
/// its sample's circle of confusion and normalised per pixel (eq. 22); depth and ids are passed through from the
/// pinhole samples (each output pixel takes the sample nearest its centre, the lower-left one of the central four
/// when supersample is even). Samples whose depth is not a positive finite number spread nothing. A pixel no
/// sample reaches is 0. The output covers src's data window.
///
/// Fft: Layered's result, each slab's wide tables applied by convolution (see DefocusMethod::Fft).
///
/// Layered (flat or deep src): src becomes tidy deep samples (toDeepSamples; a flat pixel is one sample, a flat
/// image without alpha is opaque); each sample belongs to the slab of its CoC radius and spreads there, weighted
/// by the transmittance of the pixel's samples in front of it within the slab; the spread slabs composite front
/// to back with `over` (each colour channel under its own alpha, AR for R when there is one). With inFill, the
/// slabs continue from neighbouring pixels under opaque samples that end a pixel's list and outside the frame.
/// The output covers src's display window (blur reaches past the data window) with premultiplied colour and
/// alpha: for flat src its channels, data channels passed through as above (+inf depth, 0 ids outside the data
/// window); for deep src its colour and alpha channels; then coc and focus when asked. +inf depth is infinitely
/// far (the CoC of infinity).
///
/// With supersample = s the input is s× the output along each axis (its size and origin multiples of s) and
/// input sample ix lands at output x = (ix + 0.5)/s − 0.5. `roi` selects output pixels (all channels are
/// computed); an uninitialised dst gets the output spec, in float. A circle of confusion wider than the output's
/// diagonal is refused (almost always depth in the wrong units). Deterministic: the result does not depend on
/// nthreads, bit for bit.
bool defocus(OIIO::ImageBuf& dst, const OIIO::ImageBuf& src, const Lens& lens, const DefocusOptions& options,
             OIIO::ROI roi = {}, int nthreads = 0);

}  // namespace focus
