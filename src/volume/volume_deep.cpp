// Fog as OpenEXR deep volume samples: the march's steps merged into samples while their alpha stays under the
// bound, a denser step cut into equal parts (OpenEXR's rule for alpha inside a volume sample, 1 − (1 − a)^x,
// read backwards), so that compositing the samples gives the march's composite.
#include "focus/volume.h"

#include <algorithm>
#include <atomic>
#include <cmath>

#include <OpenImageIO/deepdata.h>
#include <OpenImageIO/strutil.h>

#include "focus/image_io.h"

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

/// What a sample takes while the frame is marched (in its pixel's list, a vector's growth included) and once
/// stored in the deep image (six floats).
constexpr double kSampleBytes = 2 * sizeof(VolumeSample) + 6 * sizeof(float);
/// What a pixel takes: its list of samples, then the deep image's sample count, capacity and offset.
constexpr double kPixelBytes = sizeof(std::vector<VolumeSample>) + 3 * sizeof(unsigned int);

/// The most samples toSamples makes of a ray of `steps` steps: one per step, and the parts beyond its first of
/// each step split by maxAlpha. A part's optical depth is at least −ln(1 − maxAlpha), and the parts' optical
/// depths sum to at most 2·ln(1/kOpaqueTransmittance): the ray stops once its transmittance is below that, and
/// its last step is cut as if no more opaque. A step's part count may round up once more than its share: hence
/// the second step.
double mostSamples(size_t steps, double maxAlpha)
{
    const double partsOfOpaqueFog = 2.0 * std::log(1.0 / detail::kOpaqueTransmittance) / -std::log1p(-maxAlpha);
    return 2.0 * double(steps) + std::floor(partsOfOpaqueFog) + 1.0;
}

/// The samples the frame may still take, shared by the threads. A pixel reserves the most it can make before
/// its steps become samples and gives back what it did not use, so the frame never holds more than the limit.
class SampleBudget {
public:
    explicit SampleBudget(double samples) : left_(int64_t(std::clamp(samples, 0.0, 1e18))) {}

    bool reserve(double samples)
    {
        const int64_t wanted = int64_t(std::min(samples, 1e18));
        int64_t left = left_.load();
        while (wanted <= left)
            if (left_.compare_exchange_weak(left, left - wanted))
                return true;
        return false;
    }
    void giveBack(double samples) { left_ += int64_t(samples); }

private:
    std::atomic<int64_t> left_;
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
    if (!why.empty() || !detail::FogRender::prepare(volume, camera, options, roi, kPixelBytes, nthreads, render, &why)) {
        dst.errorfmt("volumeToDeep: {}", why);
        return false;
    }
    const SampleBounds bounds{options.maxSampleAlpha,
                              options.maxSampleThickness > 0.0 ? options.maxSampleThickness : 8.0 * render->step()};
    const OIIO::ROI& frame = render->roi();
    const double limit_bytes = double(options.maxMemory_bytes > 0 ? options.maxMemory_bytes : defaultMaxMemory_bytes());
    const double frame_bytes = double(frame.npixels()) * kPixelBytes;
    const double opaquePixel = mostSamples(0, bounds.maxAlpha);
    if (const std::string problem = memoryLimitProblem(
            OIIO::Strutil::fmt::format("a pixel of opaque fog in samples of alpha at most {} (maxalpha): up to "
                                       "{:.3g} samples,",
                                       options.maxSampleAlpha, opaquePixel),
            frame_bytes + opaquePixel * kSampleBytes, uint64_t(limit_bytes));
        !problem.empty()) {
        dst.errorfmt("volumeToDeep: {}", problem);
        return false;
    }
    SampleBudget budget((limit_bytes - frame_bytes) / kSampleBytes);
    std::atomic<bool> overBudget{false};
    std::vector<std::vector<VolumeSample>> pixels(frame.npixels());
    render->marchPixels(nthreads, options.progress, [&](int x, int y, const std::vector<detail::FogStep>& steps) {
        const double most = mostSamples(steps.size(), bounds.maxAlpha);
        if (!budget.reserve(most)) {
            overBudget = true;
            return false;
        }
        std::vector<VolumeSample>& samples = pixels[detail::pixelIndex(frame, x, y)];
        toSamples(steps, bounds, samples);
        budget.giveBack(most - double(samples.size()));
        return true;
    });
    if (overBudget) {
        dst.errorfmt("volumeToDeep: the deep samples of the {}x{} pixels need more than the memory limit of {} "
                     "(--maxmem); a larger largest alpha (maxalpha) or thickness, or fewer pixels, need less",
                     frame.width(), frame.height(), OIIO::Strutil::memformat(int64_t(limit_bytes)));
        return false;
    }
    OIIO::ImageBuf image(render->spec({"R", "G", "B", "A", "Z", "ZBack"}, true));
    storeSamples(image, pixels);
    dst = std::move(image);
    return true;
}

}  // namespace focus
