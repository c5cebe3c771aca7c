// The light a surface sends back along a ray: emission, ambient light and Lambert reflection of the point and
// directional lights, each dimmed by what lies between (opaque surfaces block, semi-transparent ones filter by
// 1 − alpha). Whitted's model (§3.1) without the reflected and refracted rays.
#pragma once
#include <vector>

#include <Imath/ImathColor.h>

#include "render/ray_intersect.h"
#include "focus/scene.h"

namespace focus::detail {

/// Scratch space and counters of one thread's shading.
struct ShadingContext {
    std::vector<SurfaceHit> shadowHits;
    long long shadowRays = 0;
};

/// Radiance leaving the surface of `hit` towards the origin of `ray` (not weighted by the surface's alpha).
/// Surfaces are two-sided: the normal is turned to face the ray.
Imath::C3f surfaceRadiance(const Scene& scene, const Ray& ray, const SurfaceHit& hit, ShadingContext& context);

/// The alpha (coverage) of the hit surface's material.
float surfaceAlpha(const Scene& scene, const SurfaceHit& hit);

}  // namespace focus::detail
