// Logarithmic previews of frequency maps (Soler et al. 2009 Fig. 12(d)(e)).
#include "focus/frequency.h"

#include <OpenImageIO/imagebufalgo_util.h>

#include <algorithm>
#include <cmath>

#include "frequency/maps.h"

namespace focus {

bool logToneMap(OIIO::ImageBuf& dst, const OIIO::ImageBuf& src, int channel, double maxValue, double decades,
                OIIO::ROI roi, int nthreads)
{
    if (src.deep() || channel < 0 || channel >= src.nchannels() || !(maxValue > 0.0) || !std::isfinite(maxValue)
        || !(decades > 0.0) || decades > 30.0) {
        dst.errorfmt("logToneMap: needs a flat image, one of its channels, a positive finite maximum and 0–30 decades");
        return false;
    }
    roi = roi.defined() ? OIIO::roi_intersection(roi, src.roi()) : src.roi();
    OIIO::ImageBuf out(detail::mapSpec(src.spec(), roi, {"Y"}));
    const double scale = maxValue * std::pow(10.0, -decades), top = std::log1p(maxValue / scale);
    OIIO::ImageBufAlgo::parallel_image(roi, OIIO::paropt(nthreads), [&](OIIO::ROI tile) {
        for (int y = tile.ybegin; y < tile.yend; ++y)
            for (int x = tile.xbegin; x < tile.xend; ++x) {
                const double v = std::max(0.0, double(src.getchannel(x, y, 0, channel)));
                const float grey = float(std::clamp(std::log1p(v / scale) / top, 0.0, 1.0));
                out.setpixel(x, y, &grey, 1);
            }
    });
    dst = std::move(out);
    return true;
}

}  // namespace focus
