#include "detail/layer_composite.h"

#include <OpenImageIO/parallel.h>

#include <algorithm>
#include <cmath>

#include "detail/parallel.h"
#include "detail/sample_levels.h"

namespace focus::detail {

namespace {

/// One part's levels (see assignFragmentLevels), its radii released after; `highest` ← per group the highest
/// level used.
void assignLevels(FragmentRows& part, const std::vector<ChannelGroup>& groups, std::vector<int>& highest)
{
    const size_t G = groups.size();
    part.levels.resize(part.size() * G);
    part.upperWeights.assign(part.size() * G, 0.0f);
    part.inFront.resize(part.size());
    bool interpolated = false;
    for (size_t f = 0; f < part.size(); ++f) {
        part.inFront[f] = part.radius_px[f] < 0.0f;
        for (size_t g = 0; g < G; ++g) {
            const PsfBank::Location at = groups[g].bank->locate(std::abs(part.radius_px[f]));
            part.levels[f * G + g] = at.level;
            part.upperWeights[f * G + g] = at.upperWeight;
            interpolated = interpolated || at.upperWeight > 0.0f;
            highest[g] = std::max(highest[g], at.level + (at.upperWeight > 0.0f ? 1 : 0));
        }
    }
    // What the spread needs of the radii is in the levels now; nearest-level lookups have no weights.
    std::vector<float>().swap(part.radius_px);
    if (!interpolated)
        std::vector<float>().swap(part.upperWeights);
}

}  // namespace

CocRadiusSet fragmentRadii(const FragmentField& field, double maxRadius_px, int nthreads)
{
    return gatherCocRadii(0, int64_t(field.slabs.size()), maxRadius_px, nthreads,
                          [&](int64_t first, int64_t last, CocRadiusSet& radii) {
                              for (int64_t i = first; i < last; ++i)
                                  for (const FragmentRows* part : field.slabs[size_t(i)].parts())
                                      for (float r : part->radius_px)
                                          radii.insert(r);
                          });
}

void assignFragmentLevels(FragmentField& field, const std::vector<ChannelGroup>& groups, int nthreads)
{
    const size_t G = groups.size();
    OIIO::parallel_for(int64_t(0), int64_t(field.slabs.size()), [&](int64_t i) {
        SlabFragments& slab = field.slabs[size_t(i)];
        std::vector<int> highest(G, 0);
        for (FragmentRows* part : slab.parts())
            assignLevels(*part, groups, highest);
        slab.maxTableRadius = 0;
        for (size_t g = 0; g < G; ++g)
            slab.maxTableRadius = std::max(slab.maxTableRadius, largestTableRadius(*groups[g].bank, highest[g]));
    }, parallelItems(nthreads));
}

std::vector<int> planesOfChannels(const std::vector<ChannelGroup>& groups, const GroupLayout& layout, int channels)
{
    std::vector<int> plane(size_t(channels), -1);
    for (size_t g = 0; g < groups.size(); ++g)
        for (size_t c = 0; c < groups[g].channels.size(); ++c)
            plane[size_t(groups[g].channels[c])] = layout.firstPlane[g] + int(c);
    return plane;
}

namespace {

/// One slab's fragments that reach the band, spread part by part (the samples', then the fills) in row-major order.
void spreadSlab(const LayerJob& job, const GroupLayout& layout, const SlabFragments& slab, Band& band)
{
    const int C = job.field->channels.count();
    const size_t G = job.groups->size();
    std::vector<float> scales(layout.widestGroup + 1);
    for (const FragmentRows* part : slab.parts())
        forEachFragmentNear(*job.field, *part, band, slab.maxTableRadius, [&](uint32_t i, int ix, int iy) {
            const float* values = &part->values[size_t(i) * size_t(C)];
            for (size_t g = 0; g < G; ++g)
                spreadSample(*job.groups, layout, g, part->level(i, g, G), ix, iy, job.field->supersample,
                             part->inFront[i] != 0, values, scales.data(), band);
        });
}

}  // namespace

RunningComposite::RunningComposite(const LayerJob& job)
    : job_(job), x0_(job.region.xbegin), y0_(job.region.ybegin)
{
    const int C = job.field->channels.count();
    const size_t area = job.region.npixels();
    const auto own = std::count_if(job.outputChannel.begin(), job.outputChannel.end(), [](int o) { return o < 0; });
    side_.resize(size_t(own) * area);
    size_t planes = 0;
    for (int c = 0; c < C; ++c) {
        const int o = job.outputChannel[size_t(c)];
        if (o >= 0) {
            base_.push_back(job.out.origin + o);
            pixelStride_.push_back(job.out.pixelStride), rowStride_.push_back(job.out.rowStride);
        }
        else {
            base_.push_back(side_.data() + planes++ * area);
            pixelStride_.push_back(1), rowStride_.push_back(size_t(job.region.width()));
        }
    }
}

void RunningComposite::clear(const OIIO::ROI& part) const
{
    for (int y = part.ybegin; y < part.yend; ++y)
        for (int x = part.xbegin; x < part.xend; ++x)
            for (size_t c = 0; c < base_.size(); ++c)
                *at(int(c), x, y) = 0.0f;
}

void RunningComposite::finish(const OIIO::ROI& part) const
{
    const int c = job_.unpremultiplied;
    if (c < 0)
        return;
    for (int y = part.ybegin; y < part.yend; ++y)
        for (int x = part.xbegin; x < part.xend; ++x) {
            const float alpha = *at(job_.field->channels.alpha, x, y);
            float* v = at(c, x, y);
            *v = alpha > 0.0f ? *v / alpha : 0.0f;
        }
}

void overLayer(const FragmentChannels& ch, const std::vector<int>& plane, const Band& layer,
               const RunningComposite& running)
{
    const int C = ch.count();
    std::vector<float> l(static_cast<size_t>(C));
    for (int y = layer.y0; y < layer.y1; ++y)
        for (int x = layer.x0; x < layer.x1; ++x) {
            for (int c = 0; c < C; ++c)
                l[size_t(c)] = *layer.at(plane[size_t(c)], x, y);
            for (int a = 0; a < C; ++a)
                if (ch.alphaOf[size_t(a)] == a && l[size_t(a)] > 1.0f) {
                    const float scale = 1.0f / l[size_t(a)];
                    for (int c = 0; c < C; ++c)
                        if (ch.alphaOf[size_t(c)] == a)
                            l[size_t(c)] *= scale;
                }
            // Colour first, seen through the alphas in front; then the alphas themselves.
            for (int pass = 0; pass < 2; ++pass)
                for (int c = 0; c < C; ++c) {
                    const int a = ch.alphaOf[size_t(c)];
                    if ((a == c) != (pass == 1))
                        continue;
                    float* r = running.at(c, x, y);
                    *r += (1.0f - *running.at(a, x, y)) * l[size_t(c)];
                }
        }
}

void compositeLayers(const LayerJob& job)
{
    const GroupLayout layout(*job.groups, false);
    const std::vector<int> plane = planesOfChannels(*job.groups, layout, job.field->channels.count());
    const RunningComposite running(job);
    forEachBand(job.region, job.nthreads, job.progress, [&](int b) {
        thread_local std::vector<float> layerStorage;
        const OIIO::ROI rows(job.region.xbegin, job.region.xend, job.region.ybegin + b * kBandRows,
                             std::min(job.region.yend, job.region.ybegin + (b + 1) * kBandRows));
        running.clear(rows);
        for (const SlabFragments& slab : job.field->slabs) {
            Band layer(rows, layout.planes, layerStorage);
            spreadSlab(job, layout, slab, layer);
            overLayer(job.field->channels, plane, layer, running);
        }
        running.finish(rows);
    });
}

}  // namespace focus::detail
