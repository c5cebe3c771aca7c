#include "detail/refocus_adaptive.h"

#include <OpenImageIO/parallel.h>

#include <algorithm>
#include <atomic>
#include <cmath>

#include "detail/gaussian_splat.h"
#include "detail/importance_sampling.h"
#include "detail/parallel.h"
#include "detail/sampling.h"

namespace focus::detail {

namespace {

/// Channel `name` of the frequency maps at pixel (x, y), clamped to the maps' data window.
class MapReader {
public:
    MapReader(const OIIO::ImageBuf& maps, const char* name) : maps_(maps), channel_(maps.spec().channelindex(name)) {}
    double operator()(int x, int y) const
    {
        const OIIO::ROI r = maps_.roi();
        return maps_.getchannel(std::clamp(x, r.xbegin, r.xend - 1), std::clamp(y, r.ybegin, r.yend - 1), 0,
                                channel_);
    }

private:
    const OIIO::ImageBuf& maps_;
    int channel_;
};

}  // namespace

bool refocusAdaptive(OIIO::ImageBuf& out, const OIIO::ImageBuf& deepSrc, const DeepRayMarcher& marcher,
                     const Lens& lens, const RefocusOptions& options, OIIO::ROI roi, int nthreads,
                     RefocusStats& stats)
{
    FrequencyOptions frequency = options.frequency;
    frequency.samples = options.samples;
    OIIO::ImageBuf maps;
    if (!frequencyMaps(maps, deepSrc, lens, frequency, {}, nthreads)) {
        out.errorfmt("{}", maps.geterror());
        return false;
    }
    const MapReader density(maps, "density"), lensSamples(maps, "lenssamples");
    // §3.4.1: image samples with density ρ (eq. 5), hierarchically stratified.
    const ImageSamples image = drawImageSamples(
        [&](int x, int y) { return std::max(density(x, y), options.minDensity); }, roi, options.seed, nthreads);
    // §3.4.2: n lens samples of eq. 6 per image sample, stratified on the disc, the film point fixed.
    const size_t nch = marcher.channels().size();
    std::vector<float> values(image.positions.size() * nch);
    std::atomic<long long> rays{0};
    OIIO::parallel_for(int64_t(0), int64_t(roi.height()), [&](int64_t row) {
        std::vector<double> sum(nch);
        long long rowRays = 0;
        for (size_t i = image.rowStart[size_t(row)]; i < image.rowStart[size_t(row) + 1]; ++i) {
            const Imath::V2d& film = image.positions[i];
            const int n = std::max(1, int(lensSamples(int(std::floor(film.x)), int(std::floor(film.y)))));
            const uint32_t pattern = hashPixel(int(i), 0, options.seed, 4);
            std::fill(sum.begin(), sum.end(), 0.0);
            for (int s = 0; s < n; ++s)
                marcher.trace(film, concentricDisc(correlatedMultiJitter(s, n, pattern)), sum.data());
            for (size_t c = 0; c < nch; ++c)
                values[i * nch + c] = float(sum[c] / n);
            rowRays += n;
        }
        rays += rowRays;
    }, parallelItems(nthreads));
    // §3.4.3: a constant number of neighbours per pixel, Gaussian-weighted.
    gaussianReconstruct(out, image.positions, values, options.neighbours, roi, nthreads);
    stats.image_samples = (long long)image.positions.size();
    stats.lens_rays = rays;
    return true;
}

}  // namespace focus::detail
