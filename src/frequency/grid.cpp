#include "frequency/grid.h"

#include <OpenImageIO/parallel.h>
#include <OpenImageIO/strutil.h>

#include <algorithm>
#include <atomic>
#include <cmath>

#include "math/fft_float.h"
#include "frequency/occluders.h"
#include "frequency/samples.h"
#include "util/parallel.h"
#include "util/progress.h"
#include "util/sampling.h"

namespace focus::detail {

namespace {

std::string checkOptions(const FrequencyOptions& options)
{
    if (options.grid_px < 1 || options.grid_px > 64)
        return "grid spacing must lie in 1–64 px (got " + std::to_string(options.grid_px) + ")";
    if (!isPowerOfTwo(options.window_px) || options.window_px < 8 || options.window_px > 64)
        return "window must be a power of two in 8–64 px (got " + std::to_string(options.window_px) + ")";
    if (options.spectrumSamples < 16 || options.spectrumSamples > (1 << 16))
        return "spectrum samples must lie in 16–65536 (got " + std::to_string(options.spectrumSamples) + ")";
    if (!(options.maxImageDensity > 0.0) || !std::isfinite(options.maxImageDensity))
        return OIIO::Strutil::fmt::format("the most image samples per pixel must be positive (got {})",
                                          options.maxImageDensity);
    if (!(options.quality > 0.0) || !std::isfinite(options.quality))
        return OIIO::Strutil::fmt::format("quality k must be positive (got {})", options.quality);
    if (options.maxLensSamples < 1)
        return "the most lens samples must be at least 1 (got " + std::to_string(options.maxLensSamples) + ")";
    return validateDepthInterpretation(options.samples.depth);
}

/// Window-local masks (n×n around (x, y)) of the pixels inside the image, and of those among them in the layer
/// of CoC `coc_px`.
struct WindowMasks {
    std::vector<uint8_t> inside, layer;
};

WindowMasks windowMasks(const VisibleSurfaces& s, int x, int y, int n, double coc_px)
{
    WindowMasks masks{std::vector<uint8_t>(size_t(n) * n, 0), std::vector<uint8_t>(size_t(n) * n, 0)};
    for (int j = 0; j < n; ++j)
        for (int i = 0; i < n; ++i) {
            const int qx = x - n / 2 + i, qy = y - n / 2 + j;
            if (qx < 0 || qy < 0 || qx >= s.colour.width || qy >= s.colour.height)
                continue;
            masks.inside[size_t(j) * n + i] = 1;
            masks.layer[size_t(j) * n + i] = sameLayer(s.coc_px[s.index(qx, qy)], coc_px) ? 1 : 0;
        }
    return masks;
}

/// The spectrum of a surface of CoC `coc_px` around (x, y): the input's, over the pixels of its layer, as
/// radiance rather than pixels, with the power its pixels could not hold.
RadialSpectrum surfaceSpectrum(const VisibleSurfaces& s, const SpectrumWindow& window, int x, int y, double coc_px,
                               double maxFrequency)
{
    const int n = window.size();
    const WindowMasks masks = windowMasks(s, x, y, n, coc_px);
    return withPowerPastNyquist(
        withoutPixelFilter(maskedPowerSpectrum(s.colour, window, x - n / 2, y - n / 2, masks.layer)), maxFrequency);
}

/// The spectrum of an occluder's visibility around (x, y): that of the indicator of its layer's pixels in the
/// window, with the power past Nyquist and the slower fall-off of a conservative blocker.
RadialSpectrum blockerSpectrum(const VisibleSurfaces& s, const SpectrumWindow& window, int x, int y, double coc_px,
                               double maxFrequency)
{
    const int n = window.size();
    const WindowMasks masks = windowMasks(s, x, y, n, coc_px);
    const PixelPlanes indicator{n, n, 1, std::vector<float>(masks.layer.begin(), masks.layer.end())};
    return withSlowerFallOff(
        withPowerPastNyquist(maskedPowerSpectrum(indicator, window, 0, 0, masks.inside), maxFrequency));
}

/// The image's power after the aperture in the rings of a `window_px` window.
std::vector<double> imageRings(const std::vector<FrequencySample>& samples, int window_px, int rings)
{
    std::vector<double> power(size_t(rings), 0.0);
    for (const FrequencySample& s : samples) {
        const size_t ring = std::min(size_t(std::lround(std::abs(s.spatial) * window_px)), size_t(rings) - 1);
        power[ring] += s.energy * aperturePower(s.angular);
    }
    return power;
}

/// The light-field spectrum of the primary ray of pixel (x, y): §3.2–3.4.
struct RayAnalysis {
    const VisibleSurfaces& surfaces;
    const OcclusionBuffer& occlusion;
    const SpectrumWindow& window;
    const FrequencyOptions& options;
    int ringWindow_px;
    const std::optional<LensSpread>& spread;

