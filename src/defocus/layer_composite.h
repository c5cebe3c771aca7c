// The layered focus processor's last step: each slab's fragments spread with their PSF tables, flux-preserving
// (the slab's alpha is the coverage its surfaces give each output pixel), and the spread slabs composited front
// to back with `over`, so a defocused foreground veils what is behind it and an in-focus one hides the blur of
// what is behind it.
#pragma once
#include <algorithm>
#include <cstdint>
#include <functional>
#include <vector>

#include "defocus/fragments.h"
#include "defocus/scatter.h"
#include "focus/psf_bank.h"

namespace focus::detail {

/// The |CoC radii| of field's fragments (samples' and fills'), before their levels are assigned: what the banks
/// need to serve. Radii above maxRadius_px count as maxRadius_px.
CocRadiusSet fragmentRadii(const FragmentField& field, double maxRadius_px, int nthreads);

/// field's fragments' levels on every group's ladder and each slab's widest table.
void assignFragmentLevels(FragmentField& field, const std::vector<ChannelGroup>& groups, int nthreads);

struct LayerJob {
    FragmentField* field = nullptr;  ///< compositeLayersFft frees each slab's fragments once spread
    const std::vector<ChannelGroup>* groups = nullptr;  ///< together they hold every fragment channel once
    OIIO::ROI region;  ///< output pixels, absolute output coordinates
    OIIO::ROI window;  ///< the whole output (region lies within it): what tiles are anchored to
    OutputPixels out;
    std::vector<int> outputChannel;  ///< per fragment channel, its channel in `out` (−1: not written)
    int unpremultiplied = -1;        ///< a fragment channel written divided by the main alpha (the coc average)
    /// Per pixel of `region` (opacity.h's opaqueSupport): 1 where every sample that can reach it is opaque, so
    /// that finish() brings it to full coverage; nullptr: none is.
    const std::vector<uint8_t>* opaque = nullptr;
    std::function<void(float)> progress;  ///< called from the calling thread only
    int nthreads = 0;
};

/// Calls visit(i, ix, iy) for each fragment i of `slab` (input position ix, iy) whose output pixel lies within
/// `reach` output pixels of the band's rectangle, in row-major order.
template <class Visit>
void forEachFragmentNear(const FragmentField& f, const FragmentRows& slab, const Band& band, int reach, Visit&& visit)
{
    if (slab.size() == 0)
        return;
    const int s = f.supersample;
    const int iy0 = std::max(f.window.ybegin, (band.y0 - reach) * s);
    const int iy1 = std::min(f.window.yend, (band.y1 + reach) * s);
    const int ix0 = (band.x0 - reach) * s, ix1 = (band.x1 + reach) * s;
    for (int iy = iy0; iy < iy1; ++iy) {
        const size_t row = size_t(iy - f.window.ybegin);
        const auto begin = slab.x.begin() + slab.rowStart[row], end = slab.x.begin() + slab.rowStart[row + 1];
        for (auto it = std::lower_bound(begin, end, ix0); it != end && *it < ix1; ++it)
            visit(uint32_t(it - slab.x.begin()), *it, iy);
    }
}

/// Per fragment channel, its plane in a band laid out as GroupLayout(groups, false).
std::vector<int> planesOfChannels(const std::vector<ChannelGroup>& groups, const GroupLayout& layout, int channels);

/// The composite so far, held where it ends up: each fragment channel with an output channel accumulates in the
/// output's own pixels, the others (an alpha the input lacked) in planes of their own over the region — a
/// second frame of accumulators was a fifth of a 1080p run's memory.
class RunningComposite {
public:
    explicit RunningComposite(const LayerJob& job);

    /// Fragment channel c's running value at output pixel (x, y) of the region.
    float* at(int c, int x, int y) const
    {
        return base_[size_t(c)] + size_t(y - y0_) * rowStride_[size_t(c)] + size_t(x - x0_) * pixelStride_[size_t(c)];
    }
    /// Zeroes every running channel over `part` of the region (before its first layer).
    void clear(const OIIO::ROI& part) const;
    /// After `part`'s last layer: divides job.unpremultiplied by the main alpha, then brings each pixel that
    /// job.opaque marks to full coverage, its premultiplied channels divided by its alpha (opacity.h).
    void finish(const OIIO::ROI& part) const;

private:
    const LayerJob& job_;
    int x0_, y0_;
    std::vector<float> side_;
    std::vector<float*> base_;
    std::vector<size_t> pixelStride_, rowStride_;
};

/// running ← running over layer, pixel by pixel over the layer's rectangle, after scaling back any alpha of the
/// layer above 1. The layer's planes are those `plane` names.
void overLayer(const FragmentChannels& ch, const std::vector<int>& plane, const Band& layer,
               const RunningComposite& running);

/// job.out ← the slabs composited front to back, each spread layer L going under what is in front of it:
/// C ← C + (1 − A_C)·L per channel, with each channel's own alpha (AR for R when there is one). A layer whose
/// alpha exceeds 1 where its own surfaces overlap after spreading is scaled back to 1 first (eq. 22's
/// normalisation, within a slab). Channels of `out` not named in outputChannel are left as they are. The result
/// does not depend on nthreads, bit for bit.
void compositeLayers(const LayerJob& job);

}  // namespace focus::detail
