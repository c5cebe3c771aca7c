// The occlusion-correct focus processor behind DefocusMethod::Layered (see defocus.h): tidy deep samples →
// fragments in depth slabs → in-fill of what the input lacks → each slab spread with its PSF tables → slabs
// composited front to back with `over`.
#pragma once
#include <OpenImageIO/imagebuf.h>

#include "focus/defocus.h"

namespace focus::detail {

/// defocus() with options.method Layered or Fft, after its checks of the request.
bool defocusLayered(OIIO::ImageBuf& dst, const OIIO::ImageBuf& src, const Lens& lens, const DefocusOptions& options,
                    OIIO::ROI roi, int nthreads);

}  // namespace focus::detail
