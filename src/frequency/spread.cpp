#include "frequency/spread.h"

#include <OpenImageIO/parallel.h>

#include <algorithm>
#include <cmath>

#include "util/parallel.h"
#include "util/sampling.h"
#include "util/roi_index.h"

namespace focus::detail {

namespace {

/// 16 points on the unit disc, stratified (a correlated multi-jittered pattern), the same for every pixel and
/// drawn once: drawing them per pixel cost more than the rest of the spread together, and 32 or 64 on the wider
/// discs moved no sample scene's bound or median by more than noise, at up to 4× the cost.
const std::vector<Imath::V2d>& discPoints()
{
    static const std::vector<Imath::V2d> points = [] {
        std::vector<Imath::V2d> p;
        for (int k = 0; k < 16; ++k)
            p.push_back(concentricDisc(correlatedMultiJitter(k, 16, 0x5b7ead)));
        return p;
    }();
    return points;
}

/// out ← the colour at (x, y) reconstructed bilinearly from the pixels of the layer of CoC `coc_px` (weights
/// renormalised over them: another layer's colour is no part of this surface's texture), pixel centres at
/// half-integers. False where none of the four is on the layer.
bool bilinearOnLayer(const VisibleSurfaces& s, double x, double y, double coc_px, std::vector<double>& out)
{
    x -= 0.5, y -= 0.5;
    const int x0 = int(std::floor(x)), y0 = int(std::floor(y));
    const double fx = x - x0, fy = y - y0;
    std::fill(out.begin(), out.end(), 0.0);
    double weights = 0.0;
    for (int j = 0; j < 2; ++j)
        for (int i = 0; i < 2; ++i) {
            const int qx = std::clamp(x0 + i, 0, s.colour.width - 1), qy = std::clamp(y0 + j, 0, s.colour.height - 1);
            const double w = (i ? fx : 1 - fx) * (j ? fy : 1 - fy);
            if (w <= 0.0 || !sameLayer(s.coc_px[s.index(qx, qy)], coc_px))
                continue;
            for (size_t c = 0; c < out.size(); ++c)
                out[c] += w * s.colour.at(qx, qy, int(c));
            weights += w;
        }
    if (weights <= 0.0)
        return false;
    for (double& v : out)
        v /= weights;
    return true;
}

/// Sums of a disc's colours and of their squares, and one colour, per channel: a row's scratch.
struct SpreadScratch {
    std::vector<double> sum, squares, colour;
    explicit SpreadScratch(int channels) : sum(size_t(channels)), squares(size_t(channels)), colour(size_t(channels)) {}
};

/// The spread over the CoC disc of pixel (x, y): the variance of the points of its layer, mean over channels.
float discSpread(const VisibleSurfaces& s, int x, int y, SpreadScratch& scratch)
{
    const double coc = s.coc_px[s.index(x, y)], radius = 0.5 * std::abs(coc);
    const int C = s.colour.channels;
    if (radius < 1e-3 || C == 0)  // in focus: every point is the pixel's centre
        return 0.0f;
    std::vector<double>&sum = scratch.sum, &squares = scratch.squares, &colour = scratch.colour;
    std::fill(sum.begin(), sum.end(), 0.0), std::fill(squares.begin(), squares.end(), 0.0);
    int points = 0;
    for (const Imath::V2d& u : discPoints()) {
        const double px = x + 0.5 + radius * u.x, py = y + 0.5 + radius * u.y;
        const int ix = std::clamp(int(std::floor(px)), 0, s.colour.width - 1);
        const int iy = std::clamp(int(std::floor(py)), 0, s.colour.height - 1);
        if (!sameLayer(s.coc_px[s.index(ix, iy)], coc) || !bilinearOnLayer(s, px, py, coc, colour))
            continue;
        for (size_t c = 0; c < size_t(C); ++c)
            sum[c] += colour[c], squares[c] += colour[c] * colour[c];
        ++points;
    }
    if (points < 2)
        return 0.0f;
    double variance = 0.0;
    for (int c = 0; c < C; ++c)
        variance += (squares[size_t(c)] - sum[size_t(c)] * sum[size_t(c)] / points) / (points - 1);
    return float(std::max(0.0, variance / C));
}

}  // namespace

LensSpread::LensSpread(const VisibleSurfaces& surfaces, const OIIO::ROI& box, int nthreads)
    : box_(box), spread_(size_t(std::max(0, int(box.npixels()))), 0.0f)
{
    OIIO::parallel_for(int64_t(box.ybegin), int64_t(box.yend), [&](int64_t y) {
        SpreadScratch scratch(surfaces.colour.channels);
        for (int x = box.xbegin; x < box.xend; ++x)
            spread_[pixelIndex(box, x, y)] =
                discSpread(surfaces, x, int(y), scratch);
    }, parallelItems(nthreads));
}

double LensSpread::windowMean(const VisibleSurfaces& surfaces, const SpectrumWindow& window, int x, int y,
                              double coc_px) const
{
    const int n = window.size();
    double weights = 0.0, sum = 0.0;
    for (int j = 0; j < n; ++j)
        for (int i = 0; i < n; ++i) {
            const int qx = x - n / 2 + i, qy = y - n / 2 + j;
            if (!box_.contains(qx, qy) || !sameLayer(surfaces.coc_px[surfaces.index(qx, qy)], coc_px))
                continue;
            weights += window.weight(i, j);
            sum += window.weight(i, j) * at(qx, qy);
        }
    return weights > 0.0 ? sum / weights : 0.0;
}

double LensSpread::raise(int x, int y, double windowMean) const
{
    return windowMean > 0.0 ? std::clamp(at(x, y) / windowMean, 1.0, kMostRaise) : 1.0;
}

}  // namespace focus::detail
