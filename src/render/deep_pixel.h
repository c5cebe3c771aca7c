// Turning the surfaces a pixel's rays meet into deep samples. Each ray's surfaces arrive with the coverage they
// add to the pixel (additive: weight × transmittance × alpha); OpenEXR's deep samples composite with `over`
// instead, so a sample's alpha is its coverage divided by what the samples in front leave uncovered.
#pragma once
#include <vector>

#include <Imath/ImathColor.h>

namespace focus::detail {

/// One deep sample: premultiplied colour, alpha and depth (a point sample: ZBack = Z).
struct DeepSample {
    Imath::C3f colour;
    float alpha;
    float depth;
};

/// Collects one pixel's surfaces, each named by its pass (the deep-merged layer it belongs to), its shape and
/// which crossing of the shape along the ray it is.
class DeepPixelBuilder {
public:
    void clear() { surfaces_.clear(); }

    /// Adds what one ray brings back from one surface: `coverage` of the pixel, `colour` premultiplied by it.
    void add(int pass, int shape, int ordinal, double depth, double coverage, const Imath::C3f& colour);

    /// samples ← the surfaces as samples at their coverage-weighted mean depths, sorted front to back. Within a
    /// pass, samples at one depth are merged and alphas chosen so that compositing the pass's samples over one
    /// another gives the sum of its contributions exactly.
    void finish(std::vector<DeepSample>& samples);

private:
    struct Surface {
        int pass, shape, ordinal;
        double coverage, weightedDepth;
        Imath::V3d colour;
        double depth() const { return weightedDepth / coverage; }
    };
    void finishPass(size_t begin, size_t end, std::vector<DeepSample>& samples) const;

    std::vector<Surface> surfaces_;
};

}  // namespace focus::detail
