// Rays against the scene's shapes. Every crossing is kept, not just the nearest: deep pixels, semi-transparent
// surfaces and shadow rays through them all need the surfaces behind the first.
#pragma once
#include <vector>

#include <Imath/ImathVec.h>

#include "focus/scene.h"

namespace focus::detail {

/// origin + t·direction; the direction need not be unit length (camera rays scale it so that t is planar depth).
struct Ray {
    Imath::V3d origin;
    Imath::V3d direction;
    Imath::V3d at(double t) const { return origin + direction * t; }
};

struct SurfaceHit {
    double t = 0.0;
    int shape = -1;       ///< index into Scene::shapes
    Imath::V3d normal;    ///< outward unit normal at the crossing
};

/// hits ← every crossing of `ray` with every shape for t in (tMin, tMax), sorted by t.
void intersectScene(const Scene& scene, const Ray& ray, double tMin, double tMax, std::vector<SurfaceHit>& hits);

/// The hit point in the shape's own frame, where its texture is evaluated.
Imath::V3d shapeLocalPoint(const SceneShape& shape, const Imath::V3d& worldPoint);

}  // namespace focus::detail
