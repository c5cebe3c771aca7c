#include "defocus/opacity.h"

#include <algorithm>

#include <OpenImageIO/deepdata.h>
#include <OpenImageIO/parallel.h>
#include <OpenImageIO/strutil.h>

#include "focus/defocus.h"
#include "util/parallel.h"
#include "util/roi_index.h"

namespace focus::detail {
namespace {

/// The channels of light of src: all but depth and data.
std::vector<int> lightChannels(const OIIO::ImageSpec& spec, const DataChannels& dataChannels)
{
    std::vector<int> light;
    for (int c = 0; c < spec.nchannels; ++c)
        if (c != spec.z_channel && !dataChannels.contains(spec.channel_name(c)))
            light.push_back(c);
    return light;
}

/// The alpha of pixel (x, y) of src's data window, a deep pixel's samples composited front to back. A flat image
/// without alpha holds an opaque sample where a channel of light (`light`) is not zero, none elsewhere
/// (toDeepSamples).
float flattenedAlpha(const OIIO::ImageBuf& src, int alphaChannel, const std::vector<int>& light, int x, int y)
{
    if (!src.deep() && alphaChannel < 0) {
        for (int c : light)
            if (src.getchannel(x, y, 0, c) != 0.0f)
                return 1.0f;
        return 0.0f;
    }
    if (!src.deep())
        return src.getchannel(x, y, 0, alphaChannel);
    const OIIO::DeepData& deep = *src.deepdata();
    const int64_t pixel = src.pixelindex(x, y, 0, true);
    float transmittance = 1.0f;
    for (int s = 0, n = deep.samples(pixel); s < n; ++s)
        transmittance *= 1.0f - std::clamp(deep.deep_value(pixel, alphaChannel, s), 0.0f, 1.0f);
    return 1.0f - transmittance;
}

/// (W + 1) × (H + 1) running counts of src's pixels that are not opaque: count[y][x] holds those of
/// [0, x) × [0, y) of the data window, so any rectangle's is four look-ups.
std::vector<uint32_t> transparentCounts(const OIIO::ImageBuf& src, int alphaChannel, const DataChannels& dataChannels,
                                        int nthreads)
{
    const OIIO::ROI data = src.roi();
    const size_t W = size_t(data.width()) + 1, H = size_t(data.height()) + 1;
    const std::vector<int> light = lightChannels(src.spec(), dataChannels);  // once: names are matched as strings
    std::vector<uint32_t> count(W * H, 0);
    OIIO::parallel_for(int64_t(data.ybegin), int64_t(data.yend), [&](int64_t y) {
        uint32_t* counts = &count[size_t(y - data.ybegin + 1) * W];
        for (int x = data.xbegin; x < data.xend; ++x)
            counts[x - data.xbegin + 1] =
                counts[x - data.xbegin] + (flattenedAlpha(src, alphaChannel, light, x, int(y)) < kOpaqueAlpha ? 1 : 0);
    }, parallelItems(nthreads));
    for (size_t y = 1; y < H; ++y)
        for (size_t x = 0; x < W; ++x)
            count[y * W + x] += count[(y - 1) * W + x];
    return count;
}

/// The channel the samples take as alpha (samples.cpp): the first "A" or "layer.A"; −1 when none.
int alphaChannelOf(const OIIO::ImageSpec& spec)
{
    for (int c = 0; c < spec.nchannels; ++c)
        if (spec.channelnames[size_t(c)] == "A" || OIIO::Strutil::ends_with(spec.channelnames[size_t(c)], ".A"))
            return c;
    return -1;
}

}  // namespace

std::vector<uint8_t> opaqueSupport(const OIIO::ImageBuf& src, int supersample, const OIIO::ROI& region, int reach_px,
                                   const DataChannels& dataChannels, int nthreads)
{
    std::vector<uint8_t> opaque(region.npixels(), 0);
    const int alphaChannel = alphaChannelOf(src.spec());
    if (alphaChannel < 0 && src.deep())
        return opaque;
    const std::vector<uint32_t> count = transparentCounts(src, alphaChannel, dataChannels, nthreads);
    // Within the display window, a pixel outside the data window holds nothing; beyond the display window the
    // in-fill continues the frame's edge, so there the edge pixels stand for the world outside.
    const OIIO::ROI data = src.roi(), display = src.roi_full();
    const size_t W = size_t(data.width()) + 1;
    const int s = supersample;
    OIIO::parallel_for(int64_t(region.ybegin), int64_t(region.yend), [&](int64_t row) {
        const int y = int(row);
        const int y0 = std::max(display.ybegin, y * s - reach_px), y1 = std::min(display.yend, (y + 1) * s + reach_px);
        for (int x = region.xbegin; x < region.xend; ++x) {
            const int x0 = std::max(display.xbegin, x * s - reach_px);
            const int x1 = std::min(display.xend, (x + 1) * s + reach_px);
            if (x0 >= x1 || y0 >= y1 || x0 < data.xbegin || x1 > data.xend || y0 < data.ybegin || y1 > data.yend)
                continue;
            const auto at = [&](int cx, int cy) { return count[size_t(cy - data.ybegin) * W + size_t(cx - data.xbegin)]; };
            opaque[pixelIndex(region, x, y)] = at(x1, y1) - at(x0, y1) - at(x1, y0) + at(x0, y0) == 0 ? 1 : 0;
        }
    }, parallelItems(nthreads));
    return opaque;
}

}  // namespace focus::detail
