// Fog as OpenEXR deep volume samples: the march's steps merged into samples while their alpha stays under the
// bound, a denser step cut into equal parts (OpenEXR's rule for alpha inside a volume sample, 1 − (1 − a)^x,
// read backwards), so that compositing the samples gives the march's composite.
#include "focus/volume.h"

#include <cmath>

#include <OpenImageIO/deepdata.h>

#include "volume/fog_render.h"
#include "util/roi_index.h"

namespace focus {

namespace {

struct VolumeSample {
    double zFront, zBack, alpha;
    detail::ColourD colour;
};

struct SampleBounds {
    double maxAlpha;
    double maxThickness;
};

/// Appends `step` as the fewest equal parts of alpha at most maxAlpha. Parts of a homogeneous step have alpha
/// 1 − (1 − a)^(1/n) and colour share a_part / a, which composite back to the step. A step more opaque than a
/// ray ever gets (kOpaqueTransmittance) is cut as if it were just that opaque, so n stays finite.
void appendParts(const detail::FogStep& step, double maxAlpha, std::vector<VolumeSample>& samples)
{
    const double logTransmittance = std::max(std::log1p(-step.alpha), std::log(detail::kOpaqueTransmittance));
    const int n = int(std::ceil(logTransmittance / std::log1p(-maxAlpha)));
    const double partAlpha = -std::expm1(logTransmittance / n);
    const detail::ColourD partColour = step.colour * (partAlpha / step.alpha);
    const double thickness = (step.zBack - step.zFront) / n;
    for (int i = 0; i < n; ++i)
        samples.push_back({step.zFront + i * thickness, i + 1 == n ? step.zBack : step.zFront + (i + 1) * thickness,
                           partAlpha, partColour});
}

/// samples ← `steps` as volume samples within `bounds`, front to back. A sample's alpha is spread evenly over
/// its depth range, so steps merge only while they touch and the fog between is not empty.
void toSamples(const std::vector<detail::FogStep>& steps, const SampleBounds& bounds,
               std::vector<VolumeSample>& samples)
{
    samples.clear();
    bool growing = false;  // whether samples.back() may take the next step
    for (const detail::FogStep& step : steps) {
        if (step.alpha == 0.0 && step.colour == detail::ColourD(0.0)) {
            growing = false;
        } else if (step.alpha > bounds.maxAlpha) {
            appendParts(step, bounds.maxAlpha, samples);
            growing = false;
        } else {
            VolumeSample* last = growing ? &samples.back() : nullptr;
            const double merged = last ? last->alpha + (1.0 - last->alpha) * step.alpha : 0.0;
            if (last && last->zBack == step.zFront && merged <= bounds.maxAlpha
                && step.zBack - last->zFront <= bounds.maxThickness) {
                last->colour += step.colour * (1.0 - last->alpha);  // the step lies behind the sample so far
                last->alpha = merged;
                last->zBack = step.zBack;
            } else {
                samples.push_back({step.zFront, step.zBack, step.alpha, step.colour});
                growing = true;
            }
        }
    }
}

void storeSamples(OIIO::ImageBuf& image, const std::vector<std::vector<VolumeSample>>& pixels)
{
    OIIO::DeepData& deep = *image.deepdata();
    std::vector<unsigned int> counts(pixels.size());
    for (size_t p = 0; p < pixels.size(); ++p)
        counts[p] = unsigned(pixels[p].size());
    deep.set_all_samples(counts);
    for (size_t p = 0; p < pixels.size(); ++p)
        for (size_t s = 0; s < pixels[p].size(); ++s) {
            const VolumeSample& v = pixels[p][s];
            const double values[6] = {v.colour.x, v.colour.y, v.colour.z, v.alpha, v.zFront, v.zBack};
            for (int c = 0; c < 6; ++c)
                deep.set_deep_value(int64_t(p), c, int(s), float(values[c]));
        }
}

}  // namespace

bool volumeToDeep(OIIO::ImageBuf& dst, const FogVolume& volume, const VolumeCamera& camera,
                  const VolumeOptions& options, OIIO::ROI roi, int nthreads)
{
    std::unique_ptr<detail::FogRender> render;
    std::string why;
    if (!(options.maxSampleAlpha > 0.0f && options.maxSampleAlpha < 1.0f))
        why = "the largest sample alpha must lie between 0 and 1";
    else if (!(options.maxSampleThickness >= 0.0))
        why = "the largest sample thickness must not be negative";
    if (!why.empty() || !detail::FogRender::prepare(volume, camera, options, roi, nthreads, render, &why)) {
        dst.errorfmt("volumeToDeep: {}", why);
        return false;
    }
    const SampleBounds bounds{options.maxSampleAlpha,
                              options.maxSampleThickness > 0.0 ? options.maxSampleThickness : 8.0 * render->step()};
    const OIIO::ROI& frame = render->roi();
    std::vector<std::vector<VolumeSample>> pixels(frame.npixels());
    render->marchPixels(nthreads, [&](int x, int y, const std::vector<detail::FogStep>& steps) {
        const size_t index = detail::pixelIndex(frame, x, y);
        toSamples(steps, bounds, pixels[index]);
    });
    OIIO::ImageBuf image(render->spec({"R", "G", "B", "A", "Z", "ZBack"}, true));
    storeSamples(image, pixels);
    dst = std::move(image);
    return true;
}

}  // namespace focus
