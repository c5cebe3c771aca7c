// Image reconstruction from scattered samples (Soler et al. 2009 §3.4.3): each pixel is a Gaussian-weighted mean
// of a constant number of its nearest samples, so the kernel's radius follows the local sample density.
#pragma once
#include <vector>

#include <Imath/ImathVec.h>
#include <OpenImageIO/imagebuf.h>

namespace focus::detail {

/// dst's pixels in `roi` ← at each pixel centre (x + ½, y + ½), Σ g·v / Σ g over its `neighbours` nearest
/// samples (positions in pixel units of the full image; values: dst's nchannels per sample), g = exp(−d²/2σ²),
/// σ 0.2–0.7 of the local spacing 1/√ρ (wider where sparser), ρ = K/(π r²) the density of the K nearest within
/// r. dst must already have float channels covering roi. Deterministic for any nthreads; zero where there is
/// no sample at all.
void gaussianReconstruct(OIIO::ImageBuf& dst, const std::vector<Imath::V2d>& positions,
                         const std::vector<float>& values, int neighbours, OIIO::ROI roi, int nthreads);

}  // namespace focus::detail
