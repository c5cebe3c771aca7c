#include "refocus/adaptive.h"

#include <OpenImageIO/imagebufalgo.h>
#include <OpenImageIO/parallel.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <string>
#include <vector>

#include "refocus/gaussian_splat.h"
#include "refocus/importance_sampling.h"
#include "util/parallel.h"
#include "util/progress.h"
#include "refocus/reconstruction_check.h"
#include "focus/defocus.h"
#include "util/roi_index.h"

namespace focus::detail {

namespace {

/// The share of the predicted σ² that stays a floor under the measured one. The prediction is meant to bound the
/// variance from above and runs 5–9× over it at the median on two of the three validation scenes (§4.1, README),
/// so a sixteenth of it is rarely more than the truth; but a pilot of a few rays can miss a small bright source
/// over the lens entirely (a highlight a thousandth of the disc), which the spectrum's energy does not miss.
constexpr double kPredictionFloor = 1.0 / 16.0;
/// How often the samples are checked against the proxy and drawn again: the pixels given their own samples change
/// their neighbours' fits, which the next check sees (potmesil: 98 pixels, then 26, then 3). refocus_bench, Weta at
/// k=1000: 5.0× fewer rays than uniform after one check, 6.5× after two, 6.6× after three.
constexpr int kReconstructionChecks = 2;
/// The share of a proxy pixel's value its reconstruction may miss by even where the estimate is noiseless.
constexpr double kProxyRelativeTolerance = 1e-3;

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

/// What the estimator asks of one sampled pixel: its m image samples, eq. 6's n and the σ² it came from.
struct PixelBudget {
    int imageSamples, lensSamples;
    double variance;
    /// The pixel's m image samples share its n lens rays, one ray each at least: m·⌈n/m⌉.
    int rays(int n) const { return imageSamples * ((std::max(n, 1) + imageSamples - 1) / imageSamples); }
};

/// mean ← the pixel's box-filtered value (§3.4.2). An image sample estimates what its pixel sees, the box over
/// its area that a camera's pixel (and the uniform reference) integrates, not the radiance at one film point;
/// the m samples a pixel draws (ρ ≥ 1) are its rays' film points, stratified with their lens points. The rays
/// eq. 6 predicts are traced first, at most options.pilotRays of them; with `refine`, the variance those rays
/// measure (over the pixel's area and the lens) sets eq. 6's n once more, the prediction·kPredictionFloor under
/// it, and the rays it asks for beyond the first are added. Returns the rays traced.
int estimatePixel(const DeepRayMarcher& marcher, const Imath::V2i& p, const PixelBudget& budget,
                  const FrequencyOptions& frequency, const RefocusOptions& options, double* mean, double* more)
{
    const int predicted = budget.rays(budget.lensSamples);
    const int first = options.refine ? std::min(predicted, budget.rays(options.pilotRays)) : predicted;
    const double measured = marcher.tracePixel(p.x, p.y, first, options.seed, 4, mean);
    if (!options.refine)
        return first;
    const double variance = std::max(measured, budget.variance * kPredictionFloor);
    const int wanted = budget.rays(lensSampleCount(variance, frequency));
    if (wanted <= first)
        return first;
    marcher.tracePixel(p.x, p.y, wanted - first, options.seed, 6, more);
    for (size_t c = 0; c < marcher.channels().size(); ++c)
        mean[c] = (mean[c] * first + more[c] * (wanted - first)) / wanted;
    return wanted;
}

/// The proxy's R, G, B (those it has) as floats in memory covering roi (black where the proxy has no pixels);
/// uninitialised where it has none of them.
OIIO::ImageBuf colourOf(const OIIO::ImageBuf& proxy, OIIO::ROI roi, int nthreads)
{
    std::vector<int> order;
    for (const char* name : {"R", "G", "B"})
        if (proxy.spec().channelindex(name) >= 0)
            order.push_back(proxy.spec().channelindex(name));
    if (order.empty())
        return {};
    const OIIO::ImageBuf colour =
        OIIO::ImageBufAlgo::channels(proxy, int(order.size()), order, {}, {}, false, nthreads);
    roi.chbegin = 0, roi.chend = int(order.size());
    OIIO::ImageBuf covering(OIIO::ImageSpec(roi, OIIO::TypeFloat));
    OIIO::ImageBufAlgo::paste(covering, 0, 0, 0, 0, colour, roi, nthreads);  // (0, 0): no offset
    return covering;
}

/// Every sampled pixel draws at least ⌊ρ⌋ samples, its film strata: where the maps' ρ exceeds 1 the texture
/// varies within the pixel, and one ray would point-sample its area (a densityScale below 1 alone would leave it
/// one where the lens variance is nil: pixels of `edges`' checker in focus went 0.75 off).
void withAreaStrata(ImageSamples& image, const MapReader& density)
{
    for (size_t i = 0; i < image.pixels.size(); ++i)
        image.counts[i] = std::max(image.counts[i], int(density(image.pixels[i].x, image.pixels[i].y)));
}

/// §3.4.1's image samples: max(densityScale·ρ, options.minDensity) per pixel, hierarchically stratified. With
/// options.checkReconstruction, a pixel the reconstruction from them would miss, on a defocused proxy of the result
/// (defocus() with its defaults: a disc), by a mean square beyond the noise its own estimate is
/// predicted to carry (eq. 6: σ²/n, plus (10⁻³ of its value)²), draws a sample of its own (kReconstructionChecks
/// times over). That keeps the bias of sharing within the noise where the maps' ρ is blind to edges
/// (reconstruction_check.h).
bool drawSamples(ImageSamples& image, const OIIO::ImageBuf& deepSrc, const Lens& lens, const RefocusOptions& options,
                 const MapReader& density, const MapReader& lensVariance, const MapReader& lensSamples,
                 OIIO::ROI roi, int nthreads, std::string* error)
{
    std::vector<char> ownSample(size_t(roi.npixels()), 0);  // where the proxy asked for one
    auto at = [&](int x, int y) { return pixelIndex(roi, x, y); };
    auto densityAt = [&](int x, int y) {
        return std::max({options.densityScale * density(x, y), options.minDensity, ownSample[at(x, y)] ? 1.0 : 0.0});
    };
    auto draw = [&] {
        image = drawImageSamples(densityAt, roi, nthreads);
        withAreaStrata(image, density);
    };
    draw();
    if (!options.checkReconstruction || image.pixels.size() == size_t(roi.npixels()))
        return true;  // every pixel holds a sample of its own: nothing is rebuilt from others
    DefocusOptions disc;  // the defaults: a disc, the fft method
    disc.depthChannel = options.samples.depthChannel;
    disc.depth = options.samples.depth;
    OIIO::ImageBuf proxy;
    if (!defocus(proxy, deepSrc, lens, disc, {}, nthreads)) {
        *error = proxy.geterror();
        return false;
    }
    const OIIO::ImageBuf colour = colourOf(proxy, roi, nthreads);
    if (!colour.initialized())
        return true;
    auto tolerance = [&](int x, int y) {
        const float* value = static_cast<const float*>(colour.pixeladdr(x, y));
        double largest = 0.0;
        for (int c = 0; c < colour.nchannels(); ++c)
            largest = std::max(largest, std::abs(double(value[c])));
        const double noise = lensVariance(x, y) / std::max(1.0, lensSamples(x, y));
        return noise + std::pow(kProxyRelativeTolerance * largest, 2);
    };
    for (int check = 0; check < kReconstructionChecks; ++check) {
        const std::vector<Imath::V2i> missed =
            missedByReconstruction(colour, image, options.neighbours, tolerance, roi, nthreads);
        if (missed.empty())
            break;
        for (const Imath::V2i& p : missed)
            ownSample[at(p.x, p.y)] = 1;
        draw();
    }
    return true;
}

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
    const MapReader density(maps, "density"), lensSamples(maps, "lenssamples"), lensVariance(maps, "lensvariance");
    ImageSamples image;
    std::string why;
    if (!drawSamples(image, deepSrc, lens, options, density, lensVariance, lensSamples, roi, nthreads, &why)) {
        out.errorfmt("{}", why);
        return false;
    }
    const size_t nch = marcher.channels().size();
    const std::vector<Imath::V2d> positions = image.centres();
    std::vector<float> values(image.pixels.size() * nch);
    std::atomic<long long> rays{0};
    Progress done(options.progress, roi.height());
    // Rows apart (a pixel's rays range over a thousandfold), taken one at a time.
    forEachBalanced(int64_t(roi.height()), nthreads, [&](int64_t row) {
        std::vector<double> mean(nch), more(nch);
        long long rowRays = 0;
        for (size_t i = image.rowStart[size_t(row)]; i < image.rowStart[size_t(row) + 1]; ++i) {
            const Imath::V2i& p = image.pixels[i];
            const PixelBudget budget{image.counts[i], int(lensSamples(p.x, p.y)), lensVariance(p.x, p.y)};
            rowRays += estimatePixel(marcher, p, budget, frequency, options, mean.data(), more.data());
            for (size_t c = 0; c < nch; ++c)
                values[i * nch + c] = float(mean[c]);
        }
        rays += rowRays;
        done.add(1);
    });
    // §3.4.3: a constant number of neighbours per pixel, Gaussian-weighted (a quadratic fit where sparse).
    gaussianReconstruct(out, positions, values, options.neighbours, roi, nthreads);
    stats.image_samples = image.total();
    stats.lens_rays = rays;
    return true;
}

}  // namespace focus::detail
