// The direct render of fog: the march's steps composited front to back along each ray, the reference a
// flattened volumeToDeep must reproduce.
#include "focus/volume.h"

#include "io/allocation.h"
#include "volume/fog_render.h"

namespace focus {

bool renderVolume(OIIO::ImageBuf& dst, const FogVolume& volume, const VolumeCamera& camera,
                  const VolumeOptions& options, OIIO::ROI roi, int nthreads)
{
    std::unique_ptr<detail::FogRender> render;
    std::string why;
    if (!detail::FogRender::prepare(volume, camera, options, roi, 4 * sizeof(float), nthreads, render, &why)) {
        dst.errorfmt("renderVolume: {}", why);
        return false;
    }
    OIIO::ImageBuf image(render->spec({"R", "G", "B", "A"}, false));
    if (const std::string problem = detail::allocationProblem(image); !problem.empty()) {
        dst.errorfmt("renderVolume: {}", problem);
        return false;
    }
    render->marchPixels(nthreads, options.progress, [&](int x, int y, const std::vector<detail::FogStep>& steps) {
        detail::ColourD colour(0.0);
        double transmittance = 1.0;
        for (const detail::FogStep& step : steps) {
            colour += step.colour * transmittance;
            transmittance *= 1.0 - step.alpha;
        }
        const float pixel[4] = {float(colour.x), float(colour.y), float(colour.z), float(1.0 - transmittance)};
        image.setpixel(x, y, pixel, 4);
        return true;
    });
    dst = std::move(image);
    return true;
}

}  // namespace focus
