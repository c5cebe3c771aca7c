#include "defocus/scatter.h"

#include <OpenImageIO/parallel.h>

#include <algorithm>
#include <atomic>
#include <thread>

#include "util/parallel.h"
#include "util/private_vector.h"

namespace focus::detail {

Band::Band(const OIIO::ROI& region, int band, int planes, std::vector<float>& storage)
    : Band(OIIO::ROI(region.xbegin, region.xend, region.ybegin + band * kBandRows,
                     std::min(region.yend, region.ybegin + (band + 1) * kBandRows)),
           planes, storage)
{
}

Band::Band(const OIIO::ROI& tile, int planes, std::vector<float>& storage)
    : x0(tile.xbegin), x1(tile.xend), y0(tile.ybegin), y1(tile.yend), planeStride_(size_t(tile.width()) * tile.height())
{
    storage.assign(planeStride_ * size_t(planes), 0.0f);
    data_ = storage.data();
}

GroupLayout::GroupLayout(const std::vector<ChannelGroup>& groups, bool withDenominator_)
    : withDenominator(withDenominator_)
{
    for (const ChannelGroup& g : groups) {
        firstPlane.push_back(planes);
        planes += int(g.channels.size()) + (withDenominator ? 1 : 0);
        rotatesInFront.push_back(!g.bank->psf().hasPointSymmetry());
        widestGroup = std::max(widestGroup, g.channels.size());
    }
}

const PsfTable& sampleTable(const PsfBank& bank, int level, int x, int y, bool rotated)
{
    const int P = bank.subpixelPhases();
    const int phaseX = x - floorDiv(x, P) * P, phaseY = y - floorDiv(y, P) * P;
    return rotated ? bank.table(level, P - 1 - phaseX, P - 1 - phaseY) : bank.table(level, phaseX, phaseY);
}

namespace {

template <bool Reversed>
void addScaledRow(float* acc, const float* row, int n, float scale)
{
    for (int i = 0; i < n; ++i)
        acc[i] += (Reversed ? row[-i] : row[i]) * scale;
}

/// One table of one sample (output pixel jx, jy) into the band: plane firstPlane + p gains table · scales[p].
void spreadTable(const PsfTable& t, bool reversed, int jx, int jy, const float* scales, int planes, int firstPlane,
                 Band& band)
{
    const int r = t.radius;
    const int dyLo = std::max(-r, band.y0 - jy), dyHi = std::min(r, band.y1 - 1 - jy);
    const int dxLo = std::max(-r, band.x0 - jx), dxHi = std::min(r, band.x1 - 1 - jx);
    if (dyLo > dyHi || dxLo > dxHi)
        return;
    const int n = dxHi - dxLo + 1;
    const size_t w = size_t(t.width());
    for (int dy = dyLo; dy <= dyHi; ++dy) {
        float* acc = band.at(firstPlane, jx + dxLo, jy + dy);
        if (reversed) {
            const float* row = &t.weights[size_t(r - dy) * w + size_t(r - dxLo)];  // row −dy, from column −dxLo
            for (int p = 0; p < planes; ++p)
                addScaledRow<true>(acc + p * band.planeStride(), row, n, scales[p]);
        } else {
            const float* row = &t.weights[size_t(r + dy) * w + size_t(r + dxLo)];
            for (int p = 0; p < planes; ++p)
                addScaledRow<false>(acc + p * band.planeStride(), row, n, scales[p]);
        }
    }
}

}  // namespace

void spreadLevel(const std::vector<ChannelGroup>& groups, const GroupLayout& layout, size_t g, int level,
                 float weight, int ix, int iy, int s, bool inFront, const float* values, float* scales, Band& band)
{
    const ChannelGroup& group = groups[g];
    const bool rotated = inFront && layout.rotatesInFront[g];
    const int planes = int(group.channels.size()) + (layout.withDenominator ? 1 : 0);
    for (size_t c = 0; c < group.channels.size(); ++c)
        scales[c] = weight * values[group.channels[c]];
    scales[group.channels.size()] = weight;  // the denominator's h
    const PsfTable& t = sampleTable(*group.bank, level, ix, iy, rotated);
    spreadTable(t, rotated, floorDiv(ix, s), floorDiv(iy, s), scales, planes, layout.firstPlane[g], band);
}

void spreadSample(const std::vector<ChannelGroup>& groups, const GroupLayout& layout, size_t g, const SampleLevel& at,
                  int ix, int iy, int s, bool inFront, const float* values, float* scales, Band& band)
{
    const float weights[2] = {1.0f - at.upperWeight, at.upperWeight};
    for (int e = 0; e < 2; ++e)
        if (weights[e] != 0.0f)
            spreadLevel(groups, layout, g, at.level + e, weights[e], ix, iy, s, inFront, values, scales, band);
}

namespace {

/// Eq. 22's numerators and denominators of every sample that reaches the band. Samples are visited in the
/// input's scan order, so each pixel sums its terms in the same order however the output is banded: the
/// result does not depend on the number of threads.
void accumulateBand(const ScatterJob& job, const GroupLayout& layout, Band& band)
{
    const SampleField& f = *job.field;
    const size_t groupCount = job.groups->size();
    if (groupCount == 0)
        return;
    const int s = f.supersample, reach = f.maxTableRadius;
    const int iy0 = std::max(f.window.ybegin, (band.y0 - reach) * s);
    const int iy1 = std::min(f.window.yend, (band.y1 + reach) * s);
    const int ix0 = std::max(f.window.xbegin, (band.x0 - reach) * s);
    const int ix1 = std::min(f.window.xend, (band.x1 + reach) * s);
    PrivateVector<float> scales(layout.widestGroup + 1);
    for (int iy = iy0; iy < iy1; ++iy)
        for (int ix = ix0; ix < ix1; ++ix) {
            const size_t sample = f.sampleIndex(ix, iy);
            const SampleLevel* levels = &f.levels[sample * groupCount];
            if (levels[0].level < 0)
                continue;
            const float* values = f.values + sample * size_t(f.channels);
            for (size_t g = 0; g < groupCount; ++g)
                spreadSample(*job.groups, layout, g, levels[g], ix, iy, s, f.inFront[sample], values, scales.data(),
                             band);
        }
}

/// The band's pixels into job.out: numerators over the denominator (eq. 22), or the numerators themselves.
/// A pixel no sample reached (denominator 0) is 0.
void resolveBand(const ScatterJob& job, const GroupLayout& layout, const Band& band)
{
    const std::vector<ChannelGroup>& groups = *job.groups;
    for (int y = band.y0; y < band.y1; ++y)
        for (int x = band.x0; x < band.x1; ++x) {
            float* pixel = job.out.pixel(job.region, x, y);
            for (size_t g = 0; g < groups.size(); ++g) {
                const std::vector<int>& channels = groups[g].channels;
                const int first = layout.firstPlane[g];
                const float denominator = job.normalize ? *band.at(first + int(channels.size()), x, y) : 1.0f;
                for (size_t c = 0; c < channels.size(); ++c) {
                    const float numerator = *band.at(first + int(c), x, y);
                    pixel[channels[c]] = !job.normalize ? numerator
                                         : denominator > 0.0f ? numerator / denominator
                                                              : 0.0f;
                }
            }
        }
}

}  // namespace

void forEachBand(const OIIO::ROI& region, int nthreads, const std::function<void(float)>& progress,
                 const std::function<void(int)>& band)
{
    const int bands = bandCount(region);
    std::atomic<int> done{0};
    const std::thread::id caller = std::this_thread::get_id();
    OIIO::parallel_for_chunked(0, bands, 1,
                               [&](int64_t begin, int64_t end) {
                                   for (int64_t b = begin; b < end; ++b) {
                                       band(int(b));
                                       const int finished = ++done;
                                       if (progress && std::this_thread::get_id() == caller)
                                           progress(float(finished) / float(bands));
                                   }
                               },
                               parallelItems(nthreads));
}

void scatter(const ScatterJob& job)
{
    const GroupLayout layout(*job.groups, job.normalize);
    forEachBand(job.region, job.nthreads, job.progress, [&](int b) {
        thread_local std::vector<float> storage;
        Band band(job.region, b, layout.planes, storage);
        accumulateBand(job, layout, band);
        resolveBand(job, layout, band);
    });
}

}  // namespace focus::detail
