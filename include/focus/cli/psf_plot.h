// Plots of the defocused diffraction pattern I(u, v)/I0 against v, one curve per u, as in Potmesil &
// Chakravarty's Fig. 7.
#pragma once
#include <cstdint>
#include <vector>

#include <OpenImageIO/imagebuf.h>

namespace focus {

/// Where a plot of width × height pixels puts its axes: v ∈ [0, vmax] across [left, right], I/I0 ∈ [0, 1] up
/// [bottom, top] (pixel rows, so top < bottom).
struct LommelPlotLayout {
    int left = 0, right = 0, top = 0, bottom = 0;
    double vmax = 0.0;

    /// The pixel column of v and the pixel row of an intensity I/I0, rounded to the nearest pixel.
    int column(double v) const;
    int row(double intensity) const;
};

LommelPlotLayout lommelPlotLayout(int width, int height, double vmax);

/// The colour of the curve for the index-th u, in linear light: saturated, so a curve pixel is never grey
/// like the background, grid and axes.
std::vector<float> lommelPlotColour(size_t index);

/// dst ← a width × height RGB float plot (linear light) on white: axes with ticks every π in v and every 0.2
/// in I/I0, one polyline I(u, v)/I0 per u (eq. 14) in lommelPlotColour(index), and labels and a legend (as many
/// lines as the plot is tall) where OIIO finds a font. False with an error on dst for a plot too small to draw
/// or over 16384 pixels a side, pixels past `maxMemory_bytes` (0 = defaultMaxMemory_bytes()), vmax outside
/// (0, 1000], or no u, more than 32 or one not finite.
bool plotLommelProfiles(OIIO::ImageBuf& dst, const std::vector<double>& u, double vmax, int width, int height,
                        uint64_t maxMemory_bytes = 0);

}  // namespace focus
