#include "refocus/reconstruction_check.h"

#include <OpenImageIO/parallel.h>

#include <algorithm>

#include "refocus/gaussian_splat.h"
#include "util/parallel.h"
#include "util/roi_index.h"

namespace focus::detail {

std::vector<Imath::V2i> missedByReconstruction(const OIIO::ImageBuf& proxy, const ImageSamples& samples,
                                               int neighbours, const std::function<double(int, int)>& tolerance,
                                               const OIIO::ROI& roi, int nthreads)
{
    const int nch = proxy.nchannels();
    if (samples.pixels.empty())
        return {};
    const std::vector<Imath::V2d> positions = samples.centres();
    std::vector<float> values(samples.pixels.size() * size_t(nch));
    for (size_t i = 0; i < samples.pixels.size(); ++i) {
        const Imath::V2i& p = samples.pixels[i];
        const float* value = static_cast<const float*>(proxy.pixeladdr(p.x, p.y));
        std::copy(value, value + nch, values.begin() + std::ptrdiff_t(i * size_t(nch)));
    }
    // Only the pixels without a sample of their own: one with keeps its value (to 10⁻⁷ of a neighbour's).
    std::vector<bool> sampled(size_t(roi.npixels()), false);
    for (const Imath::V2i& p : samples.pixels)
        sampled[pixelIndex(roi, p.x, p.y)] = true;
    const ScatteredSamples rebuilt(positions, values, nch, neighbours, roi);
    std::vector<std::vector<Imath::V2i>> rows(size_t(roi.height()));
    OIIO::parallel_for(int64_t(roi.ybegin), int64_t(roi.yend), [&](int64_t y64) {
        const int y = int(y64);
        ScatteredSamples::Scratch scratch;
        std::vector<float> guess(static_cast<size_t>(nch));
        for (int x = roi.xbegin; x < roi.xend; ++x) {
            if (sampled[pixelIndex(roi, x, y)])
                continue;
            rebuilt.rebuild(x, y, guess.data(), scratch);
            const float* truth = static_cast<const float*>(proxy.pixeladdr(x, y));
            double meanSquare = 0.0;
            for (int c = 0; c < nch; ++c)
                meanSquare += double(guess[size_t(c)] - truth[c]) * double(guess[size_t(c)] - truth[c]) / nch;
            if (meanSquare > tolerance(x, y))
                rows[size_t(y - roi.ybegin)].emplace_back(x, y);
        }
    }, parallelItems(nthreads));
    std::vector<Imath::V2i> missed;
    for (const std::vector<Imath::V2i>& row : rows)
        missed.insert(missed.end(), row.begin(), row.end());
    return missed;
}

}  // namespace focus::detail
