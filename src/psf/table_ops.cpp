#include "psf/table_ops.h"

#include <cmath>

namespace focus::detail {

void normaliseTable(PsfTable& table)
{
    double sum = 0.0;
    for (float w : table.weights)
        sum += w;
    if (!(sum > 0.0) || !std::isfinite(sum)) {
        table.resize(0);
        table.weights[0] = 1.0f;
        return;
    }
    const double scale = 1.0 / sum;
    for (float& w : table.weights)
        w = float(w * scale);
}

namespace {

/// True when every weight at Chebyshev distance `ring` from the centre is zero.
bool ringIsZero(const PsfTable& table, int ring)
{
    for (int i = -ring; i <= ring; ++i)
        if (table.at(i, -ring) != 0.0f || table.at(i, ring) != 0.0f || table.at(-ring, i) != 0.0f
            || table.at(ring, i) != 0.0f)
            return false;
    return true;
}

}  // namespace

void trimZeroRings(PsfTable& table)
{
    int radius = table.radius;
    while (radius > 0 && ringIsZero(table, radius))
        --radius;
    if (radius == table.radius)
        return;
    PsfTable inner;
    inner.resize(radius);
    for (int dy = -radius; dy <= radius; ++dy)
        for (int dx = -radius; dx <= radius; ++dx)
            inner.weights[size_t(dy + radius) * inner.width() + size_t(dx + radius)] = table.at(dx, dy);
    table = std::move(inner);
}

PsfTable mirroredTable(const PsfTable& table, bool mirrorX, bool mirrorY)
{
    PsfTable out;
    out.resize(table.radius);
    const int r = table.radius;
    for (int dy = -r; dy <= r; ++dy)
        for (int dx = -r; dx <= r; ++dx)
            out.weights[size_t(dy + r) * out.width() + size_t(dx + r)] = table.at(mirrorX ? -dx : dx,
                                                                                   mirrorY ? -dy : dy);
    return out;
}

}  // namespace focus::detail
