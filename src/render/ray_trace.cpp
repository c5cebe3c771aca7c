#include "render/ray_trace.h"

namespace focus::detail {

RayRadiance traceCameraRay(const Scene& scene, const Ray& ray, TraceContext& context)
{
    ++context.cameraRays;
    intersectScene(scene, ray, 0.0, INFINITY, context.hits);
    RayRadiance result;
    forEachVisibleHit(scene, context.hits, Occlusion::ByEverything,
                      [&](const SurfaceHit& hit, int, double coverage) {
                          if (result.nearestShape < 0) {
                              result.nearestT = hit.t;
                              result.nearestShape = hit.shape;
                          }
                          result.colour += surfaceRadiance(scene, ray, hit, context.shading) * float(coverage);
                          result.alpha += coverage;
                      });
    return result;
}

void RayCounter::add(const TraceContext& context)
{
    cameraRays_ += context.cameraRays;
    shadowRays_ += context.shading.shadowRays;
}

void RayCounter::report(RenderStats* stats) const
{
    if (!stats)
        return;
    stats->cameraRays = cameraRays_;
    stats->shadowRays = shadowRays_;
    stats->seconds = timer_();
}

}  // namespace focus::detail
