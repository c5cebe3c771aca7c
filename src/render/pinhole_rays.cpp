#include "render/pinhole_rays.h"

#include "util/sampling.h"

namespace focus::detail {

bool setUpPinholeFilm(const Scene& scene, const PinholeOptions& options, const OIIO::ROI& roi, double bytesPerPixel,
                      Film& film, std::string* error)
{
    if (options.supersample < 1 || options.supersample > 64) {
        *error = "supersample must lie in 1–64 (got " + std::to_string(options.supersample) + ")";
        return false;
    }
    return setUpFilm(scene, options.width, options.height, roi, bytesPerPixel, options.maxMemory_bytes, film, error);
}

Ray pinholeRay(const Film& film, const PinholeOptions& options, int x, int y, int i)
{
    const Imath::V2d offset = jitteredGrid(i, options.supersample, hashPixel(x, y, options.seed, 0));
    return film.worldRay(Imath::V3d(0.0), film.pinholeDirection(x + offset.x, y + offset.y));
}

}  // namespace focus::detail
