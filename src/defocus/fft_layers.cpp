#include "defocus/fft_layers.h"

#include <OpenImageIO/parallel.h>

#include <algorithm>
#include <climits>
#include <cmath>
#include <memory>

#include "math/fft_float.h"
#include "util/parallel.h"

namespace focus::detail {

namespace {

/// The side of an output tile, the unit of compositing. Tiles are anchored to the whole output, not to the
/// region asked for nor to the thread count, so that neither changes a pixel; padded by a 64 px radius a tile
/// is 384² (2.25× its area), and a 1080p frame has 40 tiles to share between threads.
constexpr int kTile_px = 256;
/// One point of one radix-2 stage of a 2-D transform of two channels, in multiply-adds of the direct scatter
/// per channel: the cost model's exchange rate (set by measurement on the bench frame).
constexpr double kFftPointCost = 1.5;

struct TileGrid {
    OIIO::ROI window;
    int across, down;

    explicit TileGrid(const OIIO::ROI& w)
        : window(w), across((w.width() + kTile_px - 1) / kTile_px), down((w.height() + kTile_px - 1) / kTile_px)
    {
    }
    int count() const { return across * down; }
    OIIO::ROI tile(int i) const
    {
        const int x = window.xbegin + (i % across) * kTile_px, y = window.ybegin + (i / across) * kTile_px;
        return OIIO::ROI(x, std::min(x + kTile_px, window.xend), y, std::min(y + kTile_px, window.yend));
    }
    /// Tiles meeting output pixels [x0, x1) × [y0, y1).
    int countMeeting(int x0, int x1, int y0, int y1) const
    {
        const auto span = [](int lo, int hi, int begin, int end, int n) {
            lo = std::max(lo, begin), hi = std::min(hi, end);
            return lo >= hi ? 0 : std::min(n, (hi - 1 - begin) / kTile_px + 1) - (lo - begin) / kTile_px;
        };
        return span(x0, x1, window.xbegin, window.xend, across) * span(y0, y1, window.ybegin, window.yend, down);
    }
};

/// The tables a slab's fragments spread with, densely numbered over (group, merged level, phase, rotated).
class KernelIndex {
public:
    KernelIndex(const std::vector<ChannelGroup>& groups, const GroupLayout& layout, int mergedLevels)
        : groups_(groups), layout_(layout), binWidth_(2 * mergedLevels + 1), merged_(mergedLevels),
          phases_(groups.empty() ? 1 : groups[0].bank->subpixelPhases())
    {
        for (const ChannelGroup& g : groups)
            levels_ = std::max(levels_, g.bank->levelCount());
    }

    int size() const { return int(groups_.size()) * levels_ * phases_ * phases_ * 2; }

    /// The key of group g's table at `level` for a fragment at input (ix, iy): the level rounded to the middle
    /// of its bin of 2·mergedLevels + 1 levels, so at most mergedLevels steps away.
    int key(size_t g, int level, int ix, int iy, bool inFront) const
    {
        const int merged = std::min(groups_[g].bank->levelCount() - 1, (level + merged_) / binWidth_ * binWidth_);
        const int phase = (iy - floorDiv(iy, phases_) * phases_) * phases_ + (ix - floorDiv(ix, phases_) * phases_);
        const bool rotated = inFront && layout_.rotatesInFront[g];
        return ((int(g) * levels_ + merged) * phases_ * phases_ + phase) * 2 + (rotated ? 1 : 0);
    }

