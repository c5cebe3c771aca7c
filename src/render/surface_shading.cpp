#include "render/surface_shading.h"

#include <algorithm>
#include <cmath>

#include "render/solid_texture.h"

namespace focus::detail {

namespace {

/// Fraction of the light that crosses `shadowRay` for t in (0, tMax).
float transmittance(const Scene& scene, const Ray& shadowRay, double tMax, ShadingContext& context)
{
    ++context.shadowRays;
    intersectScene(scene, shadowRay, 0.0, tMax, context.shadowHits);
    float passed = 1.0f;
    for (const SurfaceHit& h : context.shadowHits) {
        passed *= 1.0f - surfaceAlpha(scene, h);
        if (passed == 0.0f)
            break;
    }
    return passed;
}

/// Light arriving at `point` (facing normal `n`) from `light`, as the radiance of a white surface it lights.
Imath::C3f incidentLight(const Scene& scene, const SceneLight& light, const Imath::V3d& point, const Imath::V3d& n,
                         ShadingContext& context)
{
    const bool isPoint = light.kind == SceneLight::Kind::Point;
    // A point light's shadow ray ends at the light (t = 1); a directional light's never ends.
    const Ray shadowRay{point, isPoint ? light.position - point : light.direction};
    const double distance2 = shadowRay.direction.length2();
    const double cosine = n.dot(shadowRay.direction) / std::sqrt(distance2);
    if (!(cosine > 0.0))
        return Imath::C3f(0.0f);
    const double falloff = isPoint ? 1.0 / distance2 : 1.0;
    const double tMax = isPoint ? 1.0 : INFINITY;
    return light.intensity * float(cosine * falloff) * transmittance(scene, shadowRay, tMax, context);
}

}  // namespace

float surfaceAlpha(const Scene& scene, const SurfaceHit& hit)
{
    return scene.materials[size_t(scene.shapes[size_t(hit.shape)].material)].alpha;
}

Imath::C3f surfaceRadiance(const Scene& scene, const Ray& ray, const SurfaceHit& hit, ShadingContext& context)
{
    const SceneShape& shape = scene.shapes[size_t(hit.shape)];
    const SceneMaterial& material = scene.materials[size_t(shape.material)];
    const Imath::V3d point = ray.at(hit.t);
    const Imath::C3f albedo = evaluateTexture(material.albedo, shapeLocalPoint(shape, point));
    Imath::C3f radiance = material.emission;
    if (albedo == Imath::C3f(0.0f))
        return radiance;  // an emitter only: no shadow rays to spend
    const Imath::V3d n = hit.normal.dot(ray.direction) < 0.0 ? hit.normal : -hit.normal;
    // Shadow rays leave a hair above the surface so they do not meet it again; the offset scales with the
    // coordinates because their rounding does.
    const double scale = 1.0 + std::max({std::abs(point.x), std::abs(point.y), std::abs(point.z)});
    const Imath::V3d origin = point + n * (1e-9 * scale);
    Imath::C3f light = scene.ambient;
    for (const SceneLight& l : scene.lights)
        light += incidentLight(scene, l, origin, n, context);
    return radiance + albedo * light;
}

}  // namespace focus::detail
