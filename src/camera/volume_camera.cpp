// The pose of a camera from worldToCamera; the lens side of the header is camera.h's.
#include "focus/volume_camera.h"

#include <cmath>

#include <OpenImageIO/imageio.h>
#include <OpenImageIO/strutil.h>

#include "focus/camera.h"

namespace focus {

namespace {

/// The focal length a header without one is taken to have: only the field of view matters to a pinhole.
constexpr double kDefaultFocalLength_mm = 50.0;

/// camera ← the position and orientation that `worldToCamera` maps to the origin and the axes; false with
/// *error when the matrix is not a rotation and translation of the left-handed frame scene.h uses.
bool poseFromWorldToCamera(const Imath::M44d& m, SceneCamera& camera, std::string* error)
{
    // Row vectors: the columns of the 3×3 part are the camera's axes in world coordinates (as film.cpp reads).
    const Imath::V3d right(m[0][0], m[1][0], m[2][0]), up(m[0][1], m[1][1], m[2][1]),
        forward(m[0][2], m[1][2], m[2][2]);
    const double tolerance = 1e-4;  // the matrix is stored in float
    const bool unitAxes = std::abs(right.length() - 1.0) < tolerance && std::abs(up.length() - 1.0) < tolerance
                          && std::abs(forward.length() - 1.0) < tolerance;
    const bool orthogonal = std::abs(right.dot(up)) < tolerance && std::abs(up.dot(forward)) < tolerance
                            && std::abs(forward.dot(right)) < tolerance;
    const bool affine = m[0][3] == 0.0 && m[1][3] == 0.0 && m[2][3] == 0.0 && m[3][3] == 1.0;
    if (!unitAxes || !orthogonal || !affine) {
        *error = "worldToCamera is not a rotation and translation (it scales, shears or projects)";
        return false;
    }
    if ((up.cross(forward) - right).length() > tolerance) {
        *error = "worldToCamera mirrors the world (camera space must be left-handed, +z the view direction)";
        return false;
    }
    // The translation row is −position · rotation, and the rotation's columns are orthonormal. (0 − …, not
    // unary minus, so that the origin is +0 rather than −0 in messages.)
    camera.position = Imath::V3d(0.0) - (right * m[3][0] + up * m[3][1] + forward * m[3][2]);
    camera.lookAt = camera.position + forward;
    camera.up = up;
    return true;
}

bool centredScreenWindow(const OIIO::ImageSpec& spec)
{
    const OIIO::ParamValue* p = spec.find_attribute("screenWindowCenter");
    if (!p || p->type() != OIIO::TypeDesc(OIIO::TypeDesc::FLOAT, OIIO::TypeDesc::VEC2))
        return true;
    const float* centre = static_cast<const float*>(p->data());
    return centre[0] == 0.0f && centre[1] == 0.0f;
}

}  // namespace

bool cameraFromSpec(const OIIO::ImageSpec& spec, VolumeCamera& camera, std::string* error)
{
    const OIIO::ParamValue* worldToCamera = spec.find_attribute("worldToCamera", OIIO::TypeMatrix44);
    const std::optional<double> filmOverFocal = filmWidthOverFocal(spec);
    VolumeCamera result;
    if (!worldToCamera)
        *error = "the header has no worldToCamera (the camera's pose)";
    else if (!filmOverFocal)
        *error = "the header gives no field of view (worldToNDC, or focalLength and focus:sensorWidth)";
    else if (std::abs(pixelAspectRatio(spec) - 1.0) > 1e-4)
        *error = OIIO::Strutil::fmt::format("the pixels are not square (aspect ratio {})", pixelAspectRatio(spec));
    else if (!centredScreenWindow(spec))
        *error = "the screen window is off-centre (screenWindowCenter is not 0, 0)";
    else if (spec.full_width < 1 || spec.full_height < 1)
        *error = "the display window is empty";
    else if (poseFromWorldToCamera(Imath::M44d(*static_cast<const Imath::M44f*>(worldToCamera->data())),
                                   result.camera, error)) {
        Lens lens;
        lens.focalLength_mm = kDefaultFocalLength_mm;
        applyHeaderCamera(spec, lens);
        result.camera.focalLength_mm = lens.focalLength_mm;
        result.camera.sensorWidth_mm = *filmOverFocal * lens.focalLength_mm;  // the header's field of view
        result.camera.width = spec.full_width;
        result.camera.height = spec.full_height;
        result.units = lens.sceneUnits;
        camera = result;
        return true;
    }
    return false;
}

}  // namespace focus
