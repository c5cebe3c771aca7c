// The frame a render draws: the scene camera at the requested size, the pixels asked for, how a film point's
// rays leave the camera, and the image spec that records the camera for later commands.
#pragma once
#include <cstdint>
#include <string>
#include <vector>

#include <OpenImageIO/imagebuf.h>

#include "render/ray_intersect.h"
#include "focus/scene.h"

namespace focus::detail {

struct Film {
    int width = 0;   ///< the full frame, pixels
    int height = 0;
    OIIO::ROI roi;   ///< the pixels to render, inside the frame
    double focalLength_px = 0.0;
    Imath::M44d worldToCamera;
    Imath::V3d position, right, up, forward;  ///< the camera's frame in the world

    /// Camera-space direction, scaled to z = 1, of the pinhole ray through film point (px, py) in pixel units
    /// (pixel x spans [x, x + 1), y grows downwards), so a hit's t along it is its planar depth.
    Imath::V3d pinholeDirection(double px, double py) const;
    /// The world ray from camera-space point `origin` along camera-space `direction`.
    Ray worldRay(const Imath::V3d& origin, const Imath::V3d& direction) const;
};

/// film ← the scene camera at width×height (0 = the camera's own), rendering `roi` (undefined = the whole
/// frame), whose pixels take `bytesPerPixel` each. False with a one-line *error when the camera or the sizes
/// make no image, or when the pixels need more than `maxMemory_bytes` (0 = defaultMaxMemory_bytes()): checked
/// before anything is allocated, since an image that cannot be allocated would otherwise be drawn into.
bool setUpFilm(const Scene& scene, int width, int height, const OIIO::ROI& roi, double bytesPerPixel,
               uint64_t maxMemory_bytes, Film& film, std::string* error);

/// A float spec for the film's pixels with `channels` (A and Z marked as alpha and depth), `deep` or flat, and
/// the camera attributes listed in render.h.
OIIO::ImageSpec filmSpec(const Scene& scene, const Film& film, const std::vector<std::string>& channels,
                         bool deep = false);

}  // namespace focus::detail
