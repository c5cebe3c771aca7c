// The ladder of CoC radii of a PSF bank, refined until neighbouring tables differ by a bounded amount
// (Potmesil & Chakravarty §3.2: "the spacing of these tables affects the program's memory requirements").
#pragma once
#include <vector>

#include "focus/coc_radius_set.h"
#include "focus/psf.h"

namespace focus::detail {

struct LadderSpec {
    const Psf* psf = nullptr;
    double minCocRadius_px = 0.0;
    double maxCocRadius_px = 0.0;
    double maxNeighbourDifference = 0.02;  ///< ε: the L1 bound between neighbouring tables
    int subpixelPhases = 1;                ///< P per axis
    int computedPhases = 1;                ///< phases per axis actually integrated: P, or ⌈P/2⌉ when mirrored
    int nthreads = 0;
    /// When set, only the intervals that hold one of these radii are integrated and refined: each of them
    /// gets the same two rungs around it as from the whole ladder, since an interval's bisection depends on its
    /// own two tables alone.
    const CocRadiusSet* served = nullptr;
};

/// One rung: the eq. 23 tables, normalised (eq. 24), of the computed phases at one CoC radius.
struct LadderRung {
    double cocRadius_px = 0.0;
    std::vector<PsfTable> tables;     ///< computedPhases² tables, index phaseY · computedPhases + phaseX
    double differenceToNext = -1.0;   ///< largest L1 to the next rung over the phases; < 0 until measured
    /// Whether the next rung is this one's neighbour on the ladder; false across the intervals that no served
    /// radius needs, whose inner rungs were never integrated (and whose difference is never measured).
    bool linked = true;
};

/// Sub-pixel offset of phase k of P: (k + 0.5)/P − 0.5 px.
double phaseOffset_px(int phase, int phases);

/// Rungs covering [minCocRadius_px, maxCocRadius_px], ascending, each linked pair within ε in L1 unless their
/// spacing reached the floor (1/1024 px) first; with spec.served, only the rungs around the served radii.
std::vector<LadderRung> buildLadder(const LadderSpec& spec);

}  // namespace focus::detail
