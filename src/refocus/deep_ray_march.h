// Thin-lens rays through a deep image, as layered-depth-image ray marching: a ray's projection into the pinhole
// image is a straight segment along which the pixels it crosses are visited front to back, and in each the
// samples whose depth range the ray spans there are composited with `over`. What the image holds is what the
// ray sees; nothing is guessed.
#pragma once
#include <cstdint>
#include <vector>

#include <Imath/ImathVec.h>
#include <OpenImageIO/imagebuf.h>

#include "focus/lens.h"

namespace focus::detail {

class DeepRayMarcher {
public:
    /// `samples`: tidy float deep samples as toDeepSamples makes them (planar Z, ZBack in lens.sceneUnits).
    /// A point sample at depth Z stands for [Z·(1 − tolerance), Z·(1 + tolerance)] (in inverse depth).
    DeepRayMarcher(const OIIO::ImageBuf& samples, const Lens& lens, double tolerance);

    /// The output channels: every channel of `samples` but Z and ZBack, in its order.
    const std::vector<int>& channels() const { return channels_; }

    /// sum[i] += the colour of channels()[i] (premultiplied) the ray sees from film point `film` (pixel units of
    /// the full image, (x + ½, y + ½) a pixel's centre) through lens point `onLens` of the unit disc: the ray's
    /// projection at inverse depth w is film + onLens·r(w), r(w) = r∞·(1 − w/w_focus) the signed CoC radius
    /// (linear in w = 1/z), so the pixels it crosses are a 2-D DDA along one segment.
    void trace(const Imath::V2d& film, const Imath::V2d& onLens, double* sum) const;

    /// mean[i] ← what pixel (x, y) sees, the mean of `rays` rays from correlated multi-jittered film points over
    /// its area and lens points on the disc (two patterns seeded by the pixel, `seed` and `stream`): an unbiased
    /// estimate of the pixel's box-filtered value, what a thin-lens camera's pixel integrates. Returns the
    /// variance of one ray's value about that mean, averaged over the channels but alpha.
    double tracePixel(int x, int y, int rays, uint32_t seed, uint32_t stream, double* mean) const;

private:
    struct Sample {
        float wNear, wFar;  ///< the inverse-depth range it occupies, tolerance included (wNear ≥ wFar)
        float z, zBack;     ///< volume samples (zBack > z): the crossed share is measured in depth
        float alpha;
    };
    /// Composites the samples of pixel (x, y) the ray meets over inverse depths [wFar, wNear] into sum under
    /// transmittance T; false once opaque.
    bool visit(int x, int y, double wNear, double wFar, double& T, double* sum) const;

    OIIO::ROI data_;
    std::vector<uint32_t> first_;  ///< per pixel of data_ (row-major), its first sample; one more at the end
    std::vector<Sample> samples_;
    std::vector<float> values_;    ///< channels_.size() per sample
    std::vector<int> channels_;
    int alpha_ = -1;               ///< index into channels_ of the main alpha
    double radiusAtInfinity_px_ = 0.0, wFocus_ = 1.0;
    double wNear_ = 0.0, wFar_ = 0.0;  ///< the inverse-depth range of every sample
};

}  // namespace focus::detail
