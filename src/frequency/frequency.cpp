// The frequency maps of Soler et al. 2009: the grid's predictions splatted with a per-pixel max (§3.1).
#include "focus/frequency.h"

#include <OpenImageIO/timer.h>

#include <algorithm>
#include <cmath>

#include "frequency/grid.h"
#include "frequency/maps.h"
#include "util/roi_index.h"

namespace focus {

namespace {

/// dst ← the four maps of `local` (data-window coordinates), each pixel the largest ξ and σ² (at the pixel,
/// raised where its own spread exceeds the window's) of the grid pixels less than a spacing away: the corners of
/// its grid cell.
void splat(OIIO::ImageBuf& dst, const detail::FrequencyGrid& frequencyGrid, const FrequencyOptions& options,
           const OIIO::ROI& local)
{
    const std::vector<detail::GridPrediction>& grid = frequencyGrid.points;
    const detail::LensSpread& spread = *frequencyGrid.spread;
    const int w = local.width(), h = local.height(), g = options.grid_px;
    std::vector<double> bandwidth(size_t(w) * h, 0.0), variance(size_t(w) * h, 0.0);
    for (const detail::GridPrediction& p : grid)
        for (int y = std::max(local.ybegin, p.y - g + 1); y < std::min(local.yend, p.y + g); ++y)
            for (int x = std::max(local.xbegin, p.x - g + 1); x < std::min(local.xend, p.x + g); ++x) {
                const size_t i = detail::pixelIndex(local, x, y);
                bandwidth[i] = std::max(bandwidth[i], p.bandwidth);
                variance[i] = std::max(variance[i], p.varianceAt(x, y, g) * spread.raise(x, y, p.spreadMean));
            }
    const OIIO::ImageSpec& spec = dst.spec();
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) {
            const size_t i = size_t(y) * w + x;
            const double xi = bandwidth[i], sigma2 = variance[i];
            const float pixel[4] = {float(xi), float(4.0 * xi * xi),  // eq. 5, per pixel
                                    float(sigma2), float(lensSampleCount(sigma2, options))};
            dst.setpixel(spec.x + x, spec.y + y, pixel, 4);
        }
}

}  // namespace

int lensSampleCount(double variance, const FrequencyOptions& options)
{
    // Less a hair before rounding up: k·(σ²)^(1/1.5) that is a whole number in exact arithmetic stays one.
    const double n = std::ceil(options.quality * std::pow(std::max(0.0, variance), 1.0 / 1.5) - 1e-9);
    return int(std::clamp(n, 1.0, double(std::max(1, options.maxLensSamples))));
}

bool frequencyMaps(OIIO::ImageBuf& dst, const OIIO::ImageBuf& src, const Lens& givenLens,
                   const FrequencyOptions& options, OIIO::ROI roi, int nthreads)
{
    OIIO::Timer timer;
    const Lens lens = lensForImage(givenLens, src.spec().full_width, src.spec().full_height);
    const OIIO::ROI data = src.roi();
    roi = roi.defined() ? OIIO::roi_intersection(roi, data) : data;
    const OIIO::ROI local(roi.xbegin - data.xbegin, roi.xend - data.xbegin, roi.ybegin - data.ybegin,
                          roi.yend - data.ybegin);
    detail::FrequencyGrid grid;
    std::string why;
    if (!detail::analyseGrid(src, lens, options, local, options.grid_px - 1, 0, grid, &why, nthreads)) {
        dst.errorfmt("frequencyMaps: {}", why);
        return false;
    }
    OIIO::ImageBuf maps(detail::mapSpec(src.spec(), roi, {"bandwidth", "density", "lensvariance", "lenssamples"}));
    splat(maps, grid, options, local);
    dst = std::move(maps);
    if (options.stats)
        *options.stats = {int(grid.points.size()), grid.silhouettes, grid.occluders, timer()};
    return true;
}

}  // namespace focus
