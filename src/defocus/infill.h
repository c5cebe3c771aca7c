// In-fill of what the samples do not hold: a slab's surfaces continued, from neighbouring pixels, into pixels
// where that slab is unknown (behind an opaque sample, and outside the frame). It is an estimate — image-based
// methods lack the visibility information (Soler et al. 2009, §4.4) — but the right one for what it is for:
// when a foreground blurs, the background its edge hid shows through; when a surface crosses from one slab into
// the next, the far part continues under the near one so that their `over` leaves no seam; and a frame edge
// gets the light the world just outside would give it. Where the samples are complete (deep passes rendered
// separately and merged) nothing is unknown and nothing is filled.
#pragma once
#include "defocus/fragments.h"

namespace focus::detail {

/// Gives every slab of `field` its in-filled fragments (SlabFragments::fills): onion-peeling from the pixels where
/// the slab is known and was mostly seen (holding fragments, or known to hold none, with at least half the pixel
/// uncovered in front: a sliver of background beside an edge is one or two rays, too noisy to continue a surface
/// from), each pixel of a ring taking the mean of the pixels known before it within the slab's own CoC radius (at
/// least its 8-neighbours, at most 4 output pixels away; the known-empty ones count as zero), for as many rings as
/// its spread can reveal: the widest circle in front of the slab plus the slab's own, in input pixels. Unknown
/// pixels receive the estimate as a fragment; the thinly seen ones keep their own fragments and only pass the
/// estimate on. Deterministic for any nthreads. Releases the field's per-pixel records once the last slab has read
/// them, and with releaseFreedMemory hands the freed heap back to the kernel (util/heap.h).
/// A slab whose samples' CoC radii all keep 8 cells of radius on cells of 2 to coarsestCell_px output pixels a
/// side has its fills merged per such cell (the coarsest): one fill at the centroid of the cell's filled pixels
/// with their summed values and alpha-weighted radius, which its spread cannot tell from theirs.
void inFill(FragmentField& field, int coarsestCell_px, int nthreads, bool releaseFreedMemory);

}  // namespace focus::detail
