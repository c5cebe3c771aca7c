// Image samples drawn by a density (Soler et al. 2009 §3.4.1: "hierarchical importance sampling", with the
// intent of Ostromoukhov et al. 2004): ordered dithering against the recursive Bayer matrix, whose thresholds
// are hierarchically stratified — every aligned 2^j × 2^j block of constant density ρ holds ρ·4^j samples to
// within one, and consecutive thresholds lie far apart — so samples are well spread at any density.
#pragma once
#include <cstdint>
#include <functional>
#include <vector>

#include <Imath/ImathVec.h>
#include <OpenImageIO/imagebuf.h>

namespace focus::detail {

/// The pixels that hold image samples, row by row: each sampled pixel once, with how many samples it drew.
struct ImageSamples {
    std::vector<Imath::V2i> pixels;  ///< full-image pixel coordinates
    std::vector<int> counts;         ///< samples drawn in each (≥ 1)
    std::vector<size_t> rowStart;    ///< per row of the roi, its first entry; one more at the end
    long long total() const;         ///< Σ counts
    /// Each pixel's centre (x + ½, y + ½): where its estimate stands for the reconstruction.
    std::vector<Imath::V2d> centres() const;
};

/// The threshold in [0, 1) of pixel (x, y) in the 64 × 64 Bayer matrix (4096 levels).
double bayerThreshold(int x, int y);

/// Pixel (x, y) of `roi` draws ⌊ρ⌋ samples, one more when frac(ρ) exceeds its Bayer threshold (ρ = density(x, y)
/// per square pixel); pixels that draw none are left out. Deterministic for any nthreads.
ImageSamples drawImageSamples(const std::function<double(int, int)>& density, const OIIO::ROI& roi, int nthreads);

}  // namespace focus::detail
