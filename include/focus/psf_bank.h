// Tables of pixel-integrated, normalised PSFs at a ladder of CoC sizes (Potmesil & Chakravarty §3.2, Fig. 10).
#pragma once
#include <array>
#include <cstddef>
#include <memory>
#include <vector>

#include "focus/coc_radius_set.h"
#include "focus/psf.h"

namespace focus {

enum class TableInterpolation { Nearest, Linear };

struct PsfBankOptions {
    /// ε, the bound on the L1 distance Σ|a − b| between the normalised tables of neighbouring levels, for every
    /// sub-pixel phase. The ladder starts geometric (ratio 1 + ε/4: discs of radius R and R + Δ differ by
    /// ≈ 4Δ/R) and bisects every interval whose measured distance exceeds ε, until it holds or the spacing
    /// reaches 1/1024 px; measuredNeighbourDifference() reports what was left. Values below 1e-3 count as 1e-3.
    double maxNeighbourDifference = 0.02;
    TableInterpolation interpolation = TableInterpolation::Nearest;  ///< Nearest is the paper's choice
    /// Sub-pixel sample positions per axis: phase k sits at offset (k + 0.5)/phases − 0.5 px.
    int subpixelPhases = 1;
    /// Threads integrating the tables (OIIO paropt: 0 = all). The tables do not depend on it.
    int nthreads = 0;
};

/// L1 distance Σ|a − b| between two tables, aligned at their centres.
double tableL1Difference(const PsfTable& a, const PsfTable& b);

class PsfBank {
public:
    /// A table and its weight in a lookup; linear interpolation gives two, nearest one (the second is
    /// {nullptr, 0}).
    struct Entry {
        const PsfTable* table = nullptr;
        float weight = 0.0f;
    };

    /// Where a CoC radius falls on the ladder: the table table(level, …) with weight 1 − upperWeight and, when
    /// upperWeight > 0 (linear interpolation only), table(level + 1, …) with weight upperWeight.
    struct Location {
        int level = 0;
        float upperWeight = 0.0f;
    };

    /// Builds normalised tables (eqs. 23–24) for CoC radii covering [minCocRadius_px, maxCocRadius_px], at
    /// every phase; a quadrant-symmetric kernel integrates phase k and mirrors it for phase P − 1 − k.
    /// Exact zero rings around a table are trimmed, so a table's radius is that of its support.
    /// With `served`, only the ladder's intervals that hold one of its radii are integrated: every served radius
    /// gets the levels, tables and weights it gets from the whole ladder (a frame of a few depths needs a few
    /// dozen of its hundreds of levels), while a radius elsewhere gets the nearest level integrated, which may
    /// lie farther than ε from it. levelCount() counts the levels integrated.
    static PsfBank build(std::shared_ptr<const Psf> psf, double minCocRadius_px, double maxCocRadius_px,
                         const PsfBankOptions& options, const CocRadiusSet* served = nullptr);

    /// The table(s) for a sample of CoC radius cocRadius_px (≥ 0) at sub-pixel phase (phaseX, phaseY): the
    /// nearest level, or the two around it weighted (1 − t, t). Radii outside the ladder get its end level.
    std::array<Entry, 2> lookup(double cocRadius_px, int phaseX = 0, int phaseY = 0) const;
    /// The same choice of levels and weights as lookup(), without the phase.
    Location locate(double cocRadius_px) const;

    int levelCount() const;
    double levelRadius_px(int level) const;
    const PsfTable& table(int level, int phaseX = 0, int phaseY = 0) const;
    int subpixelPhases() const;
    TableInterpolation interpolation() const;
    const Psf& psf() const;

    /// Largest L1 distance between neighbouring levels, measured while building (with `served`, between the
    /// neighbours of the served radii).
    double measuredNeighbourDifference() const;
    double buildSeconds() const;
    size_t memoryBytes() const;

private:
    struct Impl;
    std::shared_ptr<const Impl> impl_;
};

}  // namespace focus
