// The hidden-surface processor's pinhole image (Potmesil & Chakravarty §3.1): RGBA, planar depth and surface id.
#include "focus/render.h"

#include "io/allocation.h"
#include "render/film.h"
#include "render/pinhole_rays.h"
#include "render/ray_trace.h"

namespace focus {

bool renderPinhole(OIIO::ImageBuf& dst, const Scene& scene, const PinholeOptions& options, OIIO::ROI roi,
                   int nthreads)
{
    detail::Film film;
    std::string why;
    if (!detail::setUpPinholeFilm(scene, options, roi, 6 * sizeof(float), film, &why)) {
        dst.errorfmt("renderPinhole: {}", why);
        return false;
    }
    OIIO::ImageBuf image(detail::filmSpec(scene, film, {"R", "G", "B", "A", "Z", "id"}));
    if (const std::string problem = detail::allocationProblem(image); !problem.empty()) {
        dst.errorfmt("renderPinhole: {}", problem);
        return false;
    }
    detail::RayCounter counter;
    const int rays = options.supersample * options.supersample;
    detail::renderPixels(film.roi, nthreads, counter, options.progress, [&](int x, int y, detail::TraceContext& context) {
        Imath::C3f colour(0.0f);
        double alpha = 0.0, nearest = INFINITY;
        int nearestShape = -1;
        for (int i = 0; i < rays; ++i) {
            const detail::RayRadiance r =
                detail::traceCameraRay(scene, detail::pinholeRay(film, options, x, y, i), context);
            colour += r.colour;
            alpha += r.alpha;
            if (r.nearestT < nearest) {
                nearest = r.nearestT;
                nearestShape = r.nearestShape;
            }
        }
        colour /= float(rays);
        const float pixel[6] = {colour.x, colour.y, colour.z, float(alpha / rays), float(nearest),
                                float(nearestShape + 1)};
        image.setpixel(x, y, pixel, 6);
    });
    counter.report(options.stats);
    dst = std::move(image);
    return true;
}

}  // namespace focus
