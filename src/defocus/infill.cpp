#include "defocus/infill.h"

#include <OpenImageIO/parallel.h>

#include <algorithm>
#include <climits>
#include <cmath>
#include <memory>
#include <utility>

#include "util/parallel.h"
#include "util/heap.h"
#include "util/roi_index.h"

namespace focus::detail {

namespace {

/// When a grid pixel is known (0: from the samples; step n: by the n-th ring, set as it joins that ring), 16 bits:
/// the grid is the in-fill's peak (a background slab's spans the padded frame), and the steps stay far below this.
using Step = uint16_t;
constexpr Step kUnknown = UINT16_MAX;
constexpr int kLastStep = UINT16_MAX - 2;  // its next ring's step is not kUnknown

/// A grid pixel's flags, one byte: it holds fragments or an estimate; an estimate there becomes a fragment.
constexpr uint8_t kContent = 1, kReceives = 2;

/// A slab whose samples' CoC radii keep this many cells of radius has its fills merged per cell of 2 to 16 output
/// pixels a side: its spread leaves nothing finer than about 1/r cycles a pixel, so one fragment at the centroid
/// of a cell's filled pixels, carrying their sum, spreads as they would.
constexpr int kCellsPerRadius = 8;

/// The estimate's mean reaches at most this many output pixels: wide enough to average a fine texture, and the
/// cost grows with its square.
constexpr int kWidestMean_px = 4;

/// Rings smaller than this are filled and followed on one thread: the threads' start costs more than the work.
constexpr size_t kSmallRing = 2048;
/// Bands of rows a ring's next is found in: a few per thread.
constexpr int kRingBands = 16;

/// One slab over the field's window: per pixel the sum of its fragments' values and their alpha-weighted radius
/// (what it passes on to the rings), when it became known (kUnknown: not yet), and its flags.
struct SlabGrid {
    OIIO::ROI window;
    int channels = 0;
    // Left uninitialised when allocated: each slab's rows set their own (prepareGrid), so that the first touch
    // of the pages, their faults, is shared by the threads.
    std::unique_ptr<float[]> values, radius;
    std::unique_ptr<Step[]> knownAt;
    std::unique_ptr<uint8_t[]> flags;

