// What the frequency estimator reads of its input, flat or deep alike (through toDeepSamples): per pixel the
// colour the pinhole image shows and the signed circle of confusion of its visible surface.
#pragma once
#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include <OpenImageIO/imagebuf.h>

#include "frequency/spectrum.h"
#include "focus/lens.h"
#include "focus/samples.h"

namespace focus::detail {

struct VisibleSurfaces {
    PixelPlanes colour;          ///< the colour channels, composited front to back (premultiplied)
    std::vector<double> depth;   ///< planar depth, lens units, of the sample that makes the pixel half opaque; +inf
    std::vector<double> coc_px;  ///< signed CoC diameter of that depth, pixels (finite, even at +inf)

    size_t index(int x, int y) const { return size_t(y) * colour.width + x; }
};

/// surfaces ← src's pixels (its data window). False with a one-line *error when src cannot be read as samples.
bool readVisibleSurfaces(const OIIO::ImageBuf& src, const Lens& lens, const SampleOptions& options,
                         VisibleSurfaces& surfaces, std::string* error, int nthreads);

/// Whether two surfaces move together across the aperture: their CoCs differ by at most a pixel, or an eighth
/// of the smaller one (the depth-slab rule of the layered defocus), so the lens sees no parallax between them.
/// Inline: the estimator asks it for every pixel of every window and disc.
inline bool sameLayer(double cocA_px, double cocB_px)
{
    return std::abs(cocA_px - cocB_px) <= std::max(1.0, 0.125 * std::min(std::abs(cocA_px), std::abs(cocB_px)));
}

}  // namespace focus::detail
