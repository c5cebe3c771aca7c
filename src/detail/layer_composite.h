// The layered focus processor's last step: each slab's fragments spread with their PSF tables, flux-preserving
// (the slab's alpha is the coverage its surfaces give each output pixel), and the spread slabs composited front
// to back with `over`, so a defocused foreground veils what is behind it and an in-focus one hides the blur of
// what is behind it.
#pragma once
#include <functional>
#include <vector>

#include "detail/fragments.h"
#include "detail/scatter.h"
#include "focus/psf_bank.h"

namespace focus::detail {

/// field's fragments' levels on every group's ladder and each slab's widest table.
void assignFragmentLevels(FragmentField& field, const std::vector<ChannelGroup>& groups, int nthreads);

struct LayerJob {
    const FragmentField* field = nullptr;
    const std::vector<ChannelGroup>* groups = nullptr;  ///< together they hold every fragment channel once
    OIIO::ROI region;  ///< output pixels, absolute output coordinates
    OutputPixels out;
    std::vector<int> outputChannel;  ///< per fragment channel, its channel in `out` (−1: not written)
    int unpremultiplied = -1;        ///< a fragment channel written divided by the main alpha (the coc average)
    std::function<void(float)> progress;  ///< called from the calling thread only
    int nthreads = 0;
};

/// job.out ← the slabs composited front to back, each spread layer L going under what is in front of it:
/// C ← C + (1 − A_C)·L per channel, with each channel's own alpha (AR for R when there is one). A layer whose
/// alpha exceeds 1 where its own surfaces overlap after spreading is scaled back to 1 first (eq. 22's
/// normalisation, within a slab). Channels of `out` not named in outputChannel are left as they are. The result
/// does not depend on nthreads, bit for bit.
void compositeLayers(const LayerJob& job);

}  // namespace focus::detail
