#include "defocus/fragments.h"

#include <OpenImageIO/deepdata.h>
#include <OpenImageIO/parallel.h>

#include <algorithm>
#include <climits>
#include <cmath>

#include "util/parallel.h"
#include "util/private_vector.h"
#include "util/roi_index.h"

namespace focus::detail {

namespace {

/// A pixel's samples as floats, sample after sample (the tidy samples are all float): deep_value()'s checks
/// and conversions cost more than the work done with the value.
struct PixelValues {
    const float* first = nullptr;
    int channels = 0;

    PixelValues(const OIIO::DeepData& deep, int64_t pixel)
        : first(deep.samples(pixel) ? static_cast<const float*>(deep.data_ptr(pixel, 0, 0)) : nullptr),
          channels(deep.channels())
    {
    }
    float operator()(int sample, int channel) const
    {
        return first[size_t(sample) * size_t(channels) + size_t(channel)];
    }
};

/// The pixel's samples with every volume sample cut where slabs meet, so that each lies in one slab: `deep`'s
/// own pixel when none needs cutting, else a cut copy in `work`.
const OIIO::DeepData& slabAlignedPixel(const OIIO::DeepData& deep, int64_t& pixel, const FragmentSettings& settings,
                                       OIIO::DeepData& work)
{
    const int zc = deep.Z_channel(), zbc = deep.Zback_channel();
    const PixelValues value(deep, pixel);
    std::vector<float> cuts;
    for (int s = 0; s < deep.samples(pixel); ++s) {
        const float z = value(s, zc), zBack = value(s, zbc);
        if (!(zBack > z))
            continue;
        const int k0 = settings.slabs->slab(settings.coc->radius_px(z));
        const int k1 = settings.slabs->slab(settings.coc->radius_px(zBack));
        for (int k = k0; k < k1; ++k)
            cuts.push_back(float(settings.coc->depth(settings.slabs->upperRadius_px(k))));
    }
    if (cuts.empty())
        return deep;
    work.copy_deep_pixel(0, deep, pixel);
    for (float z : cuts)
        work.split(0, z);
    pixel = 0;
    return work;
}

bool inFocus(const FragmentSettings& settings, double depth)
{
    return depth >= settings.depthOfFieldNear && depth <= settings.depthOfFieldFar;
}

/// One pixel's working arrays, kept between pixels.
struct PixelScratch {
    PrivateVector<double> depth, radius;
    PrivateVector<int> slabOf;
    PrivateVector<float> transmittance, values;
};

/// Hands `sink` the fragments of one pixel's samples, each weighted by the transmittance of the samples before
/// it in its slab (sink.fragment(slab, radius, values)), and the pixel's record: its unknown slabs
/// (sink.unknown) and how much is uncovered after each of its slabs (sink.uncovered(slab, fraction)).
template <class Sink>
void pixelFragments(const OIIO::DeepData& deep, int64_t pixel, const FragmentSettings& settings, PixelScratch& w,
                    Sink& sink)
{
    const FragmentChannels& ch = settings.channels;
    const int zc = deep.Z_channel(), zbc = deep.Zback_channel(), n = deep.samples(pixel);
    const PixelValues value(deep, pixel);
    w.depth.resize(size_t(n)), w.radius.resize(size_t(n)), w.slabOf.resize(size_t(n));
    for (int s = 0; s < n; ++s) {
        const float z = value(s, zc), zBack = value(s, zbc);
        w.depth[size_t(s)] = zBack > z && std::isfinite(zBack) ? 0.5 * (double(z) + zBack) : z;  // a volume's middle
        w.radius[size_t(s)] = settings.coc->radius_px(w.depth[size_t(s)]);
        w.slabOf[size_t(s)] = settings.slabs->slab(w.radius[size_t(s)]);
    }
    w.transmittance.assign(size_t(ch.count()), 1.0f);  // within the current slab, per alpha channel
    w.values.resize(size_t(ch.count()));
    float uncovered = 1.0f;                              // by everything so far, main alpha
    for (int s = 0; s < n; ++s) {
        const size_t i = size_t(s);
        if (s > 0 && w.slabOf[i] != w.slabOf[i - 1])
            std::fill(w.transmittance.begin(), w.transmittance.end(), 1.0f);
        const float alpha = std::clamp(value(s, ch.alpha), 0.0f, 1.0f);
        for (int c = 0; c < ch.colour; ++c)
            w.values[size_t(c)] = w.transmittance[size_t(ch.alphaOf[size_t(c)])] * value(s, c);
        const float seen = w.transmittance[size_t(ch.alpha)] * alpha;
        size_t extra = size_t(ch.colour);
        if (ch.coc)
            w.values[extra++] = seen * float(2.0 * w.radius[i]);
        if (ch.matte)
            w.values[extra++] = inFocus(settings, w.depth[i]) ? seen : 0.0f;
        sink.fragment(w.slabOf[i], float(w.radius[i]), w.values.data());
        for (int c = 0; c < ch.colour; ++c)
            if (ch.alphaOf[size_t(c)] == c)
                w.transmittance[size_t(c)] *= 1.0f - std::clamp(value(s, c), 0.0f, 1.0f);
        uncovered *= 1.0f - alpha;
        const int32_t next = s + 1 < n ? w.slabOf[i + 1] : INT32_MAX;
        if (next != w.slabOf[i])
            sink.uncovered(w.slabOf[i], uncovered);
        if (alpha >= kOpaqueAlpha && next > w.slabOf[i] + 1)
            sink.unknown({w.slabOf[i], next});
    }
}

/// Every pixel of a band's own rows, its samples aligned to the slabs: visit(y, x, aligned deep, its pixel).
template <class Visit>
void forEachBandPixel(const OIIO::ImageBuf& samples, int ybegin, int yend, const FragmentSettings& settings,
                      Visit&& visit)
{
    const OIIO::DeepData& deep = *samples.deepdata();
    OIIO::DeepData work;
    work.init(1, deep.channels(), deep.all_channeltypes(), samples.spec().channelnames);
    for (int y = ybegin; y < yend; ++y)
        for (int x = samples.xbegin(); x < samples.xend(); ++x) {
            int64_t pixel = samples.pixelindex(x, y, 0);
            const OIIO::DeepData& aligned = slabAlignedPixel(deep, pixel, settings, work);
            visit(y, x, aligned, pixel);
        }
}

size_t pixelOf(const OIIO::ROI& window, int x, int y)
{
    return pixelIndex(window, x, y);
}

/// The circles of a band's own rows: the |radius| of every sample's front and back.
RadiusRange bandRadii(const OIIO::ImageBuf& samples, int ybegin, int yend, const DepthCoc& coc)
{
    const OIIO::DeepData& deep = *samples.deepdata();
    const int zc = deep.Z_channel(), zbc = deep.Zback_channel();
    RadiusRange range{INFINITY, 0.0};
    for (int y = ybegin; y < yend; ++y)
        for (int x = samples.xbegin(); x < samples.xend(); ++x) {
            const int64_t p = samples.pixelindex(x, y, 0);
            const PixelValues value(deep, p);
            for (int s = 0; s < deep.samples(p); ++s)
                for (int c : {zc, zbc}) {
                    if (c == zbc && value(s, zbc) == value(s, zc))
                        continue;  // a point sample: one radius
                    const double r = std::abs(coc.radius_px(value(s, c)));
                    range.min_px = std::min(range.min_px, r);
                    range.max_px = std::max(range.max_px, r);
                }
        }
    return range;
}

/// The census of one pixel: its fragments tallied in its row's (slab, count) list, its unknown slabs counted,
/// the slab from which on it is mostly hidden.
struct CensusSink {
    std::vector<std::pair<int32_t, uint32_t>>& row;
    uint32_t& unknownCount;
    int32_t& hiddenBehind;

