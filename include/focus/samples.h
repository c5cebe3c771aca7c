// The per-pixel sample lists the occlusion-correct defocus works on: an OIIO deep image, float, tidy in
// OpenEXR's sense ("Interpreting OpenEXR Deep Pixels": sorted front to back, volume samples split where others
// begin or end, coincident ones merged), with planar depth in the lens's scene units. A flat image with depth is
// the case of one point sample per pixel, so flat and deep inputs take one code path.
#pragma once
#include <string>

#include <OpenImageIO/deepdata.h>
#include <OpenImageIO/imagebuf.h>

#include "focus/data_channels.h"
#include "focus/depth.h"
#include "focus/lens.h"

namespace focus {

struct SampleOptions {
    /// Flat input: its depth channel (empty = "Z", then "depth.Z", then the first "*.Z", as findDepthChannel).
    /// Deep input: its Z and ZBack channels are always the depth.
    std::string depthChannel;
    DepthInterpretation depth;
    DataChannels data;  ///< the channels left out of the samples (beside depth)
};

struct SampleStats {
    long long samples = 0;  ///< samples kept
    long long skipped = 0;  ///< samples (flat: pixels) whose depth is not a positive number or +inf
};

/// dst ← src's samples, deep and float. Channels: src's colour and alpha channels in src's order (all but depth
/// and the isDataChannel ones), then, when src has no alpha (A or layer.A), "A": the mean of AR, AG, AB when it
/// has those, else 1 (opaque); then "Z" and "ZBack" — planar depth in
/// lens.sceneUnits after `options.depth`; a missing ZBack is Z (point samples). Flat src: one point sample per
/// pixel whose channels are not all zero (pixels with nothing in them hold no sample). Deep src: every pixel
/// made tidy (split, sorted by Z then ZBack, merged; volume samples keep alpha 1 − (1 − α)^x inside). Samples
/// with unusable depth (NaN, ≤ 0) are dropped and counted; +inf is kept (infinitely far). The display window
/// and header are src's; the spec's alpha_channel names the main alpha. `roi` selects pixels (default: src's
/// data window). Deterministic for any nthreads.
bool toDeepSamples(OIIO::ImageBuf& dst, const OIIO::ImageBuf& src, const Lens& lens, const SampleOptions& options,
                   SampleStats* stats = nullptr, OIIO::ROI roi = {}, int nthreads = 0);

/// Makes one pixel of `deep` tidy: split every volume sample at every other sample's Z and ZBack, sort by Z
/// then ZBack, merge samples with identical ranges (OIIO's split and merge_overlaps keep OpenEXR's rules).
void tidyDeepPixel(OIIO::DeepData& deep, int64_t pixel);

}  // namespace focus
