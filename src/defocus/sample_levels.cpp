#include "defocus/sample_levels.h"

#include <OpenImageIO/parallel.h>

#include <algorithm>
#include <cmath>
#include <limits>

#include "util/parallel.h"
#include "focus/defocus.h"

namespace focus::detail {

double DepthToCoc::cocRadius_px(const SampleField& field, size_t sample) const
{
    const float depth = field.values[sample * size_t(field.channels) + size_t(depthChannel)];
    return sampleCocRadius_px(*lens, depth, inputWidth_px, field.supersample);
}

namespace {

void forEachRow(const SampleField& field, int nthreads, const std::function<void(int)>& row)
{
    OIIO::parallel_for(int64_t(field.window.ybegin), int64_t(field.window.yend),
                       [&](int64_t y) { row(int(y)); }, parallelItems(nthreads));
}

}  // namespace

CocRange measureCocRange(const SampleField& field, const DepthToCoc& coc, int nthreads)
{
    // Per-row partial results, reduced in row order afterwards.
    struct RowRange {
        double lo = std::numeric_limits<double>::infinity(), hi = 0.0;
        long long usable = 0, skipped = 0;
    };
    std::vector<RowRange> rows(size_t(field.window.height()));
    forEachRow(field, nthreads, [&](int y) {
        RowRange& row = rows[size_t(y - field.window.ybegin)];
        for (int x = field.window.xbegin; x < field.window.xend; ++x) {
            const double r = std::abs(coc.cocRadius_px(field, field.sampleIndex(x, y)));
            if (std::isnan(r)) {
                ++row.skipped;
                continue;
            }
            row.lo = std::min(row.lo, r);
            row.hi = std::max(row.hi, r);
            ++row.usable;
        }
    });
    CocRange range;
    double lo = std::numeric_limits<double>::infinity();
    for (const RowRange& row : rows) {
        lo = std::min(lo, row.lo);
        range.maxRadius_px = std::max(range.maxRadius_px, row.hi);
        range.usable += row.usable;
        range.skipped += row.skipped;
    }
    range.minRadius_px = range.usable > 0 ? lo : 0.0;
    return range;
}

CocRadiusSet measureCocRadii(const SampleField& field, const DepthToCoc& coc, double maxRadius_px, int nthreads)
{
    return gatherCocRadii(field.window.ybegin, field.window.yend, maxRadius_px, nthreads,
                          [&](int64_t y0, int64_t y1, CocRadiusSet& radii) {
                              for (int64_t y = y0; y < y1; ++y)
                                  for (int x = field.window.xbegin; x < field.window.xend; ++x)
                                      radii.insert(coc.cocRadius_px(field, field.sampleIndex(x, int(y))));
                          });
}

int largestTableRadius(const PsfBank& bank, int highestLevel)
{
    int radius = 0;
    const int P = bank.subpixelPhases();
    for (int level = 0; level <= highestLevel; ++level)
        for (int py = 0; py < P; ++py)
            for (int px = 0; px < P; ++px)
                radius = std::max(radius, bank.table(level, px, py).radius);
    return radius;
}

void assignLevels(SampleField& field, const DepthToCoc& coc, const std::vector<ChannelGroup>& groups, int nthreads)
{
    const size_t groupCount = groups.size();
    field.levels.assign(field.sampleCount() * groupCount, SampleLevel{});
    field.inFront.assign(field.sampleCount(), 0);
    // Highest level each row uses per group, for the reach of the widest table.
    std::vector<int> rowHighest(size_t(field.window.height()) * groupCount, 0);
    forEachRow(field, nthreads, [&](int y) {
        int* highest = &rowHighest[size_t(y - field.window.ybegin) * groupCount];
        for (int x = field.window.xbegin; x < field.window.xend; ++x) {
            const size_t sample = field.sampleIndex(x, y);
            const double r = coc.cocRadius_px(field, sample);
            if (std::isnan(r))
                continue;
            field.inFront[sample] = r < 0.0;
            for (size_t g = 0; g < groupCount; ++g) {
                const PsfBank::Location at = groups[g].bank->locate(std::abs(r));
                field.levels[sample * groupCount + g] = {at.level, at.upperWeight};
                highest[g] = std::max(highest[g], at.level + (at.upperWeight > 0.0f ? 1 : 0));
            }
        }
    });
    field.maxTableRadius = 0;
    for (size_t g = 0; g < groupCount; ++g) {
        int highest = 0;
        for (size_t row = 0; row < size_t(field.window.height()); ++row)
            highest = std::max(highest, rowHighest[row * groupCount + g]);
        field.maxTableRadius = std::max(field.maxTableRadius, largestTableRadius(*groups[g].bank, highest));
    }
}

}  // namespace focus::detail