    size_t index(int x, int y) const
    {
        return pixelIndex(window, x, y);
    }
    float* valuesAt(size_t p) { return &values[p * size_t(channels)]; }
    bool content(size_t p) const { return flags[p] & kContent; }
    bool receives(size_t p) const { return flags[p] & kReceives; }
    void setContent(size_t p, bool on) { flags[p] = uint8_t(on ? flags[p] | kContent : flags[p] & ~kContent); }
};

/// The pixels the slab's fragments occupy, grown by `margin` (no farther than the field's window).
OIIO::ROI slabWindow(const FragmentField& field, const FragmentRows& slab, int margin)
{
    OIIO::ROI box(INT_MAX, INT_MIN, INT_MAX, INT_MIN);
    for (int y = field.window.ybegin; y < field.window.yend; ++y) {
        const size_t row = size_t(y - field.window.ybegin);
        const uint32_t first = slab.rowStart[row], end = slab.rowStart[row + 1];
        if (first == end)
            continue;
        // A row's fragments are in increasing x: its first and last bound it.
        box.xbegin = std::min(box.xbegin, int(slab.x[first])), box.xend = std::max(box.xend, int(slab.x[end - 1]) + 1);
        box.ybegin = std::min(box.ybegin, y), box.yend = std::max(box.yend, y + 1);
    }
    box.xbegin -= margin, box.xend += margin, box.ybegin -= margin, box.yend += margin;
    return OIIO::roi_intersection(box, field.window);
}

/// The grid's arrays sized for every slab's window at once, `pixels` the largest: grown slab after slab, they
/// were allocated and faulted in afresh for each, one thread zeroing them while the others waited.
void sizeGrid(SlabGrid& grid, size_t pixels, int channels)
{
    grid.channels = channels;
    grid.values.reset(new float[pixels * size_t(channels)]);
    grid.radius.reset(new float[pixels]);
    grid.knownAt.reset(new Step[pixels]);
    grid.flags.reset(new uint8_t[pixels]);
}

/// The grid over `window` (sized for it: sizeGrid): the slab's fragments summed per pixel, what is known where.
void prepareGrid(const FragmentField& field, int slabNumber, const FragmentRows& slab, const OIIO::ROI& window,
                 SlabGrid& grid, int nthreads)
{
    grid.window = window;
    OIIO::parallel_for(int64_t(window.ybegin), int64_t(window.yend), [&](int64_t y64) {  // rows apart: no races
        const int y = int(y64);
        std::vector<float> weight(size_t(window.width()), 0.0f);  // a row's fragments lie in its own row
        const size_t first = grid.index(window.xbegin, y), width = size_t(window.width());
        std::fill_n(&grid.values[first * size_t(grid.channels)], width * size_t(grid.channels), 0.0f);
        std::fill_n(&grid.radius[first], width, 0.0f);
        for (int x = window.xbegin; x < window.xend; ++x) {
            const size_t p = grid.index(x, y);
            const bool receives = field.unknown(slabNumber, x, y);
            grid.flags[p] = receives ? kReceives : 0;
            grid.knownAt[p] = receives || !field.mostlySeen(slabNumber, x, y) ? kUnknown : 0;
        }
        const size_t row = size_t(y - field.window.ybegin);
        for (uint32_t f = slab.rowStart[row]; f < slab.rowStart[row + 1]; ++f) {
            const size_t p = grid.index(slab.x[f], y);
            const float* v = &slab.values[size_t(f) * size_t(grid.channels)];
            for (int c = 0; c < grid.channels; ++c)
                grid.valuesAt(p)[c] += v[c];
            // The radius of a pixel is its fragments' alpha-weighted mean (a tiny floor keeps alpha-0 glows).
            const float w = std::max(v[field.channels.alpha], 1e-6f);
            grid.radius[p] += w * slab.radius_px[f];
            weight[size_t(slab.x[f] - window.xbegin)] += w;
            grid.setContent(p, true);
        }
        for (int x = window.xbegin; x < window.xend; ++x)
            if (const size_t p = grid.index(x, y); grid.content(p))
                grid.radius[p] /= weight[size_t(x - window.xbegin)];
    }, parallelItems(nthreads));
}

template <class F>
void forNeighbours(const OIIO::ROI& w, int x, int y, F f)
{
    for (int dy = -1; dy <= 1; ++dy)
        for (int dx = -1; dx <= 1; ++dx)
            if ((dx || dy) && w.contains(x + dx, y + dy))
                f(x + dx, y + dy);
}

/// The unknown pixels next to a known one holding fragments, marked known at step 1: the first ring (the estimate
/// spreads from the slab's surfaces; where none are near, the unknown stays empty).
std::vector<size_t> firstRing(SlabGrid& grid, int nthreads)
{
    std::vector<std::vector<size_t>> rows(static_cast<size_t>(grid.window.height()));
    OIIO::parallel_for(int64_t(grid.window.ybegin), int64_t(grid.window.yend), [&](int64_t y64) {
        const int y = int(y64);
        std::vector<size_t> row;  // as nextRing's bands
        for (int x = grid.window.xbegin; x < grid.window.xend; ++x) {
            if (grid.knownAt[grid.index(x, y)] != kUnknown)
                continue;
            bool touches = false;
            forNeighbours(grid.window, x, y, [&](int qx, int qy) {
                const size_t q = grid.index(qx, qy);
                touches |= grid.knownAt[q] == 0 && grid.content(q);
            });
            if (touches)
                row.push_back(grid.index(x, y));
        }
        rows[size_t(y - grid.window.ybegin)] = std::move(row);
    }, parallelItems(nthreads));
    std::vector<size_t> ring;
    for (const std::vector<size_t>& row : rows)
        ring.insert(ring.end(), row.begin(), row.end());
    for (size_t p : ring)  // after every row has looked at its neighbours' steps
        grid.knownAt[p] = 1;
    return ring;
}

/// Ring `step`: every pixel takes the mean of the pixels within `reach` known before this step (the slab's own
/// blur averages the estimate over its circle of confusion anyway, and a wider mean does not copy one row of a
/// fine texture into the hole), in place: the ring's pixels are known at this step, not before it, so none reads
/// another's and the order does not matter.
void fillRing(SlabGrid& grid, const std::vector<size_t>& ring, Step step, int reach, int nthreads)
{
    const int C = grid.channels, W = grid.window.width();
    const int threads = ring.size() < kSmallRing ? 1 : nthreads;
    OIIO::parallel_for(size_t(0), ring.size(), [&](size_t i) {
        const size_t p = ring[i];
        const int x = grid.window.xbegin + int(p % size_t(W)), y = grid.window.ybegin + int(p / size_t(W));
        float* mean = grid.valuesAt(p);
        std::fill_n(mean, C, 0.0f);
        float radius = 0.0f;
        int known = 0, withContent = 0;
        const OIIO::ROI box(std::max(x - reach, grid.window.xbegin), std::min(x + reach + 1, grid.window.xend),
                            std::max(y - reach, grid.window.ybegin), std::min(y + reach + 1, grid.window.yend));
        for (int qy = box.ybegin; qy < box.yend; ++qy)
            for (int qx = box.xbegin; qx < box.xend; ++qx) {
                const size_t q = grid.index(qx, qy);
                if (grid.knownAt[q] >= step)
                    continue;
                ++known;
                for (int c = 0; c < C; ++c)
                    mean[c] += grid.valuesAt(q)[c];
                if (grid.content(q)) {
                    radius += grid.radius[q];
                    ++withContent;
                }
            }
        for (int c = 0; c < C; ++c)
            mean[c] /= float(known);
        grid.radius[p] = withContent > 0 ? radius / float(withContent) : 0.0f;
        grid.setContent(p, withContent > 0);
    }, parallelItems(threads));
}

/// The unknown neighbours of the pixels of `ring` (in scan order) that received something, in scan order, marked
/// known at `step`: the next ring. In bands of grid rows shared by the threads, each row's such neighbours found
/// from the ring's pixels in the rows beside it, so that every row is marked by one task (the rings were the
/// in-fill's serial part).
std::vector<size_t> nextRing(SlabGrid& grid, const std::vector<size_t>& ring, Step step, int nthreads)
{
    if (ring.empty())
        return {};
    const size_t W = size_t(grid.window.width());
    const size_t r0 = ring.front() / W == 0 ? 0 : ring.front() / W - 1;
    const size_t r1 = std::min(size_t(grid.window.height()), ring.back() / W + 2);  // rows [r0, r1)
    const size_t bands = ring.size() < kSmallRing ? 1 : size_t(kRingBands);
    // Band b starts at the row of the ring's (b/bands)-th pixel, so that the bands hold as many of its pixels
    // each: a ring's top and bottom rows hold long runs and its sides two pixels a row, so bands of equal rows
    // left one thread the runs (two threads took as long as one).
    std::vector<size_t> bandRow(bands + 1, r1);
    bandRow[0] = r0;
    for (size_t b = 1; b < bands; ++b)
        bandRow[b] = std::max(bandRow[b - 1], ring[ring.size() * b / bands] / W);
    std::vector<std::vector<size_t>> found(bands);
    OIIO::parallel_for(size_t(0), bands, [&](size_t b) {
        std::vector<size_t> out;  // found[b]'s header shares a line with its neighbours', which other threads grow
        auto first = ring.begin();
        for (size_t r = bandRow[b]; r < bandRow[b + 1]; ++r) {
            const size_t rowBegin = out.size();
            first = std::lower_bound(first, ring.end(), (r == 0 ? 0 : r - 1) * W);
            for (auto p = first; p != ring.end() && *p < (r + 2) * W; ++p) {
                if (!grid.content(*p))
                    continue;
                const size_t x = *p % W;
                for (size_t qx = x == 0 ? 0 : x - 1; qx <= std::min(W - 1, x + 1); ++qx)
                    if (const size_t q = r * W + qx; q != *p && grid.knownAt[q] == kUnknown) {
                        grid.knownAt[q] = step;
                        out.push_back(q);
                    }
            }
            std::sort(out.begin() + std::ptrdiff_t(rowBegin), out.end());
        }
        found[b] = std::move(out);
    }, parallelItems(nthreads));
    std::vector<size_t> next;
    for (const std::vector<size_t>& band : found)
        next.insert(next.end(), band.begin(), band.end());
    return next;
}

/// Whether the grid's pixel p becomes a filled fragment.
bool isFill(const SlabGrid& grid, size_t p)
{
    return grid.receives(p) && grid.knownAt[p] != kUnknown && grid.content(p);
}

/// A cell's filled pixels as one fill.
struct MergedFill {
    int x, y;       ///< the input pixel nearest their centroid
    float radius;   ///< their alpha-weighted radius
    size_t values;  ///< where their summed values start in the cell row's list
};

/// The filled pixels of one row of cells of `cell` input pixels, merged per cell, ordered by row and then x.
struct MergedRow {
    std::vector<MergedFill> fills;
    std::vector<float> values;
};

MergedRow mergeCellRow(const FragmentField& field, const SlabGrid& grid, int cell, int cy)
{
    const int C = grid.channels;
    const OIIO::ROI& w = grid.window;
    MergedRow row;
    for (int cx = floorDiv(w.xbegin, cell); cx <= floorDiv(w.xend - 1, cell); ++cx) {
        MergedFill m{0, 0, 0.0f, row.values.size()};
        row.values.resize(row.values.size() + size_t(C), 0.0f);
        long long sumX = 0, sumY = 0, n = 0;
        float weight = 0.0f;
        for (int y = std::max(cy * cell, w.ybegin); y < std::min((cy + 1) * cell, w.yend); ++y)
            for (int x = std::max(cx * cell, w.xbegin); x < std::min((cx + 1) * cell, w.xend); ++x)
                if (const size_t p = grid.index(x, y); isFill(grid, p)) {
                    const float* v = &grid.values[p * size_t(C)];
                    for (int c = 0; c < C; ++c)
                        row.values[m.values + size_t(c)] += v[c];
                    const float a = std::max(v[field.channels.alpha], 1e-6f);  // as prepareGrid weighs radii
                    m.radius += a * grid.radius[p], weight += a;
                    sumX += x, sumY += y, ++n;
                }
        if (n == 0) {
            row.values.resize(m.values);
            continue;
        }
        // The nearest pixel, halves rounded up; in doubles, as the sums of a wide cell overflow an int.
        m.x = int(std::floor(double(sumX) / double(n) + 0.5)), m.y = int(std::floor(double(sumY) / double(n) + 0.5));
        m.radius /= weight;
        row.fills.push_back(m);
    }
    std::stable_sort(row.fills.begin(), row.fills.end(),
                     [](const MergedFill& a, const MergedFill& b) { return std::make_pair(a.y, a.x) < std::make_pair(b.y, b.x); });
    return row;
}

/// slab.fills ← the grid's filled pixels merged per cell of `cell` input pixels (> 1), row by row in increasing
/// x: the cells merged row by row of cells, then counted per input row, then copied into storage allocated once.
/// Returns the number of fills.
long long collectMergedFills(const FragmentField& field, const SlabGrid& grid, int cell, SlabFragments& slab,
                             int nthreads)
{
    const int C = grid.channels, rows = field.window.height();
    const int cy0 = floorDiv(grid.window.ybegin, cell), cy1 = floorDiv(grid.window.yend - 1, cell) + 1;
    std::vector<MergedRow> merged(size_t(std::max(0, cy1 - cy0)));
    OIIO::parallel_for(int64_t(cy0), int64_t(cy1), [&](int64_t cy) {
        merged[size_t(cy - cy0)] = mergeCellRow(field, grid, cell, int(cy));
    }, parallelItems(nthreads));
    FragmentRows& fills = slab.fills;
    fills.rowStart.assign(size_t(rows) + 1, 0);
    for (const MergedRow& row : merged)
        for (const MergedFill& m : row.fills)
            ++fills.rowStart[size_t(m.y - field.window.ybegin) + 1];
    for (int row = 0; row < rows; ++row)
        fills.rowStart[size_t(row) + 1] += fills.rowStart[size_t(row)];
    const size_t total = fills.rowStart.back();
    fills.x.resize(total), fills.radius_px.resize(total), fills.values.resize(total * size_t(C));
    std::vector<size_t> firstOut(merged.size() + 1, 0);  // cell rows hold consecutive input rows
    for (size_t r = 0; r < merged.size(); ++r)
        firstOut[r + 1] = firstOut[r] + merged[r].fills.size();
    OIIO::parallel_for(size_t(0), merged.size(), [&](size_t r) {
        size_t out = firstOut[r];
        for (const MergedFill& m : merged[r].fills) {
            fills.x[out] = m.x, fills.radius_px[out] = m.radius;
            std::copy_n(&merged[r].values[m.values], C, &fills.values[out * size_t(C)]);
            ++out;
        }
    }, parallelItems(nthreads));
    return (long long)total;
}

/// slab.fills ← the grid's filled pixels, row by row in increasing x: the rows' sizes counted first, so that
/// each row is then written by its own task into storage allocated once. Returns the number of fills.
long long collectFills(const FragmentField& field, const SlabGrid& grid, SlabFragments& slab, int nthreads)
{
    const int C = grid.channels, rows = field.window.height();
    const auto gridRow = [&](int row) {
        const int y = field.window.ybegin + row;
        return y >= grid.window.ybegin && y < grid.window.yend ? y : INT_MIN;
    };
    FragmentRows& fills = slab.fills;
    fills.rowStart.assign(size_t(rows) + 1, 0);
    OIIO::parallel_for(int64_t(0), int64_t(rows), [&](int64_t row) {
        uint32_t n = 0;
        if (const int y = gridRow(int(row)); y != INT_MIN)
            for (int x = grid.window.xbegin; x < grid.window.xend; ++x)
                n += isFill(grid, grid.index(x, y));
        fills.rowStart[size_t(row) + 1] = n;
    }, parallelItems(nthreads));
    for (int row = 0; row < rows; ++row)
        fills.rowStart[size_t(row) + 1] += fills.rowStart[size_t(row)];
    const size_t total = fills.rowStart.back();
    fills.x.resize(total), fills.radius_px.resize(total), fills.values.resize(total * size_t(C));
    OIIO::parallel_for(int64_t(0), int64_t(rows), [&](int64_t row) {
        const int y = gridRow(int(row));
        if (y == INT_MIN)
            return;
        uint32_t out = fills.rowStart[size_t(row)];
        for (int x = grid.window.xbegin; x < grid.window.xend; ++x)
            if (const size_t p = grid.index(x, y); isFill(grid, p)) {
                fills.x[out] = x, fills.radius_px[out] = grid.radius[p];
                std::copy_n(&grid.values[p * size_t(C)], C, &fills.values[size_t(out) * size_t(C)]);
                ++out;
            }
    }, parallelItems(nthreads));
    return (long long)total;
}

/// How far a slab's in-fill means reach, input pixels: its own CoC radius, 1 to kWidestMean_px output pixels.
int meanReach(const FragmentField& field, const SlabFragments& slab)
{
    const int s = field.supersample;
    return std::clamp(int(std::lround(slab.maxAbsRadius_px * s)), 1, kWidestMean_px * s);
}

/// The side of the cells a slab's fills are merged in, input pixels: the coarsest of 1 to coarsestCell_px output
/// pixels on which its samples' radii keep kCellsPerRadius cells (1: not merged).
int mergeCell(const FragmentField& field, const SlabFragments& slab, int coarsestCell_px)
{
    int cell = 1;
    while (2 * cell <= coarsestCell_px && slab.minAbsRadius_px >= kCellsPerRadius * 2 * cell)
        cell *= 2;
    return cell == 1 ? 1 : cell * field.supersample;
}

/// In-fills one slab over `window` (its fragments' pixels grown by its steps and reach), its fills merged per
/// cell of `cell` input pixels; returns the number of fills. The last slab's grid done asking them, the field's
/// per-pixel records are released (and, when asked, handed back): the background slab is the last, and its grid
/// and its fills are the in-fill's peak.
long long inFillSlab(FragmentField& field, SlabFragments& slab, int steps, const OIIO::ROI& window, int cell,
                     bool last, bool releaseFreedMemory, SlabGrid& grid, int nthreads)
{
    const int reach = meanReach(field, slab);
    prepareGrid(field, slab.slab, slab.own, window, grid, nthreads);
    if (last) {
        field.releaseRecords();
        if (releaseFreedMemory)
            releaseFreedHeap();
    }
    std::vector<size_t> ring = firstRing(grid, nthreads);
    for (Step step = 1; step <= steps && !ring.empty(); ++step) {
        fillRing(grid, ring, step, reach, nthreads);
        ring = nextRing(grid, ring, Step(step + 1), nthreads);
    }
    for (size_t p : ring)  // queued for a ring past the last step: unknown after all
        grid.knownAt[p] = kUnknown;
    std::vector<size_t>().swap(ring);
    return cell == 1 ? collectFills(field, grid, slab, nthreads) : collectMergedFills(field, grid, cell, slab, nthreads);
}

}  // namespace

void inFill(FragmentField& field, int coarsestCell_px, int nthreads, bool releaseFreedMemory)
{
    // Steps per slab: what can show through the spread of the slabs in front, plus the slab's own spread.
    std::vector<int> steps(field.slabs.size());
    double widestInFront = 0.0;
    for (size_t i = 0; i < field.slabs.size(); ++i) {
        steps[i] = std::min(int(std::ceil((widestInFront + field.slabs[i].maxAbsRadius_px) * field.supersample)) + 1,
                            kLastStep);
        widestInFront = std::max(widestInFront, field.slabs[i].maxAbsRadius_px);
    }
    // Slab after slab, the threads sharing each one's rows and rings: one slab (a background) often holds most
    // of the frame, so sharing the slabs themselves would leave the other threads idle.
    std::vector<OIIO::ROI> windows(field.slabs.size());
    size_t largest = 0, last = 0;
    for (size_t i = 0; i < field.slabs.size(); ++i)
        if (field.slabs[i].size() > 0) {
            windows[i] = slabWindow(field, field.slabs[i].own, steps[i] + meanReach(field, field.slabs[i]));
            largest = std::max(largest, size_t(windows[i].npixels()));
            last = i;
        }
    SlabGrid grid;
    sizeGrid(grid, largest, field.channels.count());
    field.fills = 0;
    for (size_t i = 0; i < field.slabs.size(); ++i)
        if (field.slabs[i].size() > 0)
            field.fills += inFillSlab(field, field.slabs[i], steps[i], windows[i],
                                       mergeCell(field, field.slabs[i], coarsestCell_px), i == last, releaseFreedMemory,
                                       grid, nthreads);
}

}  // namespace focus::detail
