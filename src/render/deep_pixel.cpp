#include "render/deep_pixel.h"

#include <algorithm>

namespace focus::detail {

void DeepPixelBuilder::add(int pass, int shape, int ordinal, double depth, double coverage,
                           const Imath::C3f& colour)
{
    if (!(coverage > 0.0))
        return;
    const Imath::V3d c(colour.x, colour.y, colour.z);
    for (Surface& s : surfaces_)
        if (s.pass == pass && s.shape == shape && s.ordinal == ordinal) {
            s.coverage += coverage;
            s.weightedDepth += coverage * depth;
            s.colour += c;
            return;
        }
    surfaces_.push_back({pass, shape, ordinal, coverage, coverage * depth, c});
}

void DeepPixelBuilder::finishPass(size_t begin, size_t end, std::vector<DeepSample>& samples) const
{
    // Over-compositing front to back, sample k is seen through the coverage the samples before it leave
    // uncovered, `uncovered`; so its alpha (and premultiplied colour) is its coverage divided by that.
    double uncovered = 1.0;
    for (size_t i = begin; i < end;) {
        double coverage = 0.0, weightedDepth = 0.0;
        Imath::V3d colour(0.0);
        const double depth = surfaces_[i].depth();
        for (; i < end && surfaces_[i].depth() == depth; ++i) {  // one depth, one sample
            coverage += surfaces_[i].coverage;
            weightedDepth += surfaces_[i].weightedDepth;
            colour += surfaces_[i].colour;
        }
        if (uncovered <= 1e-12)
            return;  // the pass is opaque in front: nothing further reaches the pixel
        const double scale = 1.0 / uncovered;
        samples.push_back({Imath::C3f(float(colour.x * scale), float(colour.y * scale), float(colour.z * scale)),
                           float(std::min(1.0, coverage * scale)), float(weightedDepth / coverage)});
        uncovered = std::max(0.0, uncovered - coverage);
    }
}

void DeepPixelBuilder::finish(std::vector<DeepSample>& samples)
{
    samples.clear();
    std::sort(surfaces_.begin(), surfaces_.end(), [](const Surface& a, const Surface& b) {
        return a.pass != b.pass ? a.pass < b.pass : a.depth() < b.depth();
    });
    for (size_t begin = 0; begin < surfaces_.size();) {
        size_t end = begin;
        while (end < surfaces_.size() && surfaces_[end].pass == surfaces_[begin].pass)
            ++end;
        finishPass(begin, end, samples);
        begin = end;
    }
    // Deep-merging the passes: interleave by depth (the order within a pass is kept).
    std::stable_sort(samples.begin(), samples.end(),
                     [](const DeepSample& a, const DeepSample& b) { return a.depth < b.depth; });
}

}  // namespace focus::detail