    /// An occluder as any surface behind it around (x, y) meets it: its layer's coverage of the footprint's cones,
    /// the step variance that coverage gives the whole footprint, its visibility's spectrum.
    struct OccluderView {
        const Occluder& occluder;
        ConeCoverage coverage;
        double footprintStep;
        RadialSpectrum blocker;
    };

    /// An occluder whose step the samples hold: its view, where its samples lie and the variance they add.
    struct OccluderPart {
        const OccluderView& view;
        size_t first, last;
        double variance;
    };

    GridPrediction operator()(int x, int y, std::atomic<long long>& occluderCount) const
    {
        const int footprint = options.grid_px - 1;
        const double coc = surfaces.coc_px[surfaces.index(x, y)];
        const std::vector<Occluder> occluders = occlusion.occludersOf(surfaces, x, y, footprint);
        occluderCount += (long long)occluders.size();
        std::vector<OccluderView> views;
        views.reserve(occluders.size());
        for (const Occluder& o : occluders) {
            ConeCoverage coverage(surfaces, x, y, o.coc_px, footprint);
            const double step = coverage.stepVariance(x, y, std::sqrt(2.0) * footprint);
            views.push_back({o, std::move(coverage), step,
                             blockerSpectrum(surfaces, window, x, y, o.coc_px, maxBandwidth(options))});
        }
        std::vector<FrequencySample> samples;
        std::vector<OccluderPart> parts;
        const SurfaceSamples surface = spectrumThrough(x, y, coc, views, samples, &parts);
        // σ²: the surface as the occluders convolve it, and each occluder's step, convolved by those after it.
        const double behind = lensVariance(samples.data(), samples.data() + surface.count);
        double variance = behind;
        for (OccluderPart& part : parts) {
            part.variance = lensVariance(samples.data() + part.first, samples.data() + part.last);
            variance += part.variance;
        }
        // ξ: the visible surface's, or the revealed one's where that is wider.
        const std::vector<FrequencySample> past = revealedSpectrum(x, y, coc, views);
        const double own = imageBandwidth(samples, 0.98), beyond = past.empty() ? 0.0 : imageBandwidth(past, 0.98);
        const std::vector<FrequencySample>& widest = beyond > own ? past : samples;
        GridPrediction p{x, y, std::min(std::max(own, beyond), maxBandwidth(options)), variance, 0.0, {}, {}};
        if (spread)
            p.spreadMean = spread->windowMean(surfaces, window, x, y, coc);
        if (!parts.empty())
            p.cellVariance =
                cellVariances(x, y, footprint, std::max(surface.variance, behind), surface.variance, parts);
        if (ringWindow_px > 0)
            p.rings = imageRings(widest, ringWindow_px, SpectrumWindow::ringsFor(ringWindow_px));
        return p;
    }

    /// How many samples the surface's spectrum took, and their variance over the lens before any occluder.
    struct SurfaceSamples {
        size_t count;
        double variance;
    };

    /// samples (empty) ← the light-field spectrum at the plane in focus of the surface of CoC `coc_px` around
    /// (x, y), convolved with each occluder of `views` (§3.3), and with `parts`, the occluders' steps that
    /// reach the footprint, where their samples lie.
    SurfaceSamples spectrumThrough(int x, int y, double coc_px, const std::vector<OccluderView>& views,
                                   std::vector<FrequencySample>& samples, std::vector<OccluderPart>* parts) const
    {
        addSurfaceSamples(samples, surfaceSpectrum(surfaces, window, x, y, coc_px, maxBandwidth(options)), coc_px,
                          options.spectrumSamples, hashPixel(x, y, 0x5eed, 0));
        const SurfaceSamples surface{samples.size(), lensVariance(samples)};
        for (size_t o = 0; o < views.size(); ++o) {
            const OccluderView& view = views[o];
            const size_t before = samples.size();
            addOccluder(samples, view.occluder.coc_px, view.occluder.contrast * view.footprintStep, view.blocker,
                        options.spectrumSamples, hashPixel(x, y, 0x5eed, uint32_t(o + 1)));
            if (parts && samples.size() > before)
                parts->push_back({view, before, samples.size(), 0.0});
        }
        return surface;
    }

