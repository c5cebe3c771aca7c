#include "focus/samples.h"

#include <OpenImageIO/parallel.h>
#include <OpenImageIO/strutil.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <numeric>

#include "util/parallel.h"
#include "focus/defocus.h"

namespace focus {

void tidyDeepPixel(OIIO::DeepData& deep, int64_t pixel)
{
    const int zChannel = deep.Z_channel(), zBackChannel = deep.Zback_channel();
    // Splitting at every boundary of every sample leaves ranges that are either identical or disjoint.
    std::vector<float> cuts;
    for (int s = 0; s < deep.samples(pixel); ++s) {
        cuts.push_back(deep.deep_value(pixel, zChannel, s));
        cuts.push_back(deep.deep_value(pixel, zBackChannel, s));
    }
    for (float z : cuts)
        deep.split(pixel, z);
    // Sort by (Z, ZBack): a point sample before the volume that starts at its depth, equal ranges adjacent.
    const int n = deep.samples(pixel), channels = deep.channels();
    std::vector<float> values(size_t(n) * size_t(channels));
    for (int s = 0; s < n; ++s)
        for (int c = 0; c < channels; ++c)
            values[size_t(s) * channels + c] = deep.deep_value(pixel, c, s);
    std::vector<int> order(static_cast<size_t>(n));
    std::iota(order.begin(), order.end(), 0);
    auto range = [&](int s) {
        return std::make_pair(values[size_t(s) * channels + zChannel], values[size_t(s) * channels + zBackChannel]);
    };
    std::stable_sort(order.begin(), order.end(), [&](int a, int b) { return range(a) < range(b); });
    for (int s = 0; s < n; ++s)
        for (int c = 0; c < channels; ++c)
            deep.set_deep_value(pixel, c, s, values[size_t(order[s]) * channels + c]);
    deep.merge_overlaps(pixel);
}

namespace {

/// The destination's channels in terms of the source's.
struct Layout {
    std::vector<int> source;  ///< per destination colour/alpha channel: the source channel, −1 for an added A
    std::vector<std::string> names;
    int srcZ = -1, srcZBack = -1;  ///< the source's depth channels (srcZBack = srcZ when it has no ZBack)
    int srcAlpha = -1;             ///< the source's A (or first layer.A), −1 when none
    std::vector<int> srcChannelAlphas;  ///< the source's AR, AG, AB: their mean is the added A

    /// Destination channel c's value from a source sample whose channel i is value(i).
    template <class Value>
    float valueOf(int c, Value value) const
    {
        if (source[size_t(c)] >= 0)
            return value(source[size_t(c)]);
        if (srcChannelAlphas.empty())
            return 1.0f;  // no alpha at all: opaque
        float sum = 0.0f;
        for (int a : srcChannelAlphas)
            sum += value(a);
        return sum / float(srcChannelAlphas.size());
    }

