// How far a benchmark's output lies from its reference, in the units the targets use.
#pragma once
#include <OpenImageIO/imagebufalgo.h>

#include <utility>

namespace focus::bench {

/// Colour RMSE and largest error of `image` against `reference`, over the reference's mean colour.
inline std::pair<double, double> accuracy(const OIIO::ImageBuf& image, const OIIO::ImageBuf& reference)
{
    const OIIO::ROI rgb(reference.xbegin(), reference.xend(), reference.ybegin(), reference.yend(), 0, 1, 0, 3);
    const auto stats = OIIO::ImageBufAlgo::computePixelStats(reference, rgb);
    const double mean = (stats.avg[0] + stats.avg[1] + stats.avg[2]) / 3.0;
    const auto cmp = OIIO::ImageBufAlgo::compare(image, reference, 0.0f, 0.0f, rgb);
    return {cmp.rms_error / mean, cmp.maxerror / mean};
}

}  // namespace focus::bench
