// The camera a volume is rendered through: the pinhole of the surface renders, given explicitly or recovered
// from an image's OpenEXR camera attributes (worldToCamera, the field of view from worldToNDC or the lens, the
// display window), so that fog rendered later lines up with surfaces rendered earlier.
#pragma once
#include <string>

#include <OpenImageIO/imagebuf.h>

#include "focus/scene.h"
#include "focus/units.h"

namespace focus {

struct VolumeCamera {
    SceneCamera camera;                     ///< position, orientation, focal length, film back, pixels
    LengthUnit units = LengthUnit::Metre;   ///< of the camera position, the volume's world space and Z
};

/// camera ← the camera of an image with OpenEXR's standard attributes, as render.h writes them: the pose
/// from worldToCamera (required; a rigid transform into left-handed camera space, +z the view direction), the
/// field of view, focal length, film back and scene units as camera.h reads them (a missing focal length is
/// taken as 50 mm with the film back that keeps the header's field of view), the size from the display window.
/// False with a one-line *error when the header gives no pose or field of view, or a camera SceneCamera cannot
/// hold (scale or shear in worldToCamera, an off-centre screen window, non-square pixels).
bool cameraFromSpec(const OIIO::ImageSpec& spec, VolumeCamera& camera, std::string* error);

}  // namespace focus
