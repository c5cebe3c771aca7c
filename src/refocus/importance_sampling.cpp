#include "refocus/importance_sampling.h"

#include <OpenImageIO/parallel.h>

#include <algorithm>
#include <cmath>
#include <numeric>
#include <utility>

#include "util/parallel.h"

namespace focus::detail {

double bayerThreshold(int x, int y)
{
    // Bit i of x and y, from the lowest, becomes the pair of bits of rank 5 − i of the index: the finest
    // position decides the coarsest threshold, which spreads consecutive thresholds over the whole matrix.
    constexpr int kLevels = 6;
    uint32_t index = 0;
    for (int bit = 0; bit < kLevels; ++bit) {
        const uint32_t xb = uint32_t(x >> bit) & 1u, yb = uint32_t(y >> bit) & 1u;
        index = (index << 2) | ((xb ^ yb) << 1) | yb;
    }
    return (index + 0.5) / double(1u << (2 * kLevels));
}

long long ImageSamples::total() const { return std::accumulate(counts.begin(), counts.end(), 0LL); }

std::vector<Imath::V2d> ImageSamples::centres() const
{
    std::vector<Imath::V2d> centres;
    centres.reserve(pixels.size());
    for (const Imath::V2i& p : pixels)
        centres.emplace_back(p.x + 0.5, p.y + 0.5);
    return centres;
}

ImageSamples drawImageSamples(const std::function<double(int, int)>& density, const OIIO::ROI& roi, int nthreads)
{
    std::vector<std::vector<std::pair<int, int>>> rows(size_t(roi.height()));  // (x, count) of sampled pixels
    OIIO::parallel_for(int64_t(roi.ybegin), int64_t(roi.yend), [&](int64_t y64) {
        const int y = int(y64);
        for (int x = roi.xbegin; x < roi.xend; ++x) {
            const double rho = std::max(0.0, density(x, y));
            const double whole = std::floor(rho);
            const int count = int(whole) + (rho - whole > bayerThreshold(x, y) ? 1 : 0);
            if (count > 0)
                rows[size_t(y - roi.ybegin)].emplace_back(x, count);
        }
    }, parallelItems(nthreads));
    ImageSamples samples;
    for (size_t row = 0; row < rows.size(); ++row) {
        samples.rowStart.push_back(samples.pixels.size());
        for (const auto& [x, count] : rows[row]) {
            samples.pixels.emplace_back(x, roi.ybegin + int(row));
            samples.counts.push_back(count);
        }
    }
    samples.rowStart.push_back(samples.pixels.size());
    return samples;
}

}  // namespace focus::detail
