// What the focus-processor tests share: a lens that gives small test images circles of several pixels, the
// depth of a wanted circle, and deep images built sample by sample.
#pragma once
#include <functional>
#include <string>
#include <vector>

#include <OpenImageIO/deepdata.h>
#include <OpenImageIO/imagebuf.h>

#include "focus/lens.h"

namespace focus::test {

/// F = 50 mm at f/2 focused at 2 m on a 2 mm film back: a test image a few dozen pixels wide then shows
/// circles of confusion of several pixels.
inline Lens smallFilmLens()
{
    Lens lens;
    lens.focalLength_mm = 50.0;
    lens.fNumber = 2.0;
    lens.focusDistance_mm = 2000.0;
    lens.sensorWidth_mm = 2.0;
    return lens;
}

/// Depth (m) of a sample whose signed CoC radius is cocRadius_px output pixels, inverting
/// C = (F/n)·F·(1/z_f − 1/z) of the fixed-field-of-view model.
inline double depthForCocRadius(const Lens& lens, double cocRadius_px, int inputWidth_px, int supersample = 1)
{
    const double coc_mm = 2.0 * cocRadius_px * supersample * lens.sensorWidth_mm / inputWidth_px;
    const double inverseDepth =
        1.0 / lens.focusDistance_mm - coc_mm / (lens.apertureDiameter_mm() * lens.focalLength_mm);
    return 1.0 / inverseDepth / 1000.0;
}

/// One deep sample: premultiplied colour, alpha, depth range.
struct DeepValues {
    float r, g, b, a, z, zBack;
};

/// A float deep image with channels R, G, B, A, Z, ZBack, data window `roi` in a display window width×height
/// at the origin (roi undefined: the whole display window), pixel (x, y) holding samples(x, y) as given.
inline OIIO::ImageBuf makeDeep(int width, int height, const std::function<std::vector<DeepValues>(int, int)>& samples,
                               OIIO::ROI roi = {})
{
    if (!roi.defined())
        roi = OIIO::ROI(0, width, 0, height);
    OIIO::ImageSpec spec(roi.width(), roi.height(), 6, OIIO::TypeFloat);
    spec.x = roi.xbegin, spec.y = roi.ybegin;
    spec.full_width = width, spec.full_height = height;
    spec.channelnames = {"R", "G", "B", "A", "Z", "ZBack"};
    spec.alpha_channel = 3, spec.z_channel = 4;
    spec.deep = true;
    OIIO::ImageBuf buf(spec);
    OIIO::DeepData& deep = *buf.deepdata();
    std::vector<unsigned> counts;
    for (int y = roi.ybegin; y < roi.yend; ++y)
        for (int x = roi.xbegin; x < roi.xend; ++x)
            counts.push_back(unsigned(samples(x, y).size()));
    deep.set_all_samples(counts);
    for (int y = roi.ybegin; y < roi.yend; ++y)
        for (int x = roi.xbegin; x < roi.xend; ++x) {
            const std::vector<DeepValues> list = samples(x, y);
            for (size_t s = 0; s < list.size(); ++s) {
                const float v[6] = {list[s].r, list[s].g, list[s].b, list[s].a, list[s].z, list[s].zBack};
                for (int c = 0; c < 6; ++c)
                    deep.set_deep_value(buf.pixelindex(x, y, 0), c, int(s), v[c]);
            }
        }
    return buf;
}

}  // namespace focus::test
