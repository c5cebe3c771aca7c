// The layered defocus's input: every deep sample as a fragment of its depth slab. Within a pixel and a slab the
// samples composite front to back, so a fragment's values are the sample's premultiplied values times the
// transmittance of the slab's samples in front of it (per alpha channel); across slabs the compositing waits
// until after the spread (`over`, after Porter & Duff). The pixels also record where their samples say nothing:
// behind an opaque sample, up to the next sample's slab (or to the end) — what in-filling may estimate.
#pragma once
#include <OpenImageIO/imagebuf.h>

#include <array>
#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "samples/sample_bands.h"
#include "defocus/scatter.h"
#include "defocus/slabs.h"
#include "util/uninitialised_vector.h"
#include "util/roi_index.h"

namespace focus::detail {

/// A sample's own alpha at or above this hides everything behind it: opaque up to float rounding.
constexpr float kOpaqueAlpha = 1.0f - 1e-5f;

/// Fragments row by row over the field's window, in increasing x within a row.
struct FragmentRows {
    std::vector<uint32_t> rowStart;   ///< window rows + 1 offsets into the arrays below (empty: no fragments)
    // Sized first, then written in parallel: uninitialised until written (uninitialised_vector.h).
    UninitialisedVector<int32_t> x;
    UninitialisedVector<float> radius_px;  ///< signed CoC radius, output pixels; released once the levels are assigned
    UninitialisedVector<float> values;     ///< FragmentField::channels per fragment
    /// Assigned once the banks exist (assignFragmentLevels): per fragment, per channel group, its table's level
    /// and, with linear interpolation only, the next level's weight; per fragment whether it lies in front of
    /// focus (negative radius).
    UninitialisedVector<int32_t> levels;
    UninitialisedVector<float> upperWeights;
    UninitialisedVector<uint8_t> inFront;

    size_t size() const { return x.size(); }
    /// Fragment i's level in group g of `groups`.
    SampleLevel level(size_t i, size_t g, size_t groups) const
    {
        return {levels[i * groups + g], upperWeights.empty() ? 0.0f : upperWeights[i * groups + g]};
    }
};

/// One slab's fragments: those of the samples and, apart, the in-filled estimates (merging the two would need a
/// second copy of a frame-wide slab's arrays while the first still exists).
struct SlabFragments {
    int slab = 0;
    FragmentRows own, fills;
    int maxTableRadius = 0;           ///< largest table any fragment spreads with
    double maxAbsRadius_px = 0.0;     ///< largest |radius| of the slab's fragments
    double minAbsRadius_px = 0.0;     ///< smallest |radius| of the samples' fragments (0 when it holds none)

    size_t size() const { return own.size() + fills.size(); }
    /// Frees both parts' storage.
    void release() { own = {}, fills = {}; }
    /// The samples' fragments, then the fills.
    std::array<const FragmentRows*, 2> parts() const { return {&own, &fills}; }
    std::array<FragmentRows*, 2> parts() { return {&own, &fills}; }
};

/// Slabs of the depths that no sample of a pixel covers: (after, before) exclusive; before = INT32_MAX for "to
/// the end".
struct UnknownSlabs {
    int32_t after, before;
};

/// A slab counts as seen at a pixel while at least this much of the pixel is uncovered in front of it: a
/// sliver of background beside an edge is one or two rays, too noisy to continue a surface from.
constexpr float kMostlySeen = 0.5f;

/// The values every fragment carries: the samples' colour and alpha channels, then the optional visualisation
/// channels (signed CoC diameter and in-focus matte, premultiplied by alpha like colour).
struct FragmentChannels {
    int colour = 0;             ///< the samples' colour and alpha channels
    bool coc = false, matte = false;
    std::vector<int> alphaOf;   ///< per fragment channel: the alpha channel that attenuates it (itself for alphas)
    int alpha = 0;              ///< the main alpha "A"

    int count() const { return colour + (coc ? 1 : 0) + (matte ? 1 : 0); }
};

struct FragmentField {
    OIIO::ROI window;         ///< input pixels fragments may occupy: samples and display window, padded
    OIIO::ROI samplesWindow;  ///< the samples' data window
    OIIO::ROI displayWindow;  ///< the input's display window
    int supersample = 1;
    FragmentChannels channels;
    std::vector<SlabFragments> slabs;  ///< front to back, consecutive slab numbers
    /// Per pixel of samplesWindow (row-major): the range in unknownSlabs that holds its unknown slabs, front to
    /// back, and the slab from which on less than kMostlySeen of it is uncovered in front (INT32_MAX: none).
    /// What the in-fill asks; released after it (releaseRecords).
    std::vector<uint32_t> unknownStart;
    UninitialisedVector<UnknownSlabs> unknownSlabs;
    std::vector<int32_t> hiddenBehind;
    long long fragments = 0, fills = 0;

    /// Whether slab `slab` is unknown at input pixel (x, y): outside the samples and the display window every
    /// slab is; inside the samples, the pixel's record says.
    bool unknown(int slab, int x, int y) const;
    /// Whether at least kMostlySeen of input pixel (x, y) is uncovered by its samples in front of slab `slab`
    /// (always outside the samples).
    bool mostlySeen(int slab, int x, int y) const;
    /// Frees the per-pixel records.
    void releaseRecords();

private:
    size_t samplePixel(int x, int y) const
    {
        return pixelIndex(samplesWindow, x, y);
    }
};

struct FragmentSettings {
    const DepthCoc* coc = nullptr;
    const SlabScale* slabs = nullptr;
    FragmentChannels channels;
    double depthOfFieldNear = 0.0, depthOfFieldFar = 0.0;  ///< scene units: the matte's in-focus depths
    int supersample = 1;
};

/// The |CoC radius| range of the samples' fronts and backs: the span the banks' ladders must cover.
struct RadiusRange {
    double min_px = 0.0, max_px = 0.0;
};

/// What the first pass over the samples finds: their circles, and how many fragments each (row, slab) and how
/// many unknown slabs each pixel will hold, so that the second writes them straight into storage allocated once.
struct FragmentCensus {
    RadiusRange radii;
    BandStats samples;
    std::vector<std::vector<std::pair<int32_t, uint32_t>>> rowSlabs;  ///< per samples row: (slab, fragments)
    std::vector<uint32_t> unknownCounts;                                ///< per samples pixel, from index 1
    std::vector<int32_t> hiddenBehind;                                  ///< as FragmentField's
};

/// census ← the first pass over `bands` (tidy deep samples from toDeepSamples: colour channels, then Z, ZBack).
/// False with `error` when the samples cannot be made.
bool countFragments(const SampleBands& bands, const FragmentSettings& settings, FragmentCensus& census,
                    int nthreads, std::string& error);

/// field ← the fragments of `bands`, counted by `census`, in slabs over the samples' and display window padded
/// by `padding` input pixels. Volume samples are first split where slabs meet (alpha 1 − (1 − α)^x inside,
/// OIIO's split). Deterministic for any nthreads. False with `error`.
bool buildFragments(const SampleBands& bands, const FragmentSettings& settings, FragmentCensus&& census,
                    int padding, FragmentField& field, int nthreads, std::string& error);

}  // namespace focus::detail
