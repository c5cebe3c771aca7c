// The rays of a pinhole pixel, shared by the flat and the deep render so that a flattened deep pixel is built
// from exactly the rays of its flat twin.
#pragma once
#include <string>

#include "render/film.h"
#include "render/ray_intersect.h"
#include "focus/render.h"

namespace focus::detail {

/// setUpFilm for `options`' size and memory limit, pixels of `bytesPerPixel`, after checking its supersampling.
bool setUpPinholeFilm(const Scene& scene, const PinholeOptions& options, const OIIO::ROI& roi, double bytesPerPixel,
                      Film& film, std::string* error);

/// Ray i of the supersample² rays of pixel (x, y): from the pinhole through a point jittered in its stratum
/// (the pixel centre when supersample = 1), its camera-space direction scaled so that t is planar depth.
Ray pinholeRay(const Film& film, const PinholeOptions& options, int x, int y, int i);

}  // namespace focus::detail
