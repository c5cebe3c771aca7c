#include "detail/psf_ladder.h"

#include <OpenImageIO/parallel.h>

#include <algorithm>
#include <functional>

#include "detail/parallel.h"
#include "detail/psf_table_ops.h"
#include "focus/psf_bank.h"

namespace focus::detail {

namespace {

/// Smallest step of the seed ladder: keeps it finite where the geometric ratio would crowd R = 0.
constexpr double kSeedStep_px = 1.0 / 64.0;
/// Bisection stops at this spacing, so a kernel whose tables jump (a discontinuous PSF) still terminates.
constexpr double kSpacingFloor_px = 1.0 / 1024.0;

/// Normalised discs of radius R and R + Δ differ by ≈ 4Δ/R in L1, so the ratio 1 + ε/4 meets the bound for the
/// geometric kinds wherever the pixel integration does not smooth them further; bisection handles the rest.
std::vector<double> seedRadii(const LadderSpec& spec)
{
    std::vector<double> radii{spec.minCocRadius_px};
    const double ratio = 1.0 + spec.maxNeighbourDifference / 4.0;
    while (radii.back() < spec.maxCocRadius_px) {
        const double r = radii.back();
        radii.push_back(std::min(spec.maxCocRadius_px, std::max(r * ratio, r + kSeedStep_px)));
    }
    return radii;
}

std::vector<PsfTable> rungTables(const LadderSpec& spec, double cocRadius_px)
{
    const int n = spec.computedPhases;
    std::vector<PsfTable> tables(size_t(n) * n);
    for (int py = 0; py < n; ++py)
        for (int px = 0; px < n; ++px) {
            PsfTable& t = tables[size_t(py) * n + px];
            spec.psf->integrateOverPixels(cocRadius_px, phaseOffset_px(px, spec.subpixelPhases),
                                          phaseOffset_px(py, spec.subpixelPhases), t);  // eq. 23
            normaliseTable(t);                                                       // eq. 24
            trimZeroRings(t);
        }
    return tables;
}

double rungDifference(const LadderRung& a, const LadderRung& b)
{
    double worst = 0.0;
    for (size_t i = 0; i < a.tables.size(); ++i)
        worst = std::max(worst, tableL1Difference(a.tables[i], b.tables[i]));
    return worst;
}

void forEachIndex(size_t count, int nthreads, const std::function<void(int64_t)>& task)
{
    // One index per task: the cost of a rung grows with its radius squared, so small chunks balance better.
    OIIO::parallel_for_chunked(0, int64_t(count), 1,
                               [&](int64_t begin, int64_t end) {
                                   for (int64_t i = begin; i < end; ++i)
                                       task(i);
                               },
                               parallelItems(nthreads));
}

/// Integrates the rungs that have no tables yet, then measures the differences not yet known.
void completeRungs(const LadderSpec& spec, std::vector<LadderRung>& rungs)
{
    forEachIndex(rungs.size(), spec.nthreads, [&](int64_t i) {
        if (rungs[i].tables.empty())
            rungs[i].tables = rungTables(spec, rungs[i].cocRadius_px);
    });
    forEachIndex(rungs.size() - 1, spec.nthreads, [&](int64_t i) {
        if (rungs[i].differenceToNext < 0.0)
            rungs[i].differenceToNext = rungDifference(rungs[i], rungs[i + 1]);
    });
}

/// Bisects every interval whose tables differ by more than ε and are still wider than the floor.
/// False when no interval needed it.
bool bisectWideIntervals(const LadderSpec& spec, std::vector<LadderRung>& rungs)
{
    std::vector<LadderRung> refined;
    refined.reserve(rungs.size() * 2);
    bool bisected = false;
    for (size_t i = 0; i < rungs.size(); ++i) {
        const bool split = i + 1 < rungs.size() && rungs[i].differenceToNext > spec.maxNeighbourDifference
                           && rungs[i + 1].cocRadius_px - rungs[i].cocRadius_px >= 2.0 * kSpacingFloor_px;
        refined.push_back(std::move(rungs[i]));
        if (split) {
            LadderRung mid;
            mid.cocRadius_px = 0.5 * (refined.back().cocRadius_px + rungs[i + 1].cocRadius_px);
            refined.back().differenceToNext = -1.0;
            refined.push_back(std::move(mid));
            bisected = true;
        }
    }
    rungs = std::move(refined);
    return bisected;
}

}  // namespace

double phaseOffset_px(int phase, int phases) { return (phase + 0.5) / phases - 0.5; }

std::vector<LadderRung> buildLadder(const LadderSpec& spec)
{
    std::vector<LadderRung> rungs;
    for (double r : seedRadii(spec)) {
        rungs.emplace_back();
        rungs.back().cocRadius_px = r;
    }
    completeRungs(spec, rungs);
    while (bisectWideIntervals(spec, rungs))
        completeRungs(spec, rungs);
    return rungs;
}

}  // namespace focus::detail
