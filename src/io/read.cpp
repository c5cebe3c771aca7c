#include "focus/read.h"

#include <OpenImageIO/imagebufalgo.h>
#include <OpenImageIO/strutil.h>

#include "focus/defocus.h"

namespace focus {

int findDepthAovChannel(const OIIO::ImageSpec& spec, const std::string& requested, std::string* error)
{
    if (requested.empty() && spec.nchannels == 1)
        return 0;  // a depth AOV of one channel, whatever its name ("Y", "R", "depth")
    return findDepthChannel(spec, requested, error);
}

namespace {

std::string windows(const OIIO::ImageSpec& spec)
{
    return OIIO::Strutil::fmt::format("data window {}x{}{:+d}{:+d}, display window {}x{}{:+d}{:+d}", spec.width,
                                      spec.height, spec.x, spec.y, spec.full_width, spec.full_height, spec.full_x,
                                      spec.full_y);
}

}  // namespace

bool attachDepth(OIIO::ImageBuf& dst, const OIIO::ImageBuf& image, const OIIO::ImageBuf& depthImage,
                 const std::string& channel, int nthreads)
{
    const OIIO::ImageSpec &a = image.spec(), &b = depthImage.spec();
    if (image.deep() || depthImage.deep()) {
        dst.errorfmt("attachDepth: deep images carry their own Z per sample");
        return false;
    }
    auto samePixels = [](const OIIO::ROI& p, const OIIO::ROI& q) {
        return p.xbegin == q.xbegin && p.xend == q.xend && p.ybegin == q.ybegin && p.yend == q.yend;
    };
    if (!samePixels(a.roi(), b.roi()) || !samePixels(a.roi_full(), b.roi_full())) {
        dst.errorfmt("the depth image does not match the image: {} against {}", windows(b), windows(a));
        return false;
    }
    std::string error;
    const int source = findDepthAovChannel(b, channel, &error);
    if (source < 0) {
        dst.errorfmt("the depth image has {}", error);
        return false;
    }
    // The depth image's channel after the image's, then back into the place of the image's own Z if it had one.
    OIIO::ImageBuf depth = OIIO::ImageBufAlgo::channels(depthImage, 1, {source}, {}, {"Z"}, false, nthreads);
    OIIO::ImageBuf joined = OIIO::ImageBufAlgo::channel_append(image, depth, {}, nthreads);
    const int existing = a.channelindex("Z");
    if (!joined.has_error() && existing >= 0) {
        std::vector<int> order;
        for (int c = 0; c < a.nchannels; ++c)
            order.push_back(c == existing ? a.nchannels : c);
        joined = OIIO::ImageBufAlgo::channels(joined, a.nchannels, order, {}, a.channelnames, false, nthreads);
    }
    if (joined.has_error()) {
        dst.errorfmt("{}", joined.geterror());
        return false;
    }
    OIIO::ImageSpec spec = joined.spec();
    spec.z_channel = spec.channelindex("Z");
    spec.set_format(OIIO::TypeFloat);
    dst.reset(spec);
    return OIIO::ImageBufAlgo::copy(dst, joined, OIIO::TypeUnknown, {}, nthreads);
}

}  // namespace focus
