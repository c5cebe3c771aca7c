#include "render/ray_intersect.h"

#include <algorithm>
#include <cmath>

namespace focus::detail {

namespace {

struct Interval {
    double tMin, tMax;
    bool contains(double t) const { return t > tMin && t < tMax; }
};

void addHit(std::vector<SurfaceHit>& hits, const Interval& range, double t, int shape, const Imath::V3d& normal)
{
    if (range.contains(t))
        hits.push_back({t, shape, normal});
}

void intersectSphere(const SceneShape& s, int index, const Ray& ray, const Interval& range,
                     std::vector<SurfaceHit>& hits)
{
    const Imath::V3d oc = ray.origin - s.centre;
    const double a = ray.direction.length2();
    const double b = oc.dot(ray.direction);
    const double c = oc.length2() - s.radius * s.radius;
    const double discriminant = b * b - a * c;
    if (discriminant < 0.0)
        return;
    // The root without cancellation first, the other from the product of the roots (c / a).
    const double q = -(b + std::copysign(std::sqrt(discriminant), b));
    double t0 = q / a, t1 = q != 0.0 ? c / q : t0;
    if (t0 > t1)
        std::swap(t0, t1);
    addHit(hits, range, t0, index, (ray.at(t0) - s.centre) / s.radius);
    if (t1 != t0)
        addHit(hits, range, t1, index, (ray.at(t1) - s.centre) / s.radius);
}

void intersectBox(const SceneShape& s, int index, const Ray& ray, const Interval& range,
                  std::vector<SurfaceHit>& hits)
{
    // Slabs in the box's frame; the rotation's transpose is its inverse.
    const Imath::M33d toLocal = s.toWorld.transposed();
    const Imath::V3d o = (ray.origin - s.centre) * toLocal, d = ray.direction * toLocal;
    double tEnter = -INFINITY, tExit = INFINITY;
    int enterAxis = 0, exitAxis = 0;
    for (int axis = 0; axis < 3; ++axis) {
        const double h = s.halfSize[axis];
        if (d[axis] == 0.0) {
            if (std::abs(o[axis]) > h)
                return;
            continue;
        }
        double near = (-h - o[axis]) / d[axis], far = (h - o[axis]) / d[axis];
        if (near > far)
            std::swap(near, far);
        if (near > tEnter) {
            tEnter = near;
            enterAxis = axis;
        }
        if (far < tExit) {
            tExit = far;
            exitAxis = axis;
        }
    }
    if (!(tEnter <= tExit))
        return;
    auto faceNormal = [&](int axis, double sign) {
        Imath::V3d n(0.0);
        n[axis] = sign;
        return n * s.toWorld;
    };
    addHit(hits, range, tEnter, index, faceNormal(enterAxis, d[enterAxis] > 0.0 ? -1.0 : 1.0));
    addHit(hits, range, tExit, index, faceNormal(exitAxis, d[exitAxis] > 0.0 ? 1.0 : -1.0));
}

void intersectPlane(const SceneShape& s, int index, const Ray& ray, const Interval& range,
                    std::vector<SurfaceHit>& hits)
{
    const double facing = s.normal.dot(ray.direction);
    if (facing != 0.0)
        addHit(hits, range, s.normal.dot(s.centre - ray.origin) / facing, index, s.normal);
}

}  // namespace

void intersectScene(const Scene& scene, const Ray& ray, double tMin, double tMax, std::vector<SurfaceHit>& hits)
{
    hits.clear();
    const Interval range{tMin, tMax};
    for (size_t i = 0; i < scene.shapes.size(); ++i) {
        const SceneShape& s = scene.shapes[i];
        switch (s.kind) {
        case SceneShape::Kind::Sphere: intersectSphere(s, int(i), ray, range, hits); break;
        case SceneShape::Kind::Box: intersectBox(s, int(i), ray, range, hits); break;
        case SceneShape::Kind::Plane: intersectPlane(s, int(i), ray, range, hits); break;
        }
    }
    std::sort(hits.begin(), hits.end(), [](const SurfaceHit& a, const SurfaceHit& b) { return a.t < b.t; });
}

Imath::V3d shapeLocalPoint(const SceneShape& shape, const Imath::V3d& worldPoint)
{
    return (worldPoint - shape.centre) * shape.toWorld.transposed();
}

}  // namespace focus::detail
