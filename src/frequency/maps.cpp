#include "frequency/maps.h"

namespace focus::detail {

OIIO::ImageSpec mapSpec(const OIIO::ImageSpec& source, const OIIO::ROI& roi, const std::vector<std::string>& channels)
{
    OIIO::ImageSpec spec = source;
    spec.deep = false;
    spec.x = roi.xbegin;
    spec.y = roi.ybegin;
    spec.z = 0;
    spec.width = roi.width();
    spec.height = roi.height();
    spec.depth = 1;
    spec.set_format(OIIO::TypeFloat);
    spec.channelformats.clear();
    spec.nchannels = int(channels.size());
    spec.channelnames = channels;
    spec.alpha_channel = spec.z_channel = -1;
    return spec;
}

}  // namespace focus::detail
