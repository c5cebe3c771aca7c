// Solid textures: a colour at every point of a shape's own 3D frame, so spheres, boxes and planes need no
// surface parametrisation. High-frequency detail is what makes defocus blur visible.
#pragma once
#include <Imath/ImathColor.h>
#include <Imath/ImathVec.h>

#include "focus/scene.h"

namespace focus::detail {

/// The texture's colour at `local`, a point in the shape's frame (scene units). Checker cells are centred on the
/// frame's origin; noise is value noise summed over the texture's octaves, mapped to colourA…colourB.
Imath::C3f evaluateTexture(const SceneTexture& texture, const Imath::V3d& local);

}  // namespace focus::detail