    size_t group(int key) const { return size_t(key / (2 * phases_ * phases_ * levels_)); }
    bool rotated(int key) const { return key % 2 == 1; }
    const PsfTable& table(int key) const
    {
        const int phase = key / 2 % (phases_ * phases_), level = key / (2 * phases_ * phases_) % levels_;
        return sampleTable(*groups_[group(key)].bank, level, phase % phases_, phase / phases_, rotated(key));
    }

private:
    const std::vector<ChannelGroup>& groups_;
    const GroupLayout& layout_;
    int binWidth_, merged_, phases_, levels_ = 0;
};

/// Calls visit(g, level, weight) for each table that fragment i of `slab` spreads with: one or two levels per
/// group (TableInterpolation::Linear gives two).
template <class Visit>
void forEachLevel(const FragmentRows& slab, size_t groups, uint32_t i, Visit&& visit)
{
    for (size_t g = 0; g < groups; ++g) {
        const SampleLevel at = slab.level(i, g, groups);
        const float weights[2] = {1.0f - at.upperWeight, at.upperWeight};
        for (int e = 0; e < 2; ++e)
            if (weights[e] != 0.0f)
                visit(g, at.level + e, weights[e]);
    }
}

/// The fragments of one key in a slab and the output pixels they land on.
struct KernelUse {
    long long fragments = 0;
    int x0 = INT_MAX, x1 = INT_MIN, y0 = INT_MAX, y1 = INT_MIN;

    void add(int x, int y)
    {
        ++fragments;
        x0 = std::min(x0, x), x1 = std::max(x1, x + 1), y0 = std::min(y0, y), y1 = std::max(y1, y + 1);
    }
    void merge(const KernelUse& o)
    {
        fragments += o.fragments;
        x0 = std::min(x0, o.x0), x1 = std::max(x1, o.x1), y0 = std::min(y0, o.y0), y1 = std::max(y1, o.y1);
    }
};

/// What a slab convolves in the frequency domain, and where.
struct SlabPlan {
    std::vector<int> kernelOfKey;         ///< per key: its spectrum, −1 = spread directly
    std::vector<int> keyOfKernel;
    std::vector<std::vector<Cf>> spectra;  ///< N×N, scaled by 1/N² (the inverse transform's factor, once)
    std::unique_ptr<FftPlan> fft;          ///< N = an FFT size ≥ tile + 2·radius
    int radius = 0;                        ///< widest table convolved
    int reach = 0;                         ///< widest table of any fragment
    KernelUse bounds;                      ///< output pixels of all the slab's fragments

