// Where sharing samples between pixels would cost more than noise: the reconstruction tried on a proxy of the
// image first. The frequency maps' ρ = 4ξ² is Nyquist's density for 98 % of the power, which a sharp edge between
// large flat patches (a checker nearly in focus) holds below half a cycle per pixel; rebuilt from samples that
// sparse, the edge is lost, a bias no ray count takes back. A cheap defocus of the same deep image has the edge.
#pragma once
#include <functional>
#include <vector>

#include <Imath/ImathVec.h>
#include <OpenImageIO/imagebuf.h>

#include "refocus/importance_sampling.h"

namespace focus::detail {

/// The pixels of `roi` (full-image coordinates, row by row) where gaussianReconstruct (`neighbours`) from the
/// proxy's values at the pixels `samples` holds misses the proxy by a mean square over its channels above
/// tolerance(x, y). proxy: float pixels in memory, covering roi. Deterministic for any nthreads.
std::vector<Imath::V2i> missedByReconstruction(const OIIO::ImageBuf& proxy, const ImageSamples& samples,
                                               int neighbours, const std::function<double(int, int)>& tolerance,
                                               const OIIO::ROI& roi, int nthreads);

}  // namespace focus::detail
