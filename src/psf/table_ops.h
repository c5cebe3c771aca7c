// Small operations on PSF tables shared by the bank's ladder and its phase mirroring.
#pragma once
#include "focus/psf.h"

namespace focus::detail {

/// Eq. 24: scales `table` so its weights sum to 1. A table with no energy (a sparse kernel image sampled below
/// a pixel) becomes the unit impulse, the limit of every PSF as its circle of confusion shrinks to a point.
void normaliseTable(PsfTable& table);

/// Drops outer rings of exact zeros, keeping the table centred: the scatter's cost is the table's area.
void trimZeroRings(PsfTable& table);

/// table(dx, dy) read as table(±dx, ±dy): for a quadrant-symmetric kernel the table of a sample at offset
/// (−ox, oy) is the table at (ox, oy) mirrored in x, and likewise in y.
PsfTable mirroredTable(const PsfTable& table, bool mirrorX, bool mirrorY);

}  // namespace focus::detail
