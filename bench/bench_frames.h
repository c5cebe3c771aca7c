// The benchmarks' generated input: a 1920×1080-style RGBA + Z frame with discs at 1–7 m over a wall at 10 m, an
// in-focus band at 2 m (edges between every pair of depths), and the lens that sees it: 50 mm on a 36 mm film
// back focused at 2 m.
#pragma once
#include <OpenImageIO/imagebuf.h>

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

}  // namespace focus::bench