    void fragment(int32_t slab, float, const float*)
    {
        auto it = std::find_if(row.begin(), row.end(), [&](const auto& entry) { return entry.first == slab; });
        if (it == row.end())
            row.emplace_back(slab, 0u), it = row.end() - 1;
        ++it->second;
    }
    void unknown(const UnknownSlabs&) { ++unknownCount; }
    void uncovered(int32_t slab, float fraction)
    {
        if (fraction < kMostlySeen && hiddenBehind == INT32_MAX)
            hiddenBehind = slab;
    }
};

/// Where one pixel's fragments and unknown slabs are written: each slab's next place in the row, the pixel's
/// range of records.
struct WriteSink {
    FragmentField& field;
    PrivateVector<uint32_t>& next;  ///< per slab
    int x;
    uint32_t record;

    void fragment(int32_t slab, float radius_px, const float* values)
    {
        const size_t i = size_t(slab - field.slabs.front().slab);
        FragmentRows& s = field.slabs[i].own;
        const uint32_t f = next[i]++;
        const size_t channels = size_t(field.channels.count());
        s.x[f] = x;
        s.radius_px[f] = radius_px;
        std::copy_n(values, channels, &s.values[size_t(f) * channels]);
    }
    void unknown(const UnknownSlabs& slabs) { field.unknownSlabs[record++] = slabs; }
    void uncovered(int32_t, float) {}
};

OIIO::ROI paddedWindow(const OIIO::ROI& samples, const OIIO::ROI& display, int padding)
{
    OIIO::ROI w = OIIO::roi_union(samples, display);
    w.xbegin -= padding, w.xend += padding, w.ybegin -= padding, w.yend += padding;
    return w;
}

/// The slabs' storage, allocated once from the census: per slab its row starts and room for its fragments.
void allocateSlabs(const FragmentCensus& census, FragmentField& field, int nthreads)
{
    int lo = INT_MAX, hi = INT_MIN;
    for (const auto& row : census.rowSlabs)
        for (const auto& [slab, n] : row)
            lo = std::min(lo, slab), hi = std::max(hi, slab);
    field.slabs.clear();
    if (lo > hi)
        return;
    field.slabs.resize(size_t(hi - lo + 1));
    const size_t S = field.slabs.size(), R = size_t(field.window.height());
    std::vector<uint32_t> counts(R * S, 0);
    const size_t rowOffset = size_t(field.samplesWindow.ybegin - field.window.ybegin);
    for (size_t y = 0; y < census.rowSlabs.size(); ++y)
        for (const auto& [slab, n] : census.rowSlabs[y])
            counts[(y + rowOffset) * S + size_t(slab - lo)] = n;
    const int channels = field.channels.count();
    OIIO::parallel_for(int64_t(0), int64_t(S), [&](int64_t i) {
        SlabFragments& slab = field.slabs[size_t(i)];
        slab.slab = lo + int(i);
        FragmentRows& own = slab.own;
        own.rowStart.resize(R + 1);
        uint32_t total = 0;
        for (size_t r = 0; r < R; ++r) {
            own.rowStart[r] = total;
            total += counts[r * S + size_t(i)];
        }
        own.rowStart[R] = total;
        own.x.resize(total);
        own.radius_px.resize(total);
        own.values.resize(size_t(total) * size_t(channels));
    }, parallelItems(nthreads));
}

/// The pixels' unknown-slab ranges: the census's counts summed into starts, in place.
void allocateRecords(FragmentCensus& census, FragmentField& field)
{
    field.unknownStart = std::move(census.unknownCounts);
    for (size_t p = 1; p < field.unknownStart.size(); ++p)
        field.unknownStart[p] += field.unknownStart[p - 1];
    field.unknownSlabs.resize(field.unknownStart.empty() ? 0 : field.unknownStart.back());
    field.hiddenBehind = std::move(census.hiddenBehind);
}

void finishSlabs(FragmentField& field, int nthreads)
{
    OIIO::parallel_for(int64_t(0), int64_t(field.slabs.size()), [&](int64_t i) {
        SlabFragments& slab = field.slabs[size_t(i)];
        slab.minAbsRadius_px = slab.own.size() > 0 ? HUGE_VAL : 0.0;
        for (float r : slab.own.radius_px) {
            slab.maxAbsRadius_px = std::max(slab.maxAbsRadius_px, double(std::abs(r)));
            slab.minAbsRadius_px = std::min(slab.minAbsRadius_px, double(std::abs(r)));
        }
    }, parallelItems(nthreads));
    for (const SlabFragments& slab : field.slabs)
        field.fragments += (long long)slab.size();
}

}  // namespace

bool FragmentField::unknown(int slab, int x, int y) const
{
    if (samplesWindow.contains(x, y)) {
        const size_t p = samplePixel(x, y);
        for (uint32_t i = unknownStart[p]; i < unknownStart[p + 1]; ++i)
            if (slab > unknownSlabs[i].after && slab < unknownSlabs[i].before)
                return true;
        return false;
    }
    return !displayWindow.contains(x, y);
}

bool FragmentField::mostlySeen(int slab, int x, int y) const
{
    return !samplesWindow.contains(x, y) || slab <= hiddenBehind[samplePixel(x, y)];
}

void FragmentField::releaseRecords()
{
    // Swapped with empty vectors: `v = {}` would only clear them and keep their storage.
    std::vector<uint32_t>().swap(unknownStart);
    decltype(unknownSlabs)().swap(unknownSlabs);
    std::vector<int32_t>().swap(hiddenBehind);
}

bool countFragments(const SampleBands& bands, const FragmentSettings& settings, FragmentCensus& census,
                    int nthreads, std::string& error)
{
    const OIIO::ROI& window = bands.window();
    census = FragmentCensus{};
    census.rowSlabs.resize(size_t(window.height()));
    census.unknownCounts.assign(window.npixels() + 1, 0);
    census.hiddenBehind.assign(window.npixels(), INT32_MAX);
    std::vector<RadiusRange> bandRange(size_t(window.height()), RadiusRange{INFINITY, 0.0});  // at a band's first row
    const auto count = [&](const OIIO::ImageBuf& samples, int ybegin, int yend) {
        bandRange[size_t(ybegin - window.ybegin)] = bandRadii(samples, ybegin, yend, *settings.coc);
        PixelScratch scratch;
        forEachBandPixel(samples, ybegin, yend, settings, [&](int y, int x, const OIIO::DeepData& deep, int64_t p) {
            const size_t pixel = pixelOf(window, x, y);
            CensusSink sink{census.rowSlabs[size_t(y - window.ybegin)], census.unknownCounts[pixel + 1],
                            census.hiddenBehind[pixel]};
            pixelFragments(deep, p, settings, scratch, sink);
        });
    };
    if (!bands.forEach(count, nthreads, error, &census.samples))
        return false;
    RadiusRange& radii = census.radii;
    radii = {INFINITY, 0.0};
    for (const RadiusRange& band : bandRange)
        radii.min_px = std::min(radii.min_px, band.min_px), radii.max_px = std::max(radii.max_px, band.max_px);
    if (!std::isfinite(radii.min_px))
        radii.min_px = 0.0;
    return true;
}

bool buildFragments(const SampleBands& bands, const FragmentSettings& settings, FragmentCensus&& census,
                    int padding, FragmentField& field, int nthreads, std::string& error)
{
    field = FragmentField{};
    field.samplesWindow = bands.window();
    field.displayWindow = bands.spec().roi_full();
    field.displayWindow.chbegin = 0, field.displayWindow.chend = 1;
    field.window = paddedWindow(field.samplesWindow, field.displayWindow, padding);
    field.supersample = settings.supersample;
    field.channels = settings.channels;
    allocateSlabs(census, field, nthreads);
    std::vector<std::vector<std::pair<int32_t, uint32_t>>>().swap(census.rowSlabs);
    allocateRecords(census, field);
    if (field.slabs.empty())
        return true;
    const size_t rowOffset = size_t(field.samplesWindow.ybegin - field.window.ybegin);
    const auto write = [&](const OIIO::ImageBuf& samples, int ybegin, int yend) {
        PrivateVector<uint32_t> next(field.slabs.size());
        PixelScratch scratch;
        int row = INT_MIN;
        forEachBandPixel(samples, ybegin, yend, settings, [&](int y, int x, const OIIO::DeepData& deep, int64_t p) {
            if (y != row) {
                row = y;
                for (size_t i = 0; i < next.size(); ++i)
                    next[i] = field.slabs[i].own.rowStart[size_t(y - field.samplesWindow.ybegin) + rowOffset];
            }
            WriteSink sink{field, next, x, field.unknownStart[pixelOf(field.samplesWindow, x, y)]};
            pixelFragments(deep, p, settings, scratch, sink);
        });
    };
    if (!bands.forEach(write, nthreads, error))
        return false;
    finishSlabs(field, nthreads);
    return true;
}

}  // namespace focus::detail
