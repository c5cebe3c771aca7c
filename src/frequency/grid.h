// The estimator's per-ray work (Soler et al. 2009 §3.1–3.4) on a sparse grid of the input's pixels: what the
// maps splat and the windowed prediction pools.
#pragma once
#include <optional>
#include <string>
#include <vector>

#include <OpenImageIO/imagebuf.h>

#include "frequency/input.h"
#include "frequency/spread.h"
#include "focus/frequency.h"

namespace focus::detail {

/// What the light-field spectrum of one grid pixel's primary ray predicts.
struct GridPrediction {
    int x = 0, y = 0;         ///< the pixel, from the data window's corner
    double bandwidth = 0.0;   ///< ξ, cycles per pixel
    double variance = 0.0;    ///< σ²
    double spreadMean = 0.0;  ///< the LensSpread's mean over the window of the pixel's surface spectrum
    std::vector<double> rings;  ///< with ringWindow_px: the image's power after the aperture, per ring of it
    /// Where occluders reach it: σ² at each pixel of the (2·grid_px − 1)² the grid pixel speaks for, row by row.
    std::vector<float> cellVariance;

    /// σ² at pixel (px, py), at most grid_px − 1 from (x, y) along each axis.
    double varianceAt(int px, int py, int grid_px) const
    {
        const int side = 2 * grid_px - 1;
        return cellVariance.empty()
                   ? variance
                   : double(cellVariance[size_t(py - y + grid_px - 1) * size_t(side) + size_t(px - x + grid_px - 1)]);
    }
};

struct FrequencyGrid {
    VisibleSurfaces surfaces;
    std::optional<LensSpread> spread;  ///< for the maps (no rings): over `local` and the windows of its grid
    std::vector<GridPrediction> points;
    long long silhouettes = 0, occluders = 0;
};

/// grid ← the predictions of every grid pixel (spacing options.grid_px, from grid_px/2) within `reach_px` of
/// `local` (data-window coordinates). With ringWindow_px > 0 each keeps its image-plane power in the rings of
/// a ringWindow_px window (ring r: r/ringWindow_px cycles per pixel, the last ring holding all beyond); without,
/// grid.spread is computed and each keeps its window's mean spread.
/// False with a one-line *error when the lens, the options or the input are unusable.
bool analyseGrid(const OIIO::ImageBuf& src, const Lens& lens, const FrequencyOptions& options, const OIIO::ROI& local,
                 int reach_px, int ringWindow_px, FrequencyGrid& grid, std::string* error, int nthreads);

/// ξ_max = √N_s / 2: the image bandwidth N_s samples per square pixel can resolve (§3.2).
double maxBandwidth(const FrequencyOptions& options);

}  // namespace focus::detail
