// Following a ray front to back through the surfaces it crosses, and the per-thread bookkeeping every render
// shares: scratch space, ray counts and the parallel loop over pixels.
#pragma once
#include <atomic>
#include <cmath>
#include <vector>

#include <OpenImageIO/imagebufalgo_util.h>
#include <OpenImageIO/timer.h>

#include "render/ray_intersect.h"
#include "render/surface_shading.h"
#include "util/progress.h"
#include "focus/render.h"
#include "focus/scene.h"

namespace focus::detail {

/// One thread's scratch space and counters.
struct TraceContext {
    std::vector<SurfaceHit> hits;
    ShadingContext shading;
    long long cameraRays = 0;
};

/// Which surfaces in front of a hit dim it.
enum class Occlusion {
    ByEverything,    ///< what the ray sees: all surfaces in front
    ByOwnShapeOnly,  ///< a shape rendered alone: only the same shape's surfaces in front
};

/// Calls visit(hit, ordinal, coverage) for each of `hits` (sorted by t) front to back that light from it still
/// reaches the ray's origin: coverage = its alpha × the transmittance (1 − alpha) of the hits in front that
/// occlude it; ordinal = how many hits of the same shape lie in front (0: where the ray enters it).
template <class Visit>
void forEachVisibleHit(const Scene& scene, const std::vector<SurfaceHit>& hits, Occlusion occlusion, Visit&& visit)
{
    for (size_t i = 0; i < hits.size(); ++i) {
        double transmitted = 1.0;
        int ordinal = 0;
        for (size_t j = 0; j < i; ++j) {
            const bool sameShape = hits[j].shape == hits[i].shape;
            ordinal += sameShape ? 1 : 0;
            if (sameShape || occlusion == Occlusion::ByEverything)
                transmitted *= 1.0 - surfaceAlpha(scene, hits[j]);
        }
        if (transmitted == 0.0 && occlusion == Occlusion::ByEverything)
            return;  // the ray is opaque: nothing behind can be seen
        if (transmitted > 0.0)
            visit(hits[i], ordinal, transmitted * surfaceAlpha(scene, hits[i]));
    }
}

/// What a camera ray brings back: premultiplied colour and alpha, and its nearest surface.
struct RayRadiance {
    Imath::C3f colour{0.0f};
    double alpha = 0.0;
    double nearestT = INFINITY;  ///< planar depth when the ray's camera-space direction has z = 1
    int nearestShape = -1;
};

/// Traces a camera ray through everything it sees, compositing the surfaces front to back.
RayRadiance traceCameraRay(const Scene& scene, const Ray& ray, TraceContext& context);

/// Sums the rays of many threads into a RenderStats, with the wall time since it was made.
class RayCounter {
public:
    void add(const TraceContext& context);
    void report(RenderStats* stats) const;

private:
    std::atomic<long long> cameraRays_{0};
    std::atomic<long long> shadowRays_{0};
    OIIO::Timer timer_;
};

/// Calls pixel(x, y, context) for every pixel of `roi` on up to `nthreads` threads, in small tiles so that
/// costly and cheap regions spread evenly; each tile has its own TraceContext, counted into `counter`, and its
/// pixels into `progress` (may be empty).
template <class PixelFn>
void renderPixels(OIIO::ROI roi, int nthreads, RayCounter& counter, const std::function<void(float)>& progress,
                  PixelFn&& pixel)
{
    const OIIO::paropt tiles(nthreads, OIIO::paropt::SplitDir::Tile, 1024);  // 8×8-pixel tiles
    Progress done(progress, int64_t(roi.npixels()));
    OIIO::ImageBufAlgo::parallel_image(roi, tiles, [&](OIIO::ROI tile) {
        TraceContext context;
        for (int y = tile.ybegin; y < tile.yend; ++y)
            for (int x = tile.xbegin; x < tile.xend; ++x)
                pixel(x, y, context);
        counter.add(context);
        done.add(int64_t(tile.npixels()));
    });
}

}  // namespace focus::detail
