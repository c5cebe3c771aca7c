#include "focus/psf_bank.h"

#include <OpenImageIO/timer.h>

#include <algorithm>
#include <cmath>
#include <iterator>
#include <utility>

#include "psf/ladder.h"
#include "psf/table_ops.h"

namespace focus {

struct PsfBank::Impl {
    std::shared_ptr<const Psf> psf;
    TableInterpolation interpolation = TableInterpolation::Nearest;
    int phases = 1;
    std::vector<double> levelRadii_px;  ///< ascending
    std::vector<PsfTable> tables;       ///< index (level · phases + phaseY) · phases + phaseX
    double measuredNeighbourDifference = 0.0;
    double buildSeconds = 0.0;

    const PsfTable& table(size_t level, int phaseX, int phaseY) const
    {
        return tables[(level * phases + size_t(phaseY)) * phases + size_t(phaseX)];
    }
};

double tableL1Difference(const PsfTable& a, const PsfTable& b)
{
    const int r = std::max(a.radius, b.radius);
    auto weight = [](const PsfTable& t, int dx, int dy) {
        return std::abs(dx) <= t.radius && std::abs(dy) <= t.radius ? double(t.at(dx, dy)) : 0.0;
    };
    double sum = 0.0;
    for (int dy = -r; dy <= r; ++dy)
        for (int dx = -r; dx <= r; ++dx)
            sum += std::abs(weight(a, dx, dy) - weight(b, dx, dy));
    return sum;
}

namespace {

/// L1 distances between normalised tables lie in [0, 2]; below this the geometric ladder would be enormous.
constexpr double kSmallestNeighbourDifference = 1e-3;

detail::LadderSpec ladderSpec(const Psf& psf, double minCocRadius_px, double maxCocRadius_px,
                              const PsfBankOptions& options, const CocRadiusSet* served)
{
    detail::LadderSpec spec;
    spec.psf = &psf;
    spec.minCocRadius_px = std::max(0.0, std::min(minCocRadius_px, maxCocRadius_px));
    spec.maxCocRadius_px = std::max(spec.minCocRadius_px, maxCocRadius_px);
    spec.maxNeighbourDifference = std::max(kSmallestNeighbourDifference, options.maxNeighbourDifference);
    spec.subpixelPhases = std::max(1, options.subpixelPhases);
    // Phase P − 1 − k sits at the mirrored offset of phase k, so a quadrant-symmetric kernel integrates
    // only the first ⌈P/2⌉ phases per axis (the paper's "values in only one quadrant").
    spec.computedPhases = psf.hasQuadrantSymmetry() ? (spec.subpixelPhases + 1) / 2 : spec.subpixelPhases;
    spec.nthreads = options.nthreads;
    spec.served = served;
    return spec;
}

/// Every phase's table of one rung, the uncomputed ones mirrored from their partners; the computed ones are
/// moved out of the rung (a bank at 128 px holds tens of MB: no second copy while it is built).
void appendAllPhases(detail::LadderRung& rung, const detail::LadderSpec& spec, std::vector<PsfTable>& tables)
{
    const int P = spec.subpixelPhases;
    const int computed = spec.computedPhases;
    std::vector<PsfTable> phases(size_t(P) * size_t(P));
    for (int pass = 0; pass < 2; ++pass)  // the mirrors first, while their sources are still in the rung
        for (int py = 0; py < P; ++py)
            for (int px = 0; px < P; ++px) {
                const bool mirrorX = px >= computed, mirrorY = py >= computed;
                const int cx = mirrorX ? P - 1 - px : px, cy = mirrorY ? P - 1 - py : py;
                PsfTable& source = rung.tables[size_t(cy) * computed + size_t(cx)];
                PsfTable& to = phases[size_t(py) * size_t(P) + size_t(px)];
                if (pass == 0 && (mirrorX || mirrorY))
                    to = detail::mirroredTable(source, mirrorX, mirrorY);
                else if (pass == 1 && !mirrorX && !mirrorY)
                    to = std::move(source);
            }
    std::move(phases.begin(), phases.end(), std::back_inserter(tables));
}

}  // namespace

PsfBank PsfBank::build(std::shared_ptr<const Psf> psf, double minCocRadius_px, double maxCocRadius_px,
                       const PsfBankOptions& options, const CocRadiusSet* served)
{
    OIIO::Timer timer;
    auto impl = std::make_shared<Impl>();
    const detail::LadderSpec spec = ladderSpec(*psf, minCocRadius_px, maxCocRadius_px, options, served);
    std::vector<detail::LadderRung> rungs = detail::buildLadder(spec);
    impl->interpolation = options.interpolation;
    impl->phases = spec.subpixelPhases;
    impl->tables.reserve(rungs.size() * size_t(spec.subpixelPhases) * size_t(spec.subpixelPhases));
    for (detail::LadderRung& rung : rungs) {
        impl->levelRadii_px.push_back(rung.cocRadius_px);
        appendAllPhases(rung, spec, impl->tables);
        impl->measuredNeighbourDifference = std::max(impl->measuredNeighbourDifference, rung.differenceToNext);
    }
    impl->psf = std::move(psf);
    impl->buildSeconds = timer();
    PsfBank bank;
    bank.impl_ = std::move(impl);
    return bank;
}

PsfBank::Location PsfBank::locate(double cocRadius_px) const
{
    const std::vector<double>& radii = impl_->levelRadii_px;
    // radii[above − 1] ≤ cocRadius_px < radii[above]; outside the ladder the end level serves.
    const size_t above = size_t(std::upper_bound(radii.begin(), radii.end(), cocRadius_px) - radii.begin());
    if (above == 0)
        return {0, 0.0f};
    if (above == radii.size())
        return {int(radii.size()) - 1, 0.0f};
    const double t = (cocRadius_px - radii[above - 1]) / (radii[above] - radii[above - 1]);
    if (impl_->interpolation == TableInterpolation::Nearest)
        return {int(t <= 0.5 ? above - 1 : above), 0.0f};
    // Eq. 22 with h blended between the two nearest tables, weights (1 − t, t).
    return {int(above) - 1, float(t)};
}

std::array<PsfBank::Entry, 2> PsfBank::lookup(double cocRadius_px, int phaseX, int phaseY) const
{
    const Location at = locate(cocRadius_px);
    std::array<Entry, 2> entries{{{&table(at.level, phaseX, phaseY), 1.0f - at.upperWeight}, {}}};
    if (at.upperWeight > 0.0f)
        entries[1] = {&table(at.level + 1, phaseX, phaseY), at.upperWeight};
    return entries;
}

int PsfBank::levelCount() const { return int(impl_->levelRadii_px.size()); }

double PsfBank::levelRadius_px(int level) const { return impl_->levelRadii_px[size_t(level)]; }

const PsfTable& PsfBank::table(int level, int phaseX, int phaseY) const
{
    return impl_->table(size_t(level), phaseX, phaseY);
}

int PsfBank::subpixelPhases() const { return impl_->phases; }

TableInterpolation PsfBank::interpolation() const { return impl_->interpolation; }

const Psf& PsfBank::psf() const { return *impl_->psf; }

double PsfBank::measuredNeighbourDifference() const { return impl_->measuredNeighbourDifference; }

double PsfBank::buildSeconds() const { return impl_->buildSeconds; }

size_t PsfBank::memoryBytes() const
{
    size_t bytes = sizeof(Impl) + impl_->levelRadii_px.size() * sizeof(double);
    for (const PsfTable& t : impl_->tables)
        bytes += sizeof(PsfTable) + t.weights.size() * sizeof(float);
    return bytes;
}

}  // namespace focus
