#include "focus/non_finite.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <mutex>
#include <type_traits>
#include <vector>

#include <OpenImageIO/deepdata.h>
#include <OpenImageIO/parallel.h>

#include "focus/defocus.h"

namespace focus {

std::optional<NonFinitePolicy> parseNonFinitePolicy(const std::string& name)
{
    if (name == "drop")
        return NonFinitePolicy::Drop;
    if (name == "clamp")
        return NonFinitePolicy::Clamp;
    return std::nullopt;
}

namespace {

/// One pixel of a flat float image; Value is float or const float.
template <class Value>
struct FlatSample {
    Value* pixel;
    float get(int c) const { return pixel[c]; }
    void set(int c, float v) const { pixel[c] = v; }
};

/// One sample of a deep image; Deep is DeepData or const DeepData.
template <class Deep>
struct DeepSample {
    Deep* deep;
    int64_t pixel;
    int sample;
    float get(int c) const { return deep->deep_value(pixel, c, sample); }
    void set(int c, float v) const { deep->set_deep_value(pixel, c, sample, v); }
};

/// visit(sample) for every sample of pixels [begin, end) of `image` (flat: each pixel; its pixels must be local
/// contiguous float). Buf is ImageBuf or const ImageBuf, so one walk serves reading and fixing.
template <class Buf, class Visit>
void forEachSample(Buf& image, int64_t begin, int64_t end, Visit&& visit)
{
    if (image.deep()) {
        auto* deep = image.deepdata();
        for (int64_t p = begin; p < end; ++p)
            for (int s = 0; s < deep->samples(p); ++s)
                visit(DeepSample<std::remove_pointer_t<decltype(deep)>>{deep, p, s});
        return;
    }
    using Value = std::conditional_t<std::is_const_v<Buf>, const float, float>;
    Value* values = static_cast<Value*>(image.localpixels());
    const size_t channels = size_t(image.nchannels());
    for (int64_t i = begin; i < end; ++i)
        visit(FlatSample<Value>{values + size_t(i) * channels});
}

int64_t pixelCount(const OIIO::ImageBuf& image)
{
    return image.deep() ? image.deepdata()->pixels() : int64_t(image.spec().image_pixels());
}

bool isLocalFloat(const OIIO::ImageBuf& image)
{
    return image.deep()
           || (image.localpixels() && image.spec().format == OIIO::TypeFloat
               && image.pixel_stride() == OIIO::stride_t(image.nchannels() * sizeof(float))
               && image.scanline_stride() == image.pixel_stride() * image.spec().width);
}

/// The channels defocus() spreads: all but depth and the data channels (ids, and a deep image's Z and ZBack).
std::vector<int> spreadChannels(const OIIO::ImageSpec& spec, int depthChannel, const DataChannels& data)
{
    std::vector<int> channels;
    for (int c = 0; c < spec.nchannels; ++c)
        if (c != depthChannel && !data.contains(spec.channelnames[size_t(c)]))
            channels.push_back(c);
    return channels;
}

/// What the first pass learns: how many samples need fixing, and each spread channel's finite range.
struct Survey {
    long long nonFinite = 0;
    std::vector<float> lo, hi;  ///< per entry of the spread channels; lo > hi when a channel has no finite value

    explicit Survey(size_t channels)
        : lo(channels, std::numeric_limits<float>::infinity()), hi(channels, -std::numeric_limits<float>::infinity())
    {
    }
    void merge(const Survey& o)
    {
        nonFinite += o.nonFinite;
        for (size_t k = 0; k < lo.size(); ++k)
            lo[k] = std::min(lo[k], o.lo[k]), hi[k] = std::max(hi[k], o.hi[k]);
    }
};

template <class Sample>
void survey(const Sample& sample, const std::vector<int>& channels, Survey& s)
{
    bool finite = true;
    for (size_t k = 0; k < channels.size(); ++k) {
        const float v = sample.get(channels[k]);
        if (!std::isfinite(v)) {
            finite = false;
            continue;
        }
        s.lo[k] = std::min(s.lo[k], v);
        s.hi[k] = std::max(s.hi[k], v);
    }
    s.nonFinite += !finite;
}

/// Clamp: NaN → 0, ±Inf → the channel's finite extreme (0 when it has none). Drop: depth → NaN.
template <class Sample>
void fix(const Sample& sample, const std::vector<int>& channels, const Survey& s, const std::vector<int>& depth,
         NonFinitePolicy policy)
{
    for (size_t k = 0; k < channels.size(); ++k) {
        const float v = sample.get(channels[k]);
        if (std::isfinite(v))
            continue;
        if (policy == NonFinitePolicy::Drop) {
            for (int d : depth)
                sample.set(d, std::numeric_limits<float>::quiet_NaN());
            return;
        }
        const bool hasRange = s.lo[k] <= s.hi[k];
        sample.set(channels[k], std::isnan(v) || !hasRange ? 0.0f : v > 0.0f ? s.hi[k] : s.lo[k]);
    }
}

/// The channels that hold a sample's depth: `depthChannel` of a flat image, Z and ZBack of a deep one.
std::vector<int> depthChannels(const OIIO::ImageSpec& spec, int depthChannel)
{
    if (!spec.deep)
        return {depthChannel};
    std::vector<int> depth;
    for (const char* name : {"Z", "ZBack"})
        if (const int c = spec.channelindex(name); c >= 0)
            depth.push_back(c);
    return depth;
}

}  // namespace

long long fixNonFinite(OIIO::ImageBuf& dst, const OIIO::ImageBuf& src, int depthChannel, NonFinitePolicy policy,
                       int nthreads, const DataChannels& data)
{
    if (!src.deep() && depthChannel < 0)
        return 0;
    const std::vector<int> channels = spreadChannels(src.spec(), src.deep() ? -1 : depthChannel, data);
    OIIO::ImageBuf floatCopy;
    const OIIO::ImageBuf& in = isLocalFloat(src) ? src : (floatCopy = src.copy(OIIO::TypeFloat));
    // Read in parallel chunks, each surveyed apart and merged: every input is read whole, and most have nothing to fix.
    Survey s(channels.size());
    std::mutex merging;
    OIIO::parallel_for_chunked(0, pixelCount(in), 0, [&](int64_t begin, int64_t end) {
        Survey chunk(channels.size());
        forEachSample(in, begin, end, [&](const auto& sample) { survey(sample, channels, chunk); });
        const std::lock_guard<std::mutex> lock(merging);
        s.merge(chunk);
    }, OIIO::paropt(nthreads));
    if (s.nonFinite == 0)
        return 0;
    OIIO::ImageBuf fixed = floatCopy.initialized() ? std::move(floatCopy) : src.copy(OIIO::TypeFloat);
    const std::vector<int> depth = depthChannels(src.spec(), depthChannel);
    forEachSample(fixed, 0, pixelCount(fixed), [&](const auto& sample) { fix(sample, channels, s, depth, policy); });
    dst = std::move(fixed);
    return s.nonFinite;
}

}  // namespace focus