    /// The padded tile's first column or row for a tile starting at `tileBegin` (the whole tile's, for any
    /// region): where pixel 0 of its transforms lies.
    int paddedOrigin(int tileBegin) const { return tileBegin - radius; }
};

/// The slab's uses of every key, the rows shared between threads in bands and the bands' tallies merged.
std::vector<KernelUse> measureUses(const LayerJob& job, const KernelIndex& index, const SlabFragments& slab,
                                   KernelUse& bounds)
{
    const FragmentField& f = *job.field;
    const int s = f.supersample, rows = f.window.height();
    constexpr int kRowsPerBand = 32;
    const int bands = (rows + kRowsPerBand - 1) / kRowsPerBand;
    std::vector<std::vector<KernelUse>> bandUses(static_cast<size_t>(bands));
    std::vector<KernelUse> bandBounds(static_cast<size_t>(bands));
    OIIO::parallel_for(int64_t(0), int64_t(bands), [&](int64_t b) {
        std::vector<KernelUse> uses(size_t(index.size()));
        KernelUse bounds;  // bandBounds[b] shares a cache line with its neighbours, which other threads write
        for (const FragmentRows* part : slab.parts()) {
            if (part->size() == 0)
                continue;
            for (int row = int(b) * kRowsPerBand; row < std::min(rows, int(b + 1) * kRowsPerBand); ++row)
                for (uint32_t i = part->rowStart[size_t(row)]; i < part->rowStart[size_t(row) + 1]; ++i) {
                    const int ix = part->x[i], iy = f.window.ybegin + row;
                    bounds.add(floorDiv(ix, s), floorDiv(iy, s));
                    forEachLevel(*part, job.groups->size(), i, [&](size_t g, int level, float) {
                        uses[size_t(index.key(g, level, ix, iy, part->inFront[i] != 0))].add(floorDiv(ix, s),
                                                                                           floorDiv(iy, s));
                    });
                }
        }
        bandUses[size_t(b)] = std::move(uses);
        bandBounds[size_t(b)] = bounds;
    }, parallelItems(job.nthreads));
    std::vector<KernelUse> uses(size_t(index.size()));
    for (int b = 0; b < bands; ++b) {
        bounds.merge(bandBounds[size_t(b)]);
        for (size_t k = 0; k < uses.size(); ++k)
            uses[k].merge(bandUses[size_t(b)][k]);
    }
    return uses;
}

/// Whether convolving a key's fragments tile by tile costs less than spreading each with its table.
bool cheaperByFft(const TileGrid& grid, const KernelUse& use, int radius)
{
    const double n = fftSize(kTile_px + 2 * radius);
    const int tiles = grid.countMeeting(use.x0 - radius, use.x1 + radius, use.y0 - radius, use.y1 + radius);
    const double side = 2.0 * radius + 1.0;
    return tiles * n * n * std::log2(n) * kFftPointCost < double(use.fragments) * side * side;
}

/// The spectrum of a table placed with its centre at the origin of an N×N periodic array, reversed for a
/// rotated key (the spread reads such tables backwards: T'(d) = T(−d)).
std::vector<Cf> kernelSpectrum(const PsfTable& t, bool reversed, const FftPlan& plan)
{
    const int n = plan.size(), r = t.radius;
    const float scale = 1.0f / (float(n) * float(n));
    std::vector<Cf> spectrum(size_t(n) * size_t(n)), scratch(8 * size_t(n));
    for (int dy = -r; dy <= r; ++dy)
        for (int dx = -r; dx <= r; ++dx)
            spectrum[size_t((dy + n) % n) * size_t(n) + size_t((dx + n) % n)].re =
                scale * (reversed ? t.at(-dx, -dy) : t.at(dx, dy));
    plan.forward2d(spectrum.data(), scratch.data());
    return spectrum;
}

SlabPlan planSlab(const LayerJob& job, const KernelIndex& index, const TileGrid& grid, const SlabFragments& slab)
{
    SlabPlan plan;
    const std::vector<KernelUse> uses = measureUses(job, index, slab, plan.bounds);
    plan.kernelOfKey.assign(uses.size(), -1);
    plan.reach = slab.maxTableRadius;
    for (int key = 0; key < int(uses.size()); ++key) {
        if (uses[size_t(key)].fragments == 0)
            continue;
        const int radius = index.table(key).radius;
        plan.reach = std::max(plan.reach, radius);  // a merged table may be a step wider than a fragment's own
        if (!cheaperByFft(grid, uses[size_t(key)], radius))
            continue;
        plan.kernelOfKey[size_t(key)] = int(plan.keyOfKernel.size());
        plan.keyOfKernel.push_back(key);
        plan.radius = std::max(plan.radius, radius);
    }
    if (plan.keyOfKernel.empty())
        return plan;
    plan.fft = FftPlan::make(fftSize(kTile_px + 2 * plan.radius));
    plan.spectra.resize(plan.keyOfKernel.size());
    OIIO::parallel_for(int64_t(0), int64_t(plan.spectra.size()), [&](int64_t k) {
        const int key = plan.keyOfKernel[size_t(k)];
        plan.spectra[size_t(k)] = kernelSpectrum(index.table(key), index.rotated(key), *plan.fft);
    }, parallelItems(job.nthreads));
    return plan;
}

/// A fragment's share of one convolution: its values · weight at pixel (x, y) of the padded tile. 16 bytes: each
/// thread holds a padded tile's worth (150 k of them at the bench frame's 128 px blur).
struct Contribution {
    const float* values;
    float weight;
    uint16_t x, y;
};

/// What one thread reuses from tile to tile.
struct TileScratch {
    std::vector<std::vector<Contribution>> contributions;  ///< per kernel, in scan order
    std::vector<Cf> image, sums, fft;
    std::vector<float> layer, scales;
    std::vector<uint8_t> rowNonzero;
};

/// Channel pairs: two real channels travel as one complex image (R + iG), since the kernels are real.
struct ChannelPairs {
    std::vector<int> first;  ///< per group, its first pair
    int count = 0;

