#include "detail/importance_sampling.h"

#include <OpenImageIO/parallel.h>

#include <cmath>

#include "detail/parallel.h"
#include "detail/sampling.h"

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

ImageSamples drawImageSamples(const std::function<double(int, int)>& density, const OIIO::ROI& roi, uint32_t seed,
                              int nthreads)
{
    std::vector<std::vector<Imath::V2d>> rows(size_t(roi.height()));
    OIIO::parallel_for(int64_t(roi.ybegin), int64_t(roi.yend), [&](int64_t y64) {
        const int y = int(y64);
        std::vector<Imath::V2d>& row = rows[size_t(y - roi.ybegin)];
        for (int x = roi.xbegin; x < roi.xend; ++x) {
            const double rho = std::max(0.0, density(x, y));
            const double whole = std::floor(rho);
            const int count = int(whole) + (rho - whole > bayerThreshold(x, y) ? 1 : 0);
            const uint32_t pattern = hashPixel(x, y, seed, 3);
            for (int s = 0; s < count; ++s)
                row.push_back(Imath::V2d(x, y) + correlatedMultiJitter(s, count, pattern));
        }
    }, parallelItems(nthreads));
    ImageSamples samples;
    for (const std::vector<Imath::V2d>& row : rows) {
        samples.rowStart.push_back(samples.positions.size());
        samples.positions.insert(samples.positions.end(), row.begin(), row.end());
    }
    samples.rowStart.push_back(samples.positions.size());
    return samples;
}

}  // namespace focus::detail
