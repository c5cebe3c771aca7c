// The adaptive half of refocus() (Soler et al. 2009 §3.4): image samples by the estimator's density, lens samples
// per image sample by eq. 6, Gaussian reconstruction from a constant number of neighbours.
#pragma once
#include <OpenImageIO/imagebuf.h>

#include "refocus/deep_ray_march.h"
#include "focus/refocus.h"

namespace focus::detail {

/// out's pixels in `roi` (out: float, the marcher's channels, covering roi) ← deepSrc refocused adaptively;
/// stats gets the image samples and lens rays. False with out.errorfmt() when the frequency maps fail.
bool refocusAdaptive(OIIO::ImageBuf& out, const OIIO::ImageBuf& deepSrc, const DeepRayMarcher& marcher,
                     const Lens& lens, const RefocusOptions& options, OIIO::ROI roi, int nthreads,
                     RefocusStats& stats);

}  // namespace focus::detail
