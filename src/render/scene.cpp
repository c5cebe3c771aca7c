// The scene camera's transforms in OpenEXR's conventions (ImfStandardAttributes.h: worldToCamera, worldToNDC).
#include "focus/scene.h"

namespace focus {

Imath::M44d worldToCamera(const SceneCamera& camera)
{
    // pbrt's LookAt: the world is left-handed like camera space, so looking along +z with y up, x is right.
    const Imath::V3d forward = (camera.lookAt - camera.position).normalized();
    const Imath::V3d right = camera.up.cross(forward).normalized();
    const Imath::V3d up = forward.cross(right);
    Imath::M44d rotation(right.x, up.x, forward.x, 0.0,  //
                         right.y, up.y, forward.y, 0.0,  //
                         right.z, up.z, forward.z, 0.0,  //
                         0.0, 0.0, 0.0, 1.0);
    Imath::M44d translation;
    translation.setTranslation(-camera.position);
    return translation * rotation;  // row vectors: translate first
}

double focalLength_px(const SceneCamera& camera, int imageWidth_px)
{
    return camera.focalLength_mm * imageWidth_px / camera.sensorWidth_mm;
}

Imath::M44d worldToNDC(const SceneCamera& camera, int width, int height)
{
    // Pixel coordinates of a camera-space point: px = w/2 + f_px·x/z, py = h/2 − f_px·y/z; NDC divides them by
    // w and h. The homogeneous w is z; the NDC z (discarded by readers) is 1/z, which keeps the matrix invertible.
    const double f_px = focalLength_px(camera, width);
    const Imath::M44d projection(f_px / width, 0.0, 0.0, 0.0,    //
                                 0.0, -f_px / height, 0.0, 0.0,  //
                                 0.5, 0.5, 0.0, 1.0,             //
                                 0.0, 0.0, 1.0, 0.0);
    return worldToCamera(camera) * projection;
}

}  // namespace focus
