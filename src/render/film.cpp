#include "render/film.h"

#include <OpenImageIO/strutil.h>

#include <cmath>

#include "focus/image_io.h"

namespace focus::detail {

Imath::V3d Film::pinholeDirection(double px, double py) const
{
    return {(px - 0.5 * width) / focalLength_px, -(py - 0.5 * height) / focalLength_px, 1.0};
}

Ray Film::worldRay(const Imath::V3d& origin, const Imath::V3d& direction) const
{
    auto toWorld = [&](const Imath::V3d& v) { return right * v.x + up * v.y + forward * v.z; };
    return {position + toWorld(origin), toWorld(direction)};
}

bool setUpFilm(const Scene& scene, int width, int height, const OIIO::ROI& roi, double bytesPerPixel,
               uint64_t maxMemory_bytes, Film& film, std::string* error)
{
    const SceneCamera& camera = scene.camera;
    film.width = width > 0 ? width : camera.width;
    film.height = height > 0 ? height : camera.height;
    const OIIO::ROI frame(0, film.width, 0, film.height);
    film.roi = roi.defined() ? roi : frame;
    const std::string size = OIIO::Strutil::fmt::format("{}x{}", film.width, film.height);
    if (width < 0 || height < 0)
        *error = OIIO::Strutil::fmt::format("the image size {}x{} is not positive (0 = the camera's)", width, height);
    else if (film.width < 1 || film.height < 1)
        *error = "the camera's image size " + size + " is not positive";
    else if (!(camera.focalLength_mm > 0.0) || !(camera.sensorWidth_mm > 0.0))
        *error = "the camera's focal length and film back must be positive";
    else if (OIIO::roi_intersection(film.roi, frame) != film.roi || film.roi.npixels() == 0)
        *error = OIIO::Strutil::fmt::format("the region {} is not inside the {} frame", film.roi, size);
    else if (std::string problem = memoryLimitProblem("a " + size + " image", double(film.roi.npixels()) * bytesPerPixel,
                                                      maxMemory_bytes);
             !problem.empty())
        *error = std::move(problem);
    else {
        film.focalLength_px = focalLength_px(camera, film.width);
        film.worldToCamera = worldToCamera(camera);
        const Imath::M44d& m = film.worldToCamera;  // columns: the camera's axes in world coordinates
        film.right = {m[0][0], m[1][0], m[2][0]};
        film.up = {m[0][1], m[1][1], m[2][1]};
        film.forward = {m[0][2], m[1][2], m[2][2]};
        film.position = camera.position;
        return true;
    }
    return false;
}

OIIO::ImageSpec filmSpec(const Scene& scene, const Film& film, const std::vector<std::string>& channels, bool deep)
{
    OIIO::ImageSpec spec(film.roi.width(), film.roi.height(), int(channels.size()), OIIO::TypeFloat);
    spec.x = film.roi.xbegin;
    spec.y = film.roi.ybegin;
    spec.full_x = spec.full_y = 0;
    spec.full_width = film.width;
    spec.full_height = film.height;
    spec.channelnames = channels;
    spec.deep = deep;
    for (size_t c = 0; c < channels.size(); ++c) {
        if (channels[c] == "A")
            spec.alpha_channel = int(c);
        else if (channels[c] == "Z")
            spec.z_channel = int(c);
    }
    const SceneCamera& camera = scene.camera;
    const Imath::M44f worldToCameraF(film.worldToCamera);
    const Imath::M44f worldToNDCF(worldToNDC(camera, film.width, film.height));
    spec.attribute("worldToCamera", OIIO::TypeMatrix44, &worldToCameraF);
    spec.attribute("worldToNDC", OIIO::TypeMatrix44, &worldToNDCF);
    // Screen space is the plane z = 1 of camera space: the display window spans ±(film back / 2F) across.
    spec.attribute("screenWindowWidth", float(camera.sensorWidth_mm / camera.focalLength_mm));
    const float centre[2] = {0.0f, 0.0f};
    spec.attribute("screenWindowCenter", OIIO::TypeDesc(OIIO::TypeDesc::FLOAT, OIIO::TypeDesc::VEC2), centre);
    spec.attribute("pixelAspectRatio", 1.0f);
    spec.attribute("focalLength", float(camera.focalLength_mm));
    spec.attribute("focus:sensorWidth", float(camera.sensorWidth_mm));
    spec.attribute("focus:sceneUnits", lengthUnitName(scene.units));
    return spec;
}

}  // namespace focus::detail

