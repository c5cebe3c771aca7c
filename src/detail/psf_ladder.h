// The ladder of CoC radii of a PSF bank, refined until neighbouring tables differ by a bounded amount
// (Potmesil & Chakravarty §3.2: "the spacing of these tables affects the program's memory requirements").
#pragma once
#include <vector>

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
};

/// One rung: the eq. 23 tables, normalised (eq. 24), of the computed phases at one CoC radius.
struct LadderRung {
    double cocRadius_px = 0.0;
    std::vector<PsfTable> tables;     ///< computedPhases² tables, index phaseY · computedPhases + phaseX
    double differenceToNext = -1.0;   ///< largest L1 to the next rung over the phases; < 0 until measured
};

/// Sub-pixel offset of phase k of P: (k + 0.5)/P − 0.5 px.
double phaseOffset_px(int phase, int phases);

/// Rungs covering [minCocRadius_px, maxCocRadius_px], ascending, each neighbour pair within ε in L1 unless
/// their spacing reached the floor (1/1024 px) first.
std::vector<LadderRung> buildLadder(const LadderSpec& spec);

}  // namespace focus::detail
