// §4.1's measurement of image bandwidth: the 98th percentile of a windowed FFT around each pixel (Fig. 6).
#include "focus/frequency.h"

#include <OpenImageIO/parallel.h>

#include "math/fft_float.h"
#include "frequency/maps.h"
#include "util/parallel.h"
#include "frequency/spectrum.h"

namespace focus {

namespace {

/// R, G, B of `image`, or an empty list.
std::vector<int> rgbChannels(const OIIO::ImageSpec& spec)
{
    std::vector<int> channels;
    for (const char* name : {"R", "G", "B"})
        if (spec.channelindex(name) >= 0)
            channels.push_back(spec.channelindex(name));
    return channels.size() == 3 ? channels : std::vector<int>{};
}

}  // namespace

bool measureBandwidth(OIIO::ImageBuf& dst, const OIIO::ImageBuf& render, const OIIO::ImageBuf& renderAgain,
                      int window_px, OIIO::ROI roi, int nthreads)
{
    const OIIO::ROI data = render.roi();
    const std::vector<int> channels = rgbChannels(render.spec()), channelsAgain = rgbChannels(renderAgain.spec());
    if (!detail::isPowerOfTwo(window_px) || window_px < 8 || window_px > 64 || channels.empty()
        || channelsAgain.empty() || render.deep() || renderAgain.deep() || renderAgain.xbegin() != data.xbegin
        || renderAgain.xend() != data.xend || renderAgain.ybegin() != data.ybegin || renderAgain.yend() != data.yend) {
        dst.errorfmt("measureBandwidth: needs two flat renders of one data window with R, G, B and a power-of-two "
                     "window of 8–64 px (got {})", window_px);
        return false;
    }
    const int half = window_px / 2;
    const OIIO::ROI interior(data.xbegin + half, data.xend - half + 1, data.ybegin + half, data.yend - half + 1);
    roi = OIIO::roi_intersection(roi.defined() ? roi : interior, interior);
    if (roi.width() <= 0 || roi.height() <= 0) {
        dst.errorfmt("measureBandwidth: no pixel of the request has its {} px window inside the image", window_px);
        return false;
    }
    const detail::PixelPlanes a = detail::pixelPlanes(render, channels);
    const detail::PixelPlanes b = detail::pixelPlanes(renderAgain, channelsAgain);
    const detail::SpectrumWindow window(window_px);
    OIIO::ImageBuf out(detail::mapSpec(render.spec(), roi, {"bandwidth"}));
    OIIO::parallel_for(int64_t(roi.ybegin), int64_t(roi.yend), [&](int64_t y) {
        for (int x = roi.xbegin; x < roi.xend; ++x) {
            const detail::RadialSpectrum s = detail::crossPowerSpectrum(
                a, b, window, x - half - data.xbegin, int(y) - half - data.ybegin);
            const float xi = float(detail::powerPercentile(s, 0.98));
            out.setpixel(x, int(y), &xi, 1);
        }
    }, detail::parallelItems(nthreads));
    dst = std::move(out);
    return true;
}

}  // namespace focus
