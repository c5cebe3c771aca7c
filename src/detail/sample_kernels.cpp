#include "detail/sample_kernels.h"

#include <OpenImageIO/parallel.h>

#include <algorithm>
#include <cmath>
#include <limits>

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
                       [&](int64_t y) { row(int(y)); }, OIIO::paropt(nthreads));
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

void assignKernels(SampleField& field, const DepthToCoc& coc, const std::vector<ChannelGroup>& groups,
                   int nthreads)
{
    const size_t samples = field.values.size() / size_t(field.channels);
    field.kernels.assign(samples * groups.size(), SampleKernel{});
    field.inFront.assign(samples, 0);
    std::vector<int> rowReach(size_t(field.window.height()), 0);
    const int s = field.supersample;
    forEachRow(field, nthreads, [&](int y) {
        const int phaseY = y - floorDiv(y, s) * s;
        int& reach = rowReach[size_t(y - field.window.ybegin)];
        for (int x = field.window.xbegin; x < field.window.xend; ++x) {
            const size_t sample = field.sampleIndex(x, y);
            const double r = coc.cocRadius_px(field, sample);
            if (std::isnan(r))
                continue;
            const int phaseX = x - floorDiv(x, s) * s;
            field.inFront[sample] = r < 0.0;
            for (size_t g = 0; g < groups.size(); ++g) {
                const bool rotated = r < 0.0 && !groups[g].bank->psf().hasPointSymmetry();
                const auto entries = groups[g].bank->lookup(std::abs(r), rotated ? s - 1 - phaseX : phaseX,
                                                            rotated ? s - 1 - phaseY : phaseY);
                SampleKernel& k = field.kernels[sample * groups.size() + g];
                for (int e = 0; e < 2; ++e) {
                    k.table[e] = entries[e].table;
                    k.weight[e] = entries[e].weight;
                    if (k.table[e])
                        reach = std::max(reach, k.table[e]->radius);
                }
            }
        }
    });
    field.maxTableRadius = *std::max_element(rowReach.begin(), rowReach.end());
}

}  // namespace focus::detail
