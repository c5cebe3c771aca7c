// The grid's predicted image spectra pooled under the measurement's window (Soler et al. 2009 §4.1, Fig. 6).
#include "focus/frequency.h"

#include <OpenImageIO/parallel.h>

#include "math/fft_float.h"
#include "frequency/grid.h"
#include "frequency/maps.h"
#include "util/parallel.h"
#include "frequency/spectrum.h"

namespace focus {

namespace {

/// Grid points by lattice position (x = g/2 + i·g), −1 where the grid kept none.
struct Lattice {
    int g, columns, rows;
    std::vector<int> index;

    Lattice(const std::vector<detail::GridPrediction>& points, int grid_px, int width, int height)
        : g(grid_px), columns((width + grid_px - 1) / grid_px), rows((height + grid_px - 1) / grid_px),
          index(size_t(columns) * rows, -1)
    {
        for (size_t k = 0; k < points.size(); ++k)
            index[size_t(points[k].y / g) * columns + points[k].x / g] = int(k);
    }
};

}  // namespace

bool predictWindowedBandwidth(OIIO::ImageBuf& dst, const OIIO::ImageBuf& src, const Lens& lens,
                              const FrequencyOptions& options, int window_px, OIIO::ROI roi, int nthreads)
{
    if (!detail::isPowerOfTwo(window_px) || window_px < 8 || window_px > 64) {
        dst.errorfmt("predictWindowedBandwidth: the window must be a power of two in 8–64 px (got {})", window_px);
        return false;
    }
    const OIIO::ROI data = src.roi();
    roi = roi.defined() ? OIIO::roi_intersection(roi, data) : data;
    const OIIO::ROI local(roi.xbegin - data.xbegin, roi.xend - data.xbegin, roi.ybegin - data.ybegin,
                          roi.yend - data.ybegin);
    const int half = window_px / 2;
    detail::FrequencyGrid grid;
    std::string why;
    if (!detail::analyseGrid(src, lens, options, local, half, window_px, grid, &why, nthreads)) {
        dst.errorfmt("predictWindowedBandwidth: {}", why);
        return false;
    }
    const Lattice lattice(grid.points, options.grid_px, grid.surfaces.colour.width, grid.surfaces.colour.height);
    const detail::SpectrumWindow window(window_px);
    OIIO::ImageBuf out(detail::mapSpec(src.spec(), roi, {"bandwidth"}));
    OIIO::parallel_for(int64_t(local.ybegin), int64_t(local.yend), [&](int64_t y) {
        for (int x = local.xbegin; x < local.xend; ++x) {
            detail::RadialSpectrum pooled{window_px, std::vector<double>(size_t(window.rings()), 0.0)};
            const int g = lattice.g, j1 = std::min(lattice.rows - 1, (int(y) + half) / g);
            const int i1 = std::min(lattice.columns - 1, (x + half) / g);
            for (int j = std::max(0, (int(y) - half) / g); j <= j1; ++j)
                for (int i = std::max(0, (x - half) / g); i <= i1; ++i) {
                    const int k = lattice.index[size_t(j) * lattice.columns + i];
                    if (k < 0)
                        continue;
                    const detail::GridPrediction& p = grid.points[size_t(k)];
                    const int wi = p.x - x + half, wj = p.y - int(y) + half;
                    if (wi < 0 || wj < 0 || wi >= window_px || wj >= window_px)
                        continue;
                    const double w2 = window.weight(wi, wj) * window.weight(wi, wj);
                    for (size_t r = 0; r < pooled.power.size(); ++r)
                        pooled.power[r] += w2 * p.rings[r];
                }
            const float xi = float(detail::powerPercentile(pooled, 0.98));
            out.setpixel(data.xbegin + x, data.ybegin + int(y), &xi, 1);
        }
    }, detail::parallelItems(nthreads));
    dst = std::move(out);
    return true;
}

}  // namespace focus