    explicit ChannelPairs(const std::vector<ChannelGroup>& groups)
    {
        for (const ChannelGroup& g : groups) {
            first.push_back(count);
            count += int(g.channels.size() + 1) / 2;
        }
    }
};

/// The layer's tile += each kernel's contributions convolved with it: per channel pair, the contributions
/// deposited at their pixels of the padded tile, transformed, multiplied by the kernel's spectrum and summed
/// over kernels (conjugated, so that one more forward transform inverts the sum).
void convolveTile(const LayerJob& job, const GroupLayout& layout, const SlabPlan& plan, const KernelIndex& index,
                  const OIIO::ROI& tile, Band& layer, TileScratch& t)
{
    const FftPlan& fft = *plan.fft;
    const int n = fft.size();
    const size_t area = size_t(n) * size_t(n);
    const int ox = plan.paddedOrigin(tile.xbegin), oy = plan.paddedOrigin(tile.ybegin);
    const ChannelPairs pairs(*job.groups);
    t.sums.resize(area * size_t(pairs.count));  // each pair's first kernel writes its sum: no zeroing
    t.image.resize(area);
    t.fft.resize(8 * size_t(n));
    std::vector<uint8_t> used(size_t(pairs.count), 0);
    for (size_t k = 0; k < plan.spectra.size(); ++k) {
        if (t.contributions[k].empty())
            continue;
        const size_t g = index.group(plan.keyOfKernel[k]);
        const std::vector<int>& channels = (*job.groups)[g].channels;
        for (size_t p = 0; 2 * p < channels.size(); ++p) {
            std::fill(t.image.begin(), t.image.end(), Cf{});
            t.rowNonzero.assign(size_t(n), 0);
            for (const Contribution& c : t.contributions[k]) {
                const float* v = c.values;
                Cf& at = t.image[size_t(c.y) * size_t(n) + size_t(c.x)];
                at.re += c.weight * v[channels[2 * p]];
                at.im += 2 * p + 1 < channels.size() ? c.weight * v[channels[2 * p + 1]] : 0.0f;
                t.rowNonzero[c.y] = 1;
            }
            fft.forward2d(t.image.data(), t.fft.data(), t.rowNonzero.data());  // a slab's edge leaves rows empty
            const size_t pair = size_t(pairs.first[g]) + p;
            Cf* sum = &t.sums[pair * area];
            const std::vector<Cf>& spectrum = plan.spectra[k];
            if (used[pair]) {
                for (size_t i = 0; i < area; ++i) {
                    const Cf product = t.image[i] * spectrum[i];
                    sum[i].re += product.re, sum[i].im -= product.im;
                }
            } else {
                for (size_t i = 0; i < area; ++i) {
                    const Cf product = t.image[i] * spectrum[i];
                    sum[i].re = product.re, sum[i].im = -product.im;
                }
            }
            used[pair] = 1;
        }
    }
    for (size_t g = 0; g < job.groups->size(); ++g) {
        const std::vector<int>& channels = (*job.groups)[g].channels;
        for (size_t p = 0; 2 * p < channels.size(); ++p) {
            const size_t pair = size_t(pairs.first[g]) + p;
            if (!used[pair])
                continue;
            Cf* sum = &t.sums[pair * area];
            // conj(F(conj(X))) = N²·F⁻¹(X), the 1/N² in the spectra; only the layer's rows are read back.
            fft.forward2dRows(sum, t.fft.data(), layer.y0 - oy, layer.y1 - oy);
            const int a = layout.firstPlane[g] + int(2 * p), b = 2 * p + 1 < channels.size() ? a + 1 : -1;
            for (int y = layer.y0; y < layer.y1; ++y)
                for (int x = layer.x0; x < layer.x1; ++x) {
                    const Cf v = sum[size_t(y - oy) * size_t(n) + size_t(x - ox)];
                    *layer.at(a, x, y) += v.re;
                    if (b >= 0)
                        *layer.at(b, x, y) -= v.im;
                }
        }
    }
}

/// One slab's layer over the part of a tile in the region: the direct spreads, then the convolutions.
void spreadTile(const LayerJob& job, const GroupLayout& layout, const SlabPlan& plan, const KernelIndex& index,
                const SlabFragments& slab, const OIIO::ROI& tile, Band& layer, TileScratch& t)
{
    const FragmentField& f = *job.field;
    const int s = f.supersample, C = f.channels.count();
    t.contributions.resize(plan.spectra.size());
    for (std::vector<Contribution>& kernel : t.contributions)
        kernel.clear();
    const int n = plan.fft ? plan.fft->size() : 0;
    const int ox = plan.paddedOrigin(tile.xbegin), oy = plan.paddedOrigin(tile.ybegin);
    t.scales.resize(layout.widestGroup + 1);
    for (const FragmentRows* part : slab.parts())
        forEachFragmentNear(f, *part, layer, plan.reach, [&](uint32_t i, int ix, int iy) {
            const float* values = &part->values[size_t(i) * size_t(C)];
            const bool inFront = part->inFront[i] != 0;
            forEachLevel(*part, job.groups->size(), i, [&](size_t g, int level, float weight) {
                const int kernel = plan.kernelOfKey[size_t(index.key(g, level, ix, iy, inFront))];
                if (kernel < 0)
                    spreadLevel(*job.groups, layout, g, level, weight, ix, iy, s, inFront, values, t.scales.data(),
                                layer);
                else if (const int x = floorDiv(ix, s) - ox, y = floorDiv(iy, s) - oy;
                         x >= 0 && x < n && y >= 0 && y < n) {  // beyond the padding its table misses the tile
                    t.contributions[size_t(kernel)].push_back({values, weight, uint16_t(x), uint16_t(y)});
                }
            });
        });
    if (std::any_of(t.contributions.begin(), t.contributions.end(), [](const auto& k) { return !k.empty(); }))
        convolveTile(job, layout, plan, index, tile, layer, t);
}

/// The part of a tile in the region: zero wide where they do not meet.
OIIO::ROI partIn(const OIIO::ROI& tile, const OIIO::ROI& region)
{
    OIIO::ROI part = OIIO::roi_intersection(tile, region);
    if (part.width() <= 0 || part.height() <= 0)
        part.xend = part.xbegin, part.yend = part.ybegin;
    return part;
}

bool reaches(const KernelUse& bounds, int reach, const OIIO::ROI& tile)
{
    return bounds.fragments > 0 && bounds.x0 - reach < tile.xend && bounds.x1 + reach > tile.xbegin
           && bounds.y0 - reach < tile.yend && bounds.y1 + reach > tile.ybegin;
}

}  // namespace

int compositeLayersFft(const LayerJob& job, int mergedLevels)
{
    const GroupLayout layout(*job.groups, false);
    const std::vector<int> plane = planesOfChannels(*job.groups, layout, job.field->channels.count());
    const KernelIndex index(*job.groups, layout, mergedLevels);
    const TileGrid grid(job.window);
    const RunningComposite running(job);
    const auto inRegion = [&](int64_t i) { return partIn(grid.tile(int(i)), job.region).width() > 0; };
    OIIO::parallel_for(int64_t(0), int64_t(grid.count()), [&](int64_t i) {
        if (inRegion(i))
            running.clear(partIn(grid.tile(int(i)), job.region));
    }, parallelItems(job.nthreads));
    const std::vector<SlabFragments>& slabs = job.field->slabs;
    int kernels = 0;
    for (size_t s = 0; s < slabs.size(); ++s) {
        const SlabPlan plan = planSlab(job, index, grid, slabs[s]);
        kernels += int(plan.spectra.size());
        forEachBalanced(int64_t(grid.count()), job.nthreads, [&](int64_t i) {
            const OIIO::ROI tile = grid.tile(int(i));
            if (!inRegion(i) || !reaches(plan.bounds, plan.reach, tile))
                return;
            thread_local TileScratch scratch;
            Band layer(partIn(tile, job.region), layout.planes, scratch.layer);
            spreadTile(job, layout, plan, index, slabs[s], tile, layer, scratch);
            overLayer(job.field->channels, plane, layer, running);
        });
        job.field->slabs[s].release();
        if (job.progress)
            job.progress(float(s + 1) / float(slabs.size()));
    }
    OIIO::parallel_for(int64_t(0), int64_t(grid.count()), [&](int64_t i) {
        if (inRegion(i))
            running.finish(partIn(grid.tile(int(i)), job.region));
    }, parallelItems(job.nthreads));
    return kernels;
}

}  // namespace focus::detail
