#include "detail/fragments.h"

#include <OpenImageIO/deepdata.h>
#include <OpenImageIO/parallel.h>

#include <algorithm>
#include <climits>
#include <cmath>

#include "detail/parallel.h"

namespace focus::detail {

namespace {

/// What one row of samples yields, before the fragments are sorted into their slabs.
struct RowFragments {
    struct Entry {
        int32_t slab, x;
        float radius_px;
    };
    std::vector<Entry> entries;
    std::vector<float> values;  ///< channels per entry
    std::vector<uint32_t> unknownCounts, transmittanceCounts;  ///< per pixel
    std::vector<UnknownSlabs> unknown;
    std::vector<SlabTransmittance> transmittance;
};

/// The pixel's samples with every volume sample cut where slabs meet, so that each lies in one slab: `deep`'s
/// own pixel when none needs cutting, else a cut copy in `work`.
const OIIO::DeepData& slabAlignedPixel(const OIIO::DeepData& deep, int64_t& pixel, const FragmentSettings& settings,
                                       OIIO::DeepData& work)
{
    const int zc = deep.Z_channel(), zbc = deep.Zback_channel();
    std::vector<float> cuts;
    for (int s = 0; s < deep.samples(pixel); ++s) {
        const float z = deep.deep_value(pixel, zc, s), zBack = deep.deep_value(pixel, zbc, s);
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

/// Appends the fragments of one pixel's samples, each weighted by the transmittance of the samples before it in
/// its slab, and the pixel's record: its unknown slabs and the transmittance after each of its slabs.
void pixelFragments(const OIIO::DeepData& deep, int64_t pixel, int x, const FragmentSettings& settings,
                    RowFragments& row)
{
    const FragmentChannels& ch = settings.channels;
    const int zc = deep.Z_channel(), zbc = deep.Zback_channel(), n = deep.samples(pixel);
    std::vector<double> depth(static_cast<size_t>(n)), radius(static_cast<size_t>(n));
    std::vector<int> slabOf(static_cast<size_t>(n));
    for (int s = 0; s < n; ++s) {
        const float z = deep.deep_value(pixel, zc, s), zBack = deep.deep_value(pixel, zbc, s);
        depth[size_t(s)] = zBack > z && std::isfinite(zBack) ? 0.5 * (double(z) + zBack) : z;  // a volume's middle
        radius[size_t(s)] = settings.coc->radius_px(depth[size_t(s)]);
        slabOf[size_t(s)] = settings.slabs->slab(radius[size_t(s)]);
    }
    std::vector<float> transmittance(size_t(ch.count()), 1.0f);  // within the current slab, per alpha channel
    float uncovered = 1.0f;                                       // by everything so far, main alpha
    uint32_t unknown = 0, slabsSeen = 0;
    for (int s = 0; s < n; ++s) {
        const size_t i = size_t(s);
        if (s > 0 && slabOf[i] != slabOf[i - 1])
            std::fill(transmittance.begin(), transmittance.end(), 1.0f);
        const float alpha = std::clamp(deep.deep_value(pixel, ch.alpha, s), 0.0f, 1.0f);
        row.entries.push_back({slabOf[i], x, float(radius[i])});
        for (int c = 0; c < ch.colour; ++c)
            row.values.push_back(transmittance[size_t(ch.alphaOf[size_t(c)])] * deep.deep_value(pixel, c, s));
        const float seen = transmittance[size_t(ch.alpha)] * alpha;
        if (ch.coc)
            row.values.push_back(seen * float(2.0 * radius[i]));
        if (ch.matte)
            row.values.push_back(inFocus(settings, depth[i]) ? seen : 0.0f);
        for (int c = 0; c < ch.colour; ++c)
            if (ch.alphaOf[size_t(c)] == c)
                transmittance[size_t(c)] *= 1.0f - std::clamp(deep.deep_value(pixel, c, s), 0.0f, 1.0f);
        uncovered *= 1.0f - alpha;
        const int32_t next = s + 1 < n ? slabOf[i + 1] : INT32_MAX;
        if (next != slabOf[i]) {
            row.transmittance.push_back({slabOf[i], uncovered});
            ++slabsSeen;
        }
        if (alpha >= kOpaqueAlpha && next > slabOf[i] + 1) {
            row.unknown.push_back({slabOf[i], next});
            ++unknown;
        }
    }
    row.unknownCounts.push_back(unknown);
    row.transmittanceCounts.push_back(slabsSeen);
}

OIIO::ROI paddedWindow(const OIIO::ROI& samples, const OIIO::ROI& display, int padding)
{
    OIIO::ROI w = OIIO::roi_union(samples, display);
    w.xbegin -= padding, w.xend += padding, w.ybegin -= padding, w.yend += padding;
    return w;
}

/// The rows' per-pixel records joined into one frame-wide list and its per-pixel starts (a prefix sum), each row
/// copied by its own task into storage allocated once.
template <class Record>
void joinRows(const std::vector<RowFragments>& rows, std::vector<uint32_t> RowFragments::*counts,
              std::vector<Record> RowFragments::*records, std::vector<uint32_t>& start, std::vector<Record>& all,
              int nthreads)
{
    std::vector<size_t> firstPixel(rows.size() + 1, 0), firstRecord(rows.size() + 1, 0);
    for (size_t r = 0; r < rows.size(); ++r) {
        firstPixel[r + 1] = firstPixel[r] + (rows[r].*counts).size();
        firstRecord[r + 1] = firstRecord[r] + (rows[r].*records).size();
    }
    start.resize(firstPixel.back() + 1);
    all.resize(firstRecord.back());
    start[0] = 0;
    OIIO::parallel_for(int64_t(0), int64_t(rows.size()), [&](int64_t r) {
        uint32_t next = uint32_t(firstRecord[size_t(r)]);
        const std::vector<uint32_t>& n = rows[size_t(r)].*counts;
        for (size_t p = 0; p < n.size(); ++p)
            start[firstPixel[size_t(r)] + p + 1] = next += n[p];
        std::copy((rows[size_t(r)].*records).begin(), (rows[size_t(r)].*records).end(),
                  all.begin() + std::ptrdiff_t(firstRecord[size_t(r)]));
    }, parallelItems(nthreads));
}

/// Fragments per (field row, slab) and the slabs' row starts: a counting sort's first pass, so that the rows can
/// then be scattered into their slabs in parallel, each fragment written once into storage allocated once.
void countIntoSlabs(const std::vector<RowFragments>& rows, const OIIO::ROI& samplesWindow, int lo,
                    FragmentField& field, int nthreads)
{
    const size_t S = field.slabs.size(), R = size_t(field.window.height());
    std::vector<uint32_t> counts(R * S, 0);
    const int rowOffset = samplesWindow.ybegin - field.window.ybegin;
    OIIO::parallel_for(int64_t(0), int64_t(rows.size()), [&](int64_t y) {
        uint32_t* row = &counts[size_t(y + rowOffset) * S];
        for (const RowFragments::Entry& e : rows[size_t(y)].entries)
            ++row[size_t(e.slab - lo)];
    }, parallelItems(nthreads));
    const int channels = field.channels.count();
    OIIO::parallel_for(int64_t(0), int64_t(S), [&](int64_t i) {
        SlabFragments& slab = field.slabs[size_t(i)];
        slab.slab = lo + int(i);
        slab.rowStart.resize(R + 1);
        uint32_t total = 0;
        for (size_t r = 0; r < R; ++r) {
            slab.rowStart[r] = total;
            total += counts[r * S + size_t(i)];
        }
        slab.rowStart[R] = total;
        slab.x.resize(total);
        slab.radius_px.resize(total);
        slab.values.resize(size_t(total) * size_t(channels));
        slab.filled.assign(total, 0);
    }, parallelItems(nthreads));
}

/// Sorts the rows' fragments into their slabs, rows in order and x increasing within a row.
void gatherSlabs(std::vector<RowFragments>& rows, const OIIO::ROI& samplesWindow, FragmentField& field, int nthreads)
{
    int lo = INT_MAX, hi = INT_MIN;
    for (RowFragments& row : rows)
        for (const RowFragments::Entry& e : row.entries)
            lo = std::min(lo, e.slab), hi = std::max(hi, e.slab);
    field.slabs.clear();
    if (lo > hi)
        return;
    field.slabs.resize(size_t(hi - lo + 1));
    countIntoSlabs(rows, samplesWindow, lo, field, nthreads);
    const int channels = field.channels.count();
    const size_t rowOffset = size_t(samplesWindow.ybegin - field.window.ybegin);
    OIIO::parallel_for(int64_t(0), int64_t(rows.size()), [&](int64_t y) {
        const RowFragments& row = rows[size_t(y)];
        std::vector<uint32_t> next(field.slabs.size());
        for (size_t i = 0; i < next.size(); ++i)
            next[i] = field.slabs[i].rowStart[size_t(y) + rowOffset];
        for (size_t e = 0; e < row.entries.size(); ++e) {
            SlabFragments& slab = field.slabs[size_t(row.entries[e].slab - lo)];
            const uint32_t f = next[size_t(row.entries[e].slab - lo)]++;
            slab.x[f] = row.entries[e].x;
            slab.radius_px[f] = row.entries[e].radius_px;
            std::copy_n(&row.values[e * size_t(channels)], channels, &slab.values[size_t(f) * size_t(channels)]);
        }
    }, parallelItems(nthreads));
    OIIO::parallel_for(int64_t(0), int64_t(field.slabs.size()), [&](int64_t i) {
        SlabFragments& slab = field.slabs[size_t(i)];
        for (float r : slab.radius_px)
            slab.maxAbsRadius_px = std::max(slab.maxAbsRadius_px, double(std::abs(r)));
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

float FragmentField::seen(int slab, int x, int y) const
{
    if (!samplesWindow.contains(x, y))
        return 1.0f;
    const size_t p = samplePixel(x, y);
    float uncovered = 1.0f;
    for (uint32_t i = transmittanceStart[p]; i < transmittanceStart[p + 1] && transmittance[i].slab < slab; ++i)
        uncovered = transmittance[i].after;
    return uncovered;
}

void buildFragments(const OIIO::ImageBuf& samples, const FragmentSettings& settings, FragmentField& field,
                    int nthreads)
{
    field = FragmentField{};
    field.samplesWindow = samples.roi();
    field.displayWindow = samples.roi_full();
    field.samplesWindow.chbegin = field.displayWindow.chbegin = 0;
    field.samplesWindow.chend = field.displayWindow.chend = 1;
    field.window = paddedWindow(field.samplesWindow, field.displayWindow, settings.padding);
    field.supersample = settings.supersample;
    field.channels = settings.channels;
    const OIIO::DeepData& deep = *samples.deepdata();
    std::vector<RowFragments> rows(size_t(field.samplesWindow.height()));
    OIIO::parallel_for(int64_t(field.samplesWindow.ybegin), int64_t(field.samplesWindow.yend), [&](int64_t y) {
        RowFragments& row = rows[size_t(y - field.samplesWindow.ybegin)];
        OIIO::DeepData work;
        work.init(1, deep.channels(), deep.all_channeltypes(), samples.spec().channelnames);
        for (int x = field.samplesWindow.xbegin; x < field.samplesWindow.xend; ++x) {
            int64_t pixel = samples.pixelindex(x, int(y), 0);
            const OIIO::DeepData& aligned = slabAlignedPixel(deep, pixel, settings, work);
            pixelFragments(aligned, pixel, x, settings, row);
        }
    }, parallelItems(nthreads));
    joinRows(rows, &RowFragments::unknownCounts, &RowFragments::unknown, field.unknownStart, field.unknownSlabs,
             nthreads);
    joinRows(rows, &RowFragments::transmittanceCounts, &RowFragments::transmittance, field.transmittanceStart,
             field.transmittance, nthreads);
    gatherSlabs(rows, field.samplesWindow, field, nthreads);
}

}  // namespace focus::detail