    int colourChannels() const { return int(source.size()); }
    int zChannel() const { return colourChannels(); }
    int zBackChannel() const { return colourChannels() + 1; }
    int channels() const { return colourChannels() + 2; }
};

bool makeLayout(const OIIO::ImageBuf& src, const SampleOptions& options, Layout& layout, std::string* error)
{
    const OIIO::ImageSpec& spec = src.spec();
    if (src.deep()) {
        layout.srcZ = src.deepdata()->Z_channel();
        layout.srcZBack = src.deepdata()->Zback_channel();
        if (layout.srcZ < 0) {
            *error = "the deep image has no Z channel (its channels: " + OIIO::Strutil::join(spec.channelnames, ", ")
                     + ")";
            return false;
        }
        if (options.depth.premultiplied) {
            *error = "premultiplied depth applies to flat images (deep samples each have their own Z)";
            return false;
        }
    } else {
        layout.srcZ = layout.srcZBack = findDepthChannel(spec, options.depthChannel, error);
        if (layout.srcZ < 0)
            return false;
    }
    for (int c = 0; c < spec.nchannels; ++c) {
        const std::string& name = spec.channel_name(c);
        if (c == layout.srcZ || c == layout.srcZBack || options.data.contains(name))
            continue;
        if (layout.srcAlpha < 0 && (name == "A" || OIIO::Strutil::ends_with(name, ".A")))
            layout.srcAlpha = c;
        if (name == "AR" || name == "AG" || name == "AB")
            layout.srcChannelAlphas.push_back(c);
        layout.source.push_back(c);
        layout.names.push_back(name);
    }
    if (layout.srcAlpha < 0) {
        layout.source.push_back(-1);
        layout.names.push_back("A");
    }
    layout.names.push_back("Z");
    layout.names.push_back("ZBack");
    return true;
}

/// The tidy samples of one row, before they are placed in the destination.
struct RowSamples {
    std::vector<float> values;  ///< every sample's channels, pixel after pixel
    std::vector<unsigned> counts;
    long long skipped = 0;
};

bool usableDepth(double z) { return z > 0.0; }  // false for NaN; +inf is "infinitely far"

/// One flat pixel as at most one point sample, written in place at the end of the row's values (the row has
/// room for all its pixels: no allocation per pixel).
void flatPixel(const float* pixel, const Layout& layout, const DepthDecoder& decoder, int x, int y, RowSamples& row)
{
    const size_t first = row.values.size();
    row.values.resize(first + size_t(layout.channels()));
    float* sample = &row.values[first];
    bool any = false;
    for (int c = 0; c < layout.colourChannels(); ++c) {
        sample[c] = layout.valueOf(c, [&](int i) { return pixel[i]; });
        any = any || (layout.source[size_t(c)] >= 0 && sample[c] != 0.0f);
    }
    const auto none = [&]() {
        row.values.resize(first);
        row.counts.push_back(0);
    };
    if (!any)
        return none();
    const double alpha = layout.srcAlpha >= 0 ? pixel[size_t(layout.srcAlpha)] : 1.0;
    const double z = decoder.planar(pixel[size_t(layout.srcZ)], x, y, alpha);
    if (!usableDepth(z)) {
        ++row.skipped;
        return none();
    }
    sample[layout.zChannel()] = sample[layout.zBackChannel()] = float(z);
    row.counts.push_back(1);
}

/// Whether a pixel's samples (`channels` floats each) are tidy already — ordered by depth, disjoint, no two alike —
/// so that tidyDeepPixel would leave them as they are (most renderers' deep output): none of its splits falls
/// inside a volume, its sort keeps the order and nothing merges.
bool alreadyTidy(const std::vector<float>& samples, int channels, int zChannel, int zBackChannel)
{
    for (size_t next = size_t(channels); next < samples.size(); next += size_t(channels)) {
        const float* a = &samples[next - size_t(channels)];
        const float* b = &samples[next];
        if (!(a[zBackChannel] <= b[zChannel]) || (a[zChannel] == b[zChannel] && a[zBackChannel] == b[zBackChannel]))
            return false;
    }
    return true;
}

/// One deep pixel in the destination's channels, made tidy (in `work`, a one-pixel DeepData with the
/// destination's channels, unless it is tidy already); `kept` is scratch.
void deepPixel(const OIIO::ImageBuf& src, const Layout& layout, const DepthDecoder& decoder, int x, int y,
               OIIO::DeepData& work, std::vector<float>& kept, RowSamples& row)
{
    const OIIO::DeepData& in = *src.deepdata();
    const int64_t p = src.pixelindex(x, y, 0);
    const int channels = layout.channels();
    kept.clear();
    for (int s = 0; s < in.samples(p); ++s) {
        const double z = decoder.planar(in.deep_value(p, layout.srcZ, s), x, y);
        const double zBack = decoder.planar(in.deep_value(p, layout.srcZBack, s), x, y);
        if (!usableDepth(z)) {
            ++row.skipped;
            continue;
        }
        for (int c = 0; c < layout.colourChannels(); ++c)
            kept.push_back(layout.valueOf(c, [&](int i) { return in.deep_value(p, i, s); }));
        kept.push_back(float(z));
        kept.push_back(float(zBack > z ? zBack : z));  // Z ≥ ZBack: a point
    }
    const int n = int(kept.size()) / channels;
    if (alreadyTidy(kept, channels, layout.zChannel(), layout.zBackChannel())) {
        row.values.insert(row.values.end(), kept.begin(), kept.end());
        row.counts.push_back(unsigned(n));
        return;
    }
    work.set_samples(0, n);
    for (int s = 0; s < n; ++s)
        for (int c = 0; c < channels; ++c)
            work.set_deep_value(0, c, s, kept[size_t(s) * size_t(channels) + size_t(c)]);
    tidyDeepPixel(work, 0);
    const int tidy = work.samples(0);
    for (int s = 0; s < tidy; ++s)
        for (int c = 0; c < channels; ++c)
            row.values.push_back(work.deep_value(0, c, s));
    row.counts.push_back(unsigned(tidy));
}

OIIO::ImageSpec destinationSpec(const OIIO::ImageSpec& in, const Layout& layout, const OIIO::ROI& roi)
{
    OIIO::ImageSpec spec = in;
    spec.x = roi.xbegin, spec.y = roi.ybegin, spec.width = roi.width(), spec.height = roi.height();
    spec.nchannels = layout.channels();
    spec.channelnames = layout.names;
    spec.channelformats.clear();
    spec.set_format(OIIO::TypeFloat);
    spec.deep = true;
    const auto kept = std::find(layout.source.begin(), layout.source.end(), layout.srcAlpha);
    spec.alpha_channel = layout.srcAlpha >= 0 ? int(kept - layout.source.begin()) : layout.colourChannels() - 1;
    spec.z_channel = layout.zChannel();
    spec.tile_width = spec.tile_height = spec.tile_depth = 0;
    return spec;
}

}  // namespace

bool toDeepSamples(OIIO::ImageBuf& dst, const OIIO::ImageBuf& src, const Lens& lens, const SampleOptions& options,
                   SampleStats* stats, OIIO::ROI roi, int nthreads)
{
    std::string error = validateDepthInterpretation(options.depth);
    Layout layout;
    if (!error.empty() || !makeLayout(src, options, layout, &error)) {
        dst.errorfmt("{}", error);
        return false;
    }
    roi = roi.defined() ? OIIO::roi_intersection(roi, src.roi()) : src.roi();
    const DepthDecoder decoder(options.depth, lens, src.spec());
    std::vector<RowSamples> rows(size_t(std::max(0, roi.height())));
    OIIO::parallel_for(int64_t(roi.ybegin), int64_t(roi.yend), [&](int64_t y) {
        RowSamples& row = rows[size_t(y - roi.ybegin)];
        if (src.deep()) {
            OIIO::DeepData work;
            work.init(1, layout.channels(), {OIIO::TypeFloat}, layout.names);
            std::vector<float> kept;
            for (int x = roi.xbegin; x < roi.xend; ++x)
                deepPixel(src, layout, decoder, x, int(y), work, kept, row);
            return;
        }
        const int channels = src.nchannels();
        row.values.reserve(size_t(roi.width()) * size_t(layout.channels()));
        row.counts.reserve(size_t(roi.width()));
        std::vector<float> pixels(size_t(roi.width()) * size_t(channels));
        src.get_pixels(OIIO::ROI(roi.xbegin, roi.xend, int(y), int(y) + 1, 0, 1, 0, channels), OIIO::TypeFloat,
                       pixels.data());
        for (int x = roi.xbegin; x < roi.xend; ++x)
            flatPixel(&pixels[size_t(x - roi.xbegin) * size_t(channels)], layout, decoder, x, int(y), row);
    }, detail::parallelItems(nthreads));

    OIIO::ImageBuf out(destinationSpec(src.spec(), layout, roi));
    OIIO::DeepData& deep = *out.deepdata();
    std::vector<unsigned> counts;
    SampleStats total;
    for (const RowSamples& row : rows) {
        counts.insert(counts.end(), row.counts.begin(), row.counts.end());
        total.samples += std::accumulate(row.counts.begin(), row.counts.end(), 0LL);
        total.skipped += row.skipped;
    }
    deep.set_all_samples(counts);
    deep.data_ptr(0, 0, 0);  // allocates, once, before the threads write into it
    OIIO::parallel_for(int64_t(0), int64_t(rows.size()), [&](int64_t r) {
        const RowSamples& row = rows[size_t(r)];
        const int64_t first = r * roi.width();
        size_t offset = 0;
        for (int i = 0; i < roi.width(); ++i) {
            const size_t floats = size_t(row.counts[size_t(i)]) * size_t(layout.channels());
            if (floats)
                std::memcpy(deep.data_ptr(first + i, 0, 0), &row.values[offset], floats * sizeof(float));
            offset += floats;
        }
    }, detail::parallelItems(nthreads));
    if (stats)
        *stats = total;
    dst = std::move(out);
    return true;
}

}  // namespace focus
