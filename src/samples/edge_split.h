// Anti-aliased edges of a flat image, split into the two surfaces they mix. A flat renderer gives an edge pixel
// one depth (the nearest, or the centre ray's) and the coverage-weighted mix of both colours, so a slab would
// spread the whole pixel with one circle of confusion. A deep render holds both sides instead (a partial near
// sample over the far one); this rebuilds that from the neighbours: the pixel's colour c is taken as
// w·f + (1 − w)·b with f and b the mean colours of its neighbours on either side of the depth step and
// w = (c − b)·(f − b) / |f − b|². The side that covers more keeps the residual, so compositing the two samples
// gives c back exactly: the split changes nothing at zero blur. An estimate, like any flat method's.
#pragma once
#include <OpenImageIO/imagebuf.h>

#include "defocus/slabs.h"

namespace focus::detail {

/// samples ← samples (toDeepSamples of a flat image: at most one point sample a pixel) with every opaque pixel
/// that has opaque 8-neighbours two or more slabs farther, and whose colour lies between its own side's and the
/// far side's mean colours, split into a partial near sample over an opaque far one at the far side's mean
/// depth. (Renderers give an edge pixel the nearest depth or the centre ray's, so a pixel is taken to lie on the
/// side its depth says, mixed only when nearer than its neighbours.) Only the pixels of `region` (default: all)
/// are split; the others are neighbours. Returns the number of pixels split. Deterministic for any nthreads.
long long splitMixedEdges(OIIO::ImageBuf& samples, const DepthCoc& coc, const SlabScale& slabs, int alphaChannel,
                          int nthreads, OIIO::ROI region = {});

}  // namespace focus::detail
