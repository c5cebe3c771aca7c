// The fast layered composite behind DefocusMethod::Fft: the slabs, fragments and `over` of compositeLayers, but
// within a slab the fragments that spread wide are convolved with their PSF tables in the frequency domain, tile
// by tile — Potmesil & Chakravarty's closing suggestion (§5), possible because a slab's samples add without
// occluding one another. The cost of a slab then grows with the padded tile's area, not with each circle's.
#pragma once
#include "defocus/layer_composite.h"

namespace focus::detail {

/// compositeLayers()'s result, with each slab's fragments grouped by table. Tables `mergedLevels` or fewer
/// ladder steps apart share the middle one: a fragment is spread with a table at most mergedLevels steps from
/// its own, which differs from it by at most mergedLevels·ε in L1 (ε the bank's measured neighbour difference)
/// and in CoC radius by at most a factor (1 + ε/4)^mergedLevels (the ladder's widest step). A group is
/// convolved in the frequency domain (per output tile padded by the group's radius) where that is cheaper than
/// spreading its fragments one by one; the others spread as compositeLayers spreads them. Returns the number
/// of (slab, table) convolutions. A slab whose tables keep 24 cells of radius on cells of 2 to coarsestCell_px
/// output pixels a side convolves on the coarsest such cells where that costs less (the cells' splat, mean and
/// bilinear read-back blur a further ≈ 0.65 cell); 1 keeps every slab on the output's pixels. The result does not depend on nthreads, bit for bit. Each slab's fragments are
/// freed once it is spread, so that the background slab, spread last and widest, finds the front slabs' memory
/// free for its tiles and spectra: the field holds no fragments after.
int compositeLayersFft(const LayerJob& job, int mergedLevels, int coarsestCell_px);

}  // namespace focus::detail