    /// The spectrum of what lies past the visible surface's silhouette where that reaches the cone (empty if
    /// nothing does): the lens rays that pass the surface's edge see the farther surface, through the surface
    /// as an occluder (a blurred post before a sharp wall shows the wall's detail at the post's pixels). The
    /// paper's primary ray sees its visible surface only (§3.3.2); the depth map knows the one beside it.
    std::vector<FrequencySample> revealedSpectrum(int x, int y, double coc_px,
                                                  const std::vector<OccluderView>& views) const
    {
        std::vector<FrequencySample> past;
        const auto edge = std::find_if(views.begin(), views.end(), [&](const OccluderView& v) {
            return sameLayer(v.occluder.coc_px, coc_px);
        });
        if (edge != views.end())
            spectrumThrough(x, y, edge->occluder.revealed_coc_px, views, past, nullptr);
        return past;
    }

    /// σ² at each pixel of the footprint of (x, y), row by row: the step variance of each occluder at the pixel
    /// itself rather than the largest over the footprint (the share of the cone an edge covers changes within
    /// a pixel of it), its samples' variance being linear in it. Where no occluder's step reaches the pixel's
    /// cone, the lens sees the surface alone (`surfaceVariance`); where one does, the surface as the occluders
    /// convolve it (`behind`) and the steps.
    std::vector<float> cellVariances(int x, int y, int footprint, double behind, double surfaceVariance,
                                     const std::vector<OccluderPart>& parts) const
    {
        std::vector<float> cell;
        cell.reserve(size_t(2 * footprint + 1) * size_t(2 * footprint + 1));
        for (int py = y - footprint; py <= y + footprint; ++py)
            for (int px = x - footprint; px <= x + footprint; ++px) {
                double steps = 0.0;
                bool reached = false;
                for (const OccluderPart& part : parts) {
                    // Reach √½: where in its pixel the silhouette lies.
                    const double step = part.view.coverage.stepVariance(px, py, std::sqrt(0.5));
                    reached |= step > 0.0;
                    steps += part.variance / part.view.footprintStep * step;
                }
                cell.push_back(float(reached ? behind + steps : surfaceVariance));
            }
        return cell;
    }
};

}  // namespace

double maxBandwidth(const FrequencyOptions& options) { return 0.5 * std::sqrt(options.maxImageDensity); }

bool analyseGrid(const OIIO::ImageBuf& src, const Lens& lens, const FrequencyOptions& options, const OIIO::ROI& local,
                 int reach_px, int ringWindow_px, FrequencyGrid& grid, std::string* error, int nthreads)
{
    *error = validateLens(lens);
    if (error->empty())
        *error = checkOptions(options);
    if (!error->empty() || !readVisibleSurfaces(src, lens, options.samples, grid.surfaces, error, nthreads))
        return false;
    const OcclusionBuffer occlusion(grid.surfaces);
    const SpectrumWindow window(options.window_px);
    const int g = options.grid_px;
    grid.points.clear();
    for (int y = g / 2; y < grid.surfaces.colour.height; y += g)
        for (int x = g / 2; x < grid.surfaces.colour.width; x += g)
            if (x >= local.xbegin - reach_px && x < local.xend + reach_px && y >= local.ybegin - reach_px
                && y < local.yend + reach_px)
                grid.points.push_back({x, y, 0.0, 0.0, 0.0, {}, {}});
    grid.spread.reset();
    if (ringWindow_px == 0) {
        const int margin = reach_px + options.window_px / 2;
        grid.spread.emplace(grid.surfaces,
                            OIIO::roi_intersection(OIIO::ROI(local.xbegin - margin, local.xend + margin,
                                                             local.ybegin - margin, local.yend + margin),
                                                   OIIO::ROI(0, grid.surfaces.colour.width, 0,
                                                             grid.surfaces.colour.height)),
                            nthreads);
    }
    std::atomic<long long> occluders{0};
    const RayAnalysis analyse{grid.surfaces, occlusion, window, options, ringWindow_px, grid.spread};
    Progress done(options.progress, int64_t(grid.points.size()));
    OIIO::parallel_for(int64_t(0), int64_t(grid.points.size()), [&](int64_t i) {
        grid.points[size_t(i)] = analyse(grid.points[size_t(i)].x, grid.points[size_t(i)].y, occluders);
        done.add(1);
    }, parallelItems(nthreads));
    grid.silhouettes = (long long)occlusion.silhouettes();
    grid.occluders = occluders.load();
    return true;
}

}  // namespace focus::detail
