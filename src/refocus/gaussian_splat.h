// Image reconstruction from scattered samples (Soler et al. 2009 §3.4.3): each pixel is rebuilt from a constant
// number of its nearest samples, Gaussian-weighted, so the kernel's radius follows the local sample density —
// by their weighted mean where samples are dense, by a weighted quadratic fit where they are sparse.
#pragma once
#include <cstdint>
#include <memory>
#include <utility>
#include <vector>

#include <Imath/ImathVec.h>
#include <OpenImageIO/imagebuf.h>

namespace focus::detail {

/// Scattered samples, to be rebuilt at any pixel's centre (x + ½, y + ½) from its nearest ones, the local spacing
/// 1/√ρ, ρ = K/A the density of the K = `neighbours` nearest within r, A the area of their disc inside roi:
/// - where the `neighbours` nearest lie 1.5 px apart or more, the constant term of the quadratic fitted to the
///   2·`neighbours` nearest by least squares with Gaussian weights (σ 0.7 spacings), clamped to their range:
///   exact for any quadratic, so a blurred image sampled near ρ = 4ξ² comes back without the Gaussian's blur;
/// - elsewhere (and where the fit is singular), Σ g·v / Σ g over the `neighbours` nearest, g = exp(−d²/2σ²), σ
///   0.2–0.7 of the spacing (a pixel holding a sample keeps its value to 10⁻⁷ of a neighbour's).
/// Zero where there is no sample at all.
class ScatteredSamples {
public:
    /// positions in pixel units of the full image; values: nch per sample; roi: the pixels that will be asked
    /// (sizes the search). Both vectors must outlive the object.
    ScatteredSamples(const std::vector<Imath::V2d>& positions, const std::vector<float>& values, int nch,
                     int neighbours, const OIIO::ROI& roi);
    ~ScatteredSamples();

    /// What one thread reuses from pixel to pixel (in any order: it changes only how fast rebuild is).
    struct Scratch {
        std::vector<std::pair<double, uint32_t>> nearest, wider;
        std::vector<double> sum, h;
        bool fitted = false;  ///< the last pixel was rebuilt by the quadratic fit
    };
    /// pixel[0, nch) ← the value rebuilt at pixel (x, y).
    void rebuild(int x, int y, float* pixel, Scratch& scratch) const;

private:
    struct Grid;
    const std::vector<Imath::V2d>& positions_;
    const std::vector<float>& values_;
    int nch_;
    size_t k_;
    OIIO::ROI roi_;
    std::unique_ptr<Grid> grid_;
};

/// dst's pixels in `roi` ← ScatteredSamples(positions, values, dst.nchannels(), neighbours, roi) rebuilt at each.
/// dst must already have float channels covering roi. Deterministic for any nthreads.
void gaussianReconstruct(OIIO::ImageBuf& dst, const std::vector<Imath::V2d>& positions,
                         const std::vector<float>& values, int neighbours, OIIO::ROI roi, int nthreads);

}  // namespace focus::detail
