// Opaque in, opaque out. The layered processors spread each depth slab on its own and composite the slabs with
// `over`; where a slab's surface ends at a depth edge, the coverage the next slab gives must meet it exactly,
// and the in-fill that continues a surface under its neighbour is an estimate from nearby pixels. Where it
// falls short, a sliver of the output is left uncovered: a dark, semi-transparent outline that shows over any
// plate. A thin lens cannot make an opaque scene transparent, so wherever every sample that can reach an output
// pixel is opaque, the pixel is brought to full coverage by dividing its premultiplied channels by its alpha —
// the per-pixel normalisation of the focus processor's eq. 22, applied to the composite.
#pragma once
#include <cstdint>
#include <vector>

#include <OpenImageIO/imagebuf.h>

#include "defocus/fragments.h"  // kOpaqueAlpha

namespace focus::detail {

/// Per output pixel of `region` (row-major, util/roi_index.h): 1 where every pixel of src's data window within
/// `reach_px` input pixels of the `supersample`² input pixels it covers is opaque (its alpha — the first "A" or
/// "layer.A", as the samples take it — or for a deep pixel the alpha of its samples composited, at least
/// kOpaqueAlpha; a flat image without alpha is opaque where a channel of light — not one of `dataChannels` — is not zero, as toDeepSamples takes
/// it, and a deep one without alpha is not); 0 where any is not, or none lies within
/// reach. Within the display window a pixel outside the data window is empty; beyond the display window the frame's
/// edge pixels stand for what lies there (as the in-fill continues them).
std::vector<uint8_t> opaqueSupport(const OIIO::ImageBuf& src, int supersample, const OIIO::ROI& region, int reach_px,
                                   const DataChannels& dataChannels, int nthreads);

}  // namespace focus::detail
