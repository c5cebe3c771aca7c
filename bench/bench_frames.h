// The benchmarks' generated inputs and the lenses that see them. frame(): a 1920×1080-style RGBA + Z frame with
// discs at 1–7 m over a wall at 10 m and an in-focus band at 2 m (edges between every pair of depths), for 50 mm
// on a 36 mm film back focused at 2 m. continuousFrame(): depth that varies everywhere, as production frames
// have it: a ground plane receding from the camera, a wall at an angle, spheres and a far wall, for 55 mm
// focused at 0.55 m.
#pragma once
#include <OpenImageIO/imagebuf.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <utility>

#include "focus/lens.h"

namespace focus::bench {

struct Disc {
    double cx, cy, radius, depth_m;  // centre and radius as fractions of the frame width
};

constexpr Disc kDiscs[] = {
    {0.20, 0.30, 0.12, 1.0}, {0.45, 0.25, 0.08, 1.5}, {0.70, 0.35, 0.15, 3.0},
    {0.30, 0.45, 0.10, 5.0}, {0.85, 0.20, 0.06, 7.0},
};

inline float depthAt(double u, double v)
{
    for (const Disc& d : kDiscs)
        if ((u - d.cx) * (u - d.cx) + (v - d.cy) * (v - d.cy) < d.radius * d.radius)
            return float(d.depth_m);
    return u > 0.55 && u < 0.62 ? 2.0f : 10.0f;
}

/// The frame, width × height (R, G, B, A, Z): stripes and checks so that the blur has structure to move.
inline const OIIO::ImageBuf& frame(int width, int height)
{
    static std::map<std::pair<int, int>, OIIO::ImageBuf> frames;
    auto it = frames.find({width, height});
    if (it != frames.end())
        return it->second;
    OIIO::ImageSpec spec(width, height, 5, OIIO::TypeFloat);
    spec.channelnames = {"R", "G", "B", "A", "Z"};
    spec.alpha_channel = 3;
    spec.z_channel = 4;
    OIIO::ImageBuf& buf = frames[{width, height}];
    buf.reset(spec);
    for (int y = 0; y < height; ++y)
        for (int x = 0; x < width; ++x) {
            const double u = (x + 0.5) / width, v = (y + 0.5) / width;
            const float check = ((x / 24 + y / 24) & 1) ? 1.0f : 0.25f;
            const float pixel[5] = {check * float(u), check * float(1.0 - u), float(0.5 + 0.5 * std::sin(40.0 * v)),
                                    1.0f, depthAt(u, v)};
            buf.setpixel(x, y, pixel);
        }
    return buf;
}

inline Lens benchLens(double fNumber)
{
    Lens lens;
    lens.focalLength_mm = 50.0;
    lens.fNumber = fNumber;
    lens.focusDistance_mm = 2000.0;
    lens.sensorWidth_mm = 36.0;
    return lens;
}

struct Sphere {
    double x, y, z, radius;  // metres, camera space (y up, looking down +z)
};

/// The continuous-depth scene: the camera 0.1 m over the ground, which runs from 0.54 m at the frame's foot to
/// a far wall at 4 m, a wall on the left that recedes from 1.7 m at the frame's edge, and spheres at 0.55 m (in
/// focus), 0.9 m and 2 m.
constexpr double kCameraHeight_m = 0.1, kFarWall_m = 4.0;
constexpr Sphere kSpheres[] = {{-0.05, -0.06, 0.55, 0.03}, {0.15, -0.05, 0.9, 0.06}, {-0.3, 0.1, 2.0, 0.2}};
constexpr double kContinuousFocal_mm = 55.0, kContinuousFocus_mm = 550.0;

/// Depth (m) and colour where the ray through image-plane point (u, v) (x right, y up, at unit distance) ends.
inline void continuousSample(double u, double v, float* rgbz)
{
    double depth = kFarWall_m;
    float r = 0.55f + 0.25f * float(std::sin(30.0 * u)), g = 0.5f, b = 0.45f;  // the far wall: stripes
    if (v < 0.0 && kCameraHeight_m / -v < depth) {                            // the ground: a checker in metres
        depth = kCameraHeight_m / -v;
        const bool check = (int(std::floor(u * depth / 0.1)) + int(std::floor(depth / 0.1))) & 1;
        r = check ? 0.8f : 0.2f, g = check ? 0.7f : 0.25f, b = 0.3f;
    }
    if (const double side = u + 0.15; side < 0.0 && -0.3 / side < depth) {  // the wall x = −0.3 − 0.15 z
        depth = -0.3 / side;
        r = 0.3f, g = 0.45f + 0.3f * float((int(depth / 0.15)) & 1), b = 0.7f;
    }
    for (const Sphere& s : kSpheres) {  // |t·(u, v, 1) − c| = radius: the nearer root, depth t
        const double dd = u * u + v * v + 1.0, dc = u * s.x + v * s.y + s.z;
        const double disc = dc * dc - dd * (s.x * s.x + s.y * s.y + s.z * s.z - s.radius * s.radius);
        if (disc < 0.0)
            continue;
        const double t = (dc - std::sqrt(disc)) / dd;
        if (t <= 0.0 || t >= depth)
            continue;
        depth = t;
        const double ny = (t * v - s.y) / s.radius;  // lit from above
        const float shade = float(0.25 + 0.75 * std::max(0.0, ny + 0.3) / 1.3);
        r = shade * 0.9f, g = shade * 0.35f, b = shade * 0.2f;
    }
    rgbz[0] = r, rgbz[1] = g, rgbz[2] = b, rgbz[3] = float(depth);
}

/// The continuous-depth frame, width × height (R, G, B, A, Z), through 55 mm on a 36 mm film back.
inline OIIO::ImageBuf continuousFrame(int width, int height)
{
    OIIO::ImageSpec spec(width, height, 5, OIIO::TypeFloat);
    spec.channelnames = {"R", "G", "B", "A", "Z"};
    spec.alpha_channel = 3;
    spec.z_channel = 4;
    OIIO::ImageBuf buf(spec);
    const double focal_px = kContinuousFocal_mm / 36.0 * width;
    for (int y = 0; y < height; ++y)
        for (int x = 0; x < width; ++x) {
            float rgbz[4];
            continuousSample((x + 0.5 - 0.5 * width) / focal_px, (0.5 * height - y - 0.5) / focal_px, rgbz);
            const float pixel[5] = {rgbz[0], rgbz[1], rgbz[2], 1.0f, rgbz[3]};
            buf.setpixel(x, y, pixel);
        }
    return buf;
}

inline Lens continuousLens(double fNumber)
{
    Lens lens;
    lens.focalLength_mm = kContinuousFocal_mm;
    lens.fNumber = fNumber;
    lens.focusDistance_mm = kContinuousFocus_mm;
    lens.sensorWidth_mm = 36.0;
    return lens;
}

}  // namespace focus::bench
