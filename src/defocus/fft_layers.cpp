#include "defocus/fft_layers.h"

#include <OpenImageIO/parallel.h>

#include <algorithm>
#include <climits>
#include <cmath>
#include <memory>
#include <utility>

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
/// A slab whose tables are wide convolves on a grid of cells of 2, 4, 8 or 16 output pixels a side, so long as
/// each table keeps this many cells of radius: a spread of radius r leaves little finer than about 1/r cycles a
/// pixel, so the grid coarser by r/24 loses almost nothing (its splat, cell and bilinear read-back add a blur of
/// σ ≈ 0.65 cells, under 3 % of r; at r/16 a fine checker's residual ripple moved the image 1.5·10⁻³ of its
/// mean) while its transforms shrink with the square of the cell.
constexpr int kCoarseCellsPerRadius = 24;

/// Where output pixel x (counted from the padded tile's first) lies among the cells: the cell at or before its
/// centre and the weight of the one after.
struct CellRead {
    int first;
    float next;
};

/// The grid a slab convolves on: square cells of `cell` output pixels a side (1: the output's own pixels).
struct CellGrid {
    int cell = 1;

    /// A table of radius r on this grid: r itself on the output's pixels; on cells, the radius of the cells its
    /// pixels fall into (the cells' centres lie half a cell from their edges).
    int radius(int r) const { return cell == 1 ? r : (r + cell / 2 + cell - 1) / cell; }
    /// Cells of padding around a tile: the radius, and on cells one more for the splat's and the read-back's
    /// neighbours.
    int padding(int r) const { return cell == 1 ? r : radius(r) + 1; }
    /// The transforms' size for a tile padded for tables of radius r.
    int fftSize(int r) const { return detail::fftSize(kTile_px / cell + 2 * padding(r)); }
    /// Whether a table of radius r keeps enough cells on this grid.
    bool holds(int r) const { return cell == 1 || r >= kCoarseCellsPerRadius * cell; }
    /// Output pixel x's centre among the cells, cell k's centre at k.
    CellRead read(int x) const
    {
        const float u = (float(x) + 0.5f) / float(cell) - 0.5f;
        const int first = int(std::floor(u));
        return {first, u - float(first)};
    }
};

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
    int level(int key) const { return key / (2 * phases_ * phases_) % levels_; }
    /// The key at level 0 of the same group, phase and rotation: the keys of a family differ in level only.
    int family(int key) const { return key - level(key) * 2 * phases_ * phases_; }
    /// The CoC radius of the key's level.
    double cocRadius_px(int key) const { return groups_[group(key)].bank->levelRadius_px(level(key)); }
    bool rotated(int key) const { return key % 2 == 1; }
    const PsfTable& table(int key) const
    {
        const int phase = key / 2 % (phases_ * phases_);
        return sampleTable(*groups_[group(key)].bank, level(key), phase % phases_, phase / phases_, rotated(key));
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

/// The kernels a key's fragments are convolved with: `lower` with weight 1 − upperWeight and `upper` with
/// upperWeight (a coarse grid's kernels lie a step of radius apart); lower = −1: spread directly.
struct KernelShare {
    int lower = -1, upper = -1;
    float upperWeight = 0.0f;
};

/// What a slab convolves in the frequency domain, and where.
struct SlabPlan {
    std::vector<KernelShare> shareOfKey;   ///< per key
    std::vector<int> keyOfKernel;
    std::vector<std::vector<Cf>> spectra;  ///< N×N, scaled by 1/N² (the inverse transform's factor, once)
    std::unique_ptr<FftPlan> fft;          ///< N = cells.fftSize(radius): cells of a tile and its padding
    CellGrid cells;                        ///< what the convolutions run on
    int radius = 0;                        ///< widest table convolved, output pixels
    int reach = 0;                         ///< widest table of any fragment
    KernelUse bounds;                      ///< output pixels of all the slab's fragments

    /// The padded tile's first column or row for a tile starting at `tileBegin` (the whole tile's, for any
    /// region): where pixel 0 of its transforms' first cell lies.
    int paddedOrigin(int tileBegin) const { return tileBegin - cells.padding(radius) * cells.cell; }
    /// Output pixels the transforms span a side.
    int span() const { return fft ? fft->size() * cells.cell : 0; }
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

/// Multiply-adds per channel of spreading a key's fragments each with its table.
double directCost(const KernelUse& use, int radius)
{
    const double side = 2.0 * radius + 1.0;
    return double(use.fragments) * side * side;
}

/// The same, in the cost model's units, of convolving them tile by tile on `cells`.
double fftCost(const TileGrid& tiles, const KernelUse& use, int radius, const CellGrid& cells)
{
    const double n = cells.fftSize(radius);
    const int meeting = tiles.countMeeting(use.x0 - radius, use.x1 + radius, use.y0 - radius, use.y1 + radius);
    return meeting * n * n * std::log2(n) * kFftPointCost;
}

/// Whether a key is convolved on `cells`: its table keeps enough cells there and that costs less than its
/// direct spread.
bool convolvedOn(const CellGrid& cells, const TileGrid& tiles, const KernelUse& use, int radius)
{
    return cells.holds(radius) && fftCost(tiles, use, radius, cells) < directCost(use, radius);
}

/// The cells a slab's keys cost least on, each key convolved where convolvedOn says so and spread otherwise:
/// the output's own pixels for a slab of narrow tables.
CellGrid cheapestCells(const TileGrid& tiles, const KernelIndex& index, const std::vector<KernelUse>& uses,
                       int coarsestCell)
{
    CellGrid best;
    double bestCost = 0.0;
    for (int cell = 1; cell <= coarsestCell; cell *= 2) {
        const CellGrid cells{cell};
        double cost = 0.0;
        for (int key = 0; key < int(uses.size()); ++key)
            if (const KernelUse& use = uses[size_t(key)]; use.fragments > 0) {
                const int radius = index.table(key).radius;
                cost += convolvedOn(cells, tiles, use, radius) ? fftCost(tiles, use, radius, cells)
                                                               : directCost(use, radius);
            }
        if (cell == 1 || cost < bestCost)
            best = cells, bestCost = cost;
    }
    return best;
}

/// The spectrum of a table placed with its centre at the origin of an N×N periodic array of cells, reversed for
/// a rotated key (the spread reads such tables backwards: T'(d) = T(−d)). On coarse cells each cell holds the
/// table's mean over the cell·cell pixels about its centre — a trapezoid of cell + 1 pixels a side whose end
/// pixels, shared with the neighbouring cells, count half — so that the cells partition the table.
std::vector<Cf> kernelSpectrum(const PsfTable& t, bool reversed, const CellGrid& cells, const FftPlan& plan)
{
    const int n = plan.size(), r = t.radius, d = cells.cell, half = d / 2, reach = cells.radius(r);
    const float scale = 1.0f / (float(n) * float(n) * float(d) * float(d));
    const auto share = [&](int a) { return d > 1 && std::abs(a) == half ? 0.5f : 1.0f; };
    std::vector<Cf> spectrum(size_t(n) * size_t(n)), scratch(8 * size_t(n));
    for (int jy = -reach; jy <= reach; ++jy)
        for (int jx = -reach; jx <= reach; ++jx) {
            float sum = 0.0f;
            for (int b = -half; b <= half; ++b)
                for (int a = -half; a <= half; ++a)
                    if (const int dx = d * jx + a, dy = d * jy + b; std::abs(dx) <= r && std::abs(dy) <= r)
                        sum += share(a) * share(b) * (reversed ? t.at(-dx, -dy) : t.at(dx, dy));
            spectrum[size_t((jy + n) % n) * size_t(n) + size_t((jx + n) % n)].re = scale * sum;
        }
    plan.forward2d(spectrum.data(), scratch.data());
    return spectrum;
}

/// plan's kernels for the convolved keys: on the output's pixels each key its own; on
/// coarser cells, of each family, representatives at most half a cell apart in CoC radius where the keys allow
/// (the first, then each time the farthest key within half a cell of the last), each key between two shared
/// linearly by radius: the cells' splat and read-back blur more than such a step, and a slab of continuous depth
/// holds dozens of keys a pixel of radius apart, each one transform a tile more.
void shareKernels(const KernelIndex& index, std::vector<int> convolved, SlabPlan& plan)
{
    std::sort(convolved.begin(), convolved.end(), [&](int a, int b) {
        return std::make_pair(index.family(a), index.level(a)) < std::make_pair(index.family(b), index.level(b));
    });
    const double step_px = plan.cells.cell == 1 ? 0.0 : 0.5 * plan.cells.cell;
    for (size_t first = 0, end; first < convolved.size(); first = end) {
        const int family = index.family(convolved[first]);
        end = first;
        while (end < convolved.size() && index.family(convolved[end]) == family)
            ++end;
        std::vector<size_t> kept{first};  // keys of the family, as positions in `convolved`
        for (size_t i = first + 1; i < end; ++i) {
            const double last = index.cocRadius_px(convolved[kept.back()]);
            if (i + 1 == end || index.cocRadius_px(convolved[i + 1]) - last > step_px)
                kept.push_back(i);
        }
        for (size_t k = 0; k < kept.size(); ++k) {
            const int key = convolved[kept[k]];
            plan.shareOfKey[size_t(key)].lower = int(plan.keyOfKernel.size());
            plan.keyOfKernel.push_back(key);
            if (k == 0)
                continue;
            const double below = index.cocRadius_px(convolved[kept[k - 1]]), above = index.cocRadius_px(key);
            for (size_t i = kept[k - 1] + 1; i < kept[k]; ++i) {
                KernelShare& share = plan.shareOfKey[size_t(convolved[i])];
                share.lower = plan.shareOfKey[size_t(convolved[kept[k - 1]])].lower;
                share.upper = plan.shareOfKey[size_t(key)].lower;
                share.upperWeight = float((index.cocRadius_px(convolved[i]) - below) / (above - below));
            }
        }
    }
}

SlabPlan planSlab(const LayerJob& job, const KernelIndex& index, const TileGrid& grid, const SlabFragments& slab,
                  int coarsestCell)
{
    SlabPlan plan;
    const std::vector<KernelUse> uses = measureUses(job, index, slab, plan.bounds);
    plan.shareOfKey.assign(uses.size(), KernelShare{});
    plan.reach = slab.maxTableRadius;
    plan.cells = cheapestCells(grid, index, uses, coarsestCell);
    std::vector<int> convolved;
    for (int key = 0; key < int(uses.size()); ++key) {
        if (uses[size_t(key)].fragments == 0)
            continue;
        const int radius = index.table(key).radius;
        plan.reach = std::max(plan.reach, radius);  // a merged table may be a step wider than a fragment's own
        if (!convolvedOn(plan.cells, grid, uses[size_t(key)], radius))
            continue;
        convolved.push_back(key);
        plan.radius = std::max(plan.radius, radius);
    }
    shareKernels(index, convolved, plan);
    if (plan.keyOfKernel.empty())
        return plan;
    plan.fft = FftPlan::make(plan.cells.fftSize(plan.radius));
    plan.spectra.resize(plan.keyOfKernel.size());
    OIIO::parallel_for(int64_t(0), int64_t(plan.spectra.size()), [&](int64_t k) {
        const int key = plan.keyOfKernel[size_t(k)];
        plan.spectra[size_t(k)] = kernelSpectrum(index.table(key), index.rotated(key), plan.cells, *plan.fft);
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

/// image += value deposited for padded-tile pixel (x, y): into its own cell on the output's pixels, else shared
/// bilinearly between the four cells about its centre, which keeps its position to within a fraction of a pixel.
void deposit(const CellGrid& cells, int x, int y, Cf value, std::vector<Cf>& image, std::vector<uint8_t>& rowNonzero)
{
    const int n = int(rowNonzero.size());
    if (cells.cell == 1) {
        Cf& at = image[size_t(y) * size_t(n) + size_t(x)];
        at.re += value.re, at.im += value.im;
        rowNonzero[size_t(y)] = 1;
        return;
    }
    const CellRead column = cells.read(x), row = cells.read(y);
    for (int j = 0; j < 2; ++j)
        for (int i = 0; i < 2; ++i) {
            const int cx = column.first + i, cy = row.first + j;
            if (cx < 0 || cx >= n || cy < 0 || cy >= n)  // a cell off the padding reaches no pixel of the tile
                continue;
            const float share = (i ? column.next : 1.0f - column.next) * (j ? row.next : 1.0f - row.next);
            Cf& at = image[size_t(cy) * size_t(n) + size_t(cx)];
            at.re += share * value.re, at.im += share * value.im;
            rowNonzero[size_t(cy)] = 1;
        }
}

/// The layer's planes a (and b, unless −1) += the real and negated imaginary parts of the convolved sum, read
/// at each pixel of the layer: its own cell, or bilinearly from the cells about it. Only the rows of cells read
/// are inverted (by one forward transform of the conjugated sum).
void readBack(const FftPlan& fft, const CellGrid& cells, int ox, int oy, Cf* sum, Cf* scratch, int a, int b,
              Band& layer)
{
    const size_t n = size_t(fft.size());
    if (cells.cell == 1) {
        // conj(F(conj(X))) = N²·F⁻¹(X), the 1/N² in the spectra; only the layer's rows are read back.
        fft.forward2dRows(sum, scratch, layer.y0 - oy, layer.y1 - oy);
        for (int y = layer.y0; y < layer.y1; ++y)
            for (int x = layer.x0; x < layer.x1; ++x) {
                const Cf v = sum[size_t(y - oy) * n + size_t(x - ox)];
                *layer.at(a, x, y) += v.re;
                if (b >= 0)
                    *layer.at(b, x, y) -= v.im;
            }
        return;
    }
    fft.forward2dRows(sum, scratch, cells.read(layer.y0 - oy).first, cells.read(layer.y1 - 1 - oy).first + 2);
    std::vector<CellRead> columns;
    for (int x = layer.x0; x < layer.x1; ++x)
        columns.push_back(cells.read(x - ox));
    const auto lerp = [](Cf p, Cf q, float t) { return Cf{p.re + t * (q.re - p.re), p.im + t * (q.im - p.im)}; };
    for (int y = layer.y0; y < layer.y1; ++y) {
        const CellRead row = cells.read(y - oy);
        const Cf* above = sum + size_t(row.first) * n;
        const Cf* below = above + n;
        for (int x = layer.x0; x < layer.x1; ++x) {
            const CellRead c = columns[size_t(x - layer.x0)];
            const Cf v = lerp(lerp(above[c.first], above[c.first + 1], c.next),
                              lerp(below[c.first], below[c.first + 1], c.next), row.next);
            *layer.at(a, x, y) += v.re;
            if (b >= 0)
                *layer.at(b, x, y) -= v.im;
        }
    }
}

/// The layer's tile += each kernel's contributions convolved with it: per channel pair, the contributions
/// deposited at their cells of the padded tile, transformed, multiplied by the kernel's spectrum and summed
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
                const Cf value{c.weight * v[channels[2 * p]],
                               2 * p + 1 < channels.size() ? c.weight * v[channels[2 * p + 1]] : 0.0f};
                deposit(plan.cells, c.x, c.y, value, t.image, t.rowNonzero);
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
            const int a = layout.firstPlane[g] + int(2 * p), b = 2 * p + 1 < channels.size() ? a + 1 : -1;
            readBack(fft, plan.cells, ox, oy, &t.sums[pair * area], t.fft.data(), a, b, layer);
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
    const int span = plan.span();
    const int ox = plan.paddedOrigin(tile.xbegin), oy = plan.paddedOrigin(tile.ybegin);
    t.scales.resize(layout.widestGroup + 1);
    for (const FragmentRows* part : slab.parts())
        forEachFragmentNear(f, *part, layer, plan.reach, [&](uint32_t i, int ix, int iy) {
            const float* values = &part->values[size_t(i) * size_t(C)];
            const bool inFront = part->inFront[i] != 0;
            forEachLevel(*part, job.groups->size(), i, [&](size_t g, int level, float weight) {
                const KernelShare& share = plan.shareOfKey[size_t(index.key(g, level, ix, iy, inFront))];
                if (share.lower < 0)
                    spreadLevel(*job.groups, layout, g, level, weight, ix, iy, s, inFront, values, t.scales.data(),
                                layer);
                else if (const int x = floorDiv(ix, s) - ox, y = floorDiv(iy, s) - oy;
                         x >= 0 && x < span && y >= 0 && y < span) {  // beyond the padding it misses the tile
                    const float upper = weight * share.upperWeight;
                    t.contributions[size_t(share.lower)].push_back({values, weight - upper, uint16_t(x), uint16_t(y)});
                    if (share.upper >= 0)
                        t.contributions[size_t(share.upper)].push_back({values, upper, uint16_t(x), uint16_t(y)});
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

/// The output pixels of the region that the slab's fragments reach (their bounds grown by the widest table):
/// elsewhere its layer is empty and leaves the composite as it is.
OIIO::ROI reachedRegion(const SlabPlan& plan, const OIIO::ROI& region)
{
    if (plan.bounds.fragments == 0)
        return OIIO::ROI(region.xbegin, region.xbegin, region.ybegin, region.ybegin);
    const KernelUse& b = plan.bounds;
    return partIn(OIIO::ROI(b.x0 - plan.reach, b.x1 + plan.reach, b.y0 - plan.reach, b.y1 + plan.reach), region);
}

}  // namespace

int compositeLayersFft(const LayerJob& job, int mergedLevels, int coarsestCell_px)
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
        const SlabPlan plan = planSlab(job, index, grid, slabs[s], coarsestCell_px);
        kernels += int(plan.spectra.size());
        const OIIO::ROI reached = reachedRegion(plan, job.region);
        forEachBalanced(int64_t(grid.count()), job.nthreads, [&](int64_t i) {
            const OIIO::ROI tile = grid.tile(int(i)), part = partIn(tile, reached);
            if (part.width() == 0)
                return;
            thread_local TileScratch scratch;
            Band layer(part, layout.planes, scratch.layer);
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
