#include "psf/ladder.h"

#include <OpenImageIO/parallel.h>

#include <algorithm>
#include <functional>
#include <limits>

#include "util/parallel.h"
#include "psf/table_ops.h"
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

/// Whether the interval [lo, hi] between two rungs is needed: without a served set every one is; the first
/// interval also serves the radii below it and the last those above (lookups there take the end rungs).
bool intervalServed(const LadderSpec& spec, double lo, double hi, bool first, bool last)
{
    return spec.served == nullptr
           || spec.served->meets(first ? 0.0 : lo, last ? std::numeric_limits<double>::infinity() : hi);
}

/// The seed radii's rungs that bound a needed interval, each linked to the next when their interval is needed.
std::vector<LadderRung> seedRungs(const LadderSpec& spec)
{
    const std::vector<double> radii = seedRadii(spec);
    const size_t n = radii.size();
    std::vector<bool> needed(n, false);  // needed[i]: the interval from radii[i] to radii[i + 1]
    for (size_t i = 0; i + 1 < n; ++i)
        needed[i] = intervalServed(spec, radii[i], radii[i + 1], i == 0, i + 2 == n);
    std::vector<LadderRung> rungs;
    for (size_t i = 0; i < n; ++i)
        if (needed[i] || (i > 0 && needed[i - 1]) || n == 1) {
            rungs.emplace_back();
            rungs.back().cocRadius_px = radii[i];
            rungs.back().linked = needed[i];
        }
    if (rungs.empty()) {  // an empty served set: one rung, so that lookups still find a table
        rungs.emplace_back();
        rungs.back().cocRadius_px = radii[0];
        rungs.back().linked = false;
    }
    return rungs;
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
        if (rungs[i].linked && rungs[i].differenceToNext < 0.0)
            rungs[i].differenceToNext = rungDifference(rungs[i], rungs[i + 1]);
    });
}

/// Bisects every linked interval whose tables differ by more than ε and are still wider than the floor; of the
/// two halves, those a served radius needs stay linked. False when no interval needed it.
bool bisectWideIntervals(const LadderSpec& spec, std::vector<LadderRung>& rungs)
{
    std::vector<LadderRung> refined;
    refined.reserve(rungs.size() * 2);
    bool bisected = false;
    for (size_t i = 0; i < rungs.size(); ++i) {
        const bool split = i + 1 < rungs.size() && rungs[i].linked
                           && rungs[i].differenceToNext > spec.maxNeighbourDifference
                           && rungs[i + 1].cocRadius_px - rungs[i].cocRadius_px >= 2.0 * kSpacingFloor_px;
        refined.push_back(std::move(rungs[i]));
        if (split) {
            const double lo = refined.back().cocRadius_px, hi = rungs[i + 1].cocRadius_px;
            const bool first = i == 0, last = i + 2 == rungs.size();
            LadderRung mid;
            mid.cocRadius_px = 0.5 * (lo + hi);
            mid.linked = intervalServed(spec, mid.cocRadius_px, hi, false, last);
            refined.back().linked = intervalServed(spec, lo, mid.cocRadius_px, first, false);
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
    std::vector<LadderRung> rungs = seedRungs(spec);
    completeRungs(spec, rungs);
    while (bisectWideIntervals(spec, rungs))
        completeRungs(spec, rungs);
    return rungs;
}

}  // namespace focus::detail
