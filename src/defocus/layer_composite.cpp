#include "defocus/layer_composite.h"

#include <algorithm>
#include <cmath>

#include "util/parallel.h"
#include "util/private_vector.h"
#include "defocus/sample_levels.h"
#include "util/roi_index.h"

namespace focus::detail {

namespace {

/// At most kStretch fragments of one part of one slab: the items of the loops over every fragment, which a loop
/// over slabs would leave to one thread (a slab's share is as uneven as the scene's depths: one may hold nearly all).
struct FragmentStretch {
    size_t slab;
    size_t part;  ///< index into SlabFragments::parts()
    size_t begin, end;
};

constexpr size_t kStretch = size_t(1) << 16;

std::vector<FragmentStretch> fragmentStretches(const FragmentField& field)
{
    std::vector<FragmentStretch> stretches;
    for (size_t s = 0; s < field.slabs.size(); ++s)
        for (size_t k = 0; k < 2; ++k) {
            const size_t n = field.slabs[s].parts()[k]->size();
            for (size_t begin = 0; begin < n; begin += kStretch)
                stretches.push_back({s, k, begin, std::min(n, begin + kStretch)});
        }
    return stretches;
}

/// The levels of fragments [begin, end) of `part` (its arrays already sized); returns per group the highest level
/// used.
PrivateVector<int> assignStretch(FragmentRows& part, const std::vector<ChannelGroup>& groups, size_t begin, size_t end)
{
    const size_t G = groups.size();
    PrivateVector<int> highest(G, 0);
    for (size_t f = begin; f < end; ++f) {
        part.inFront[f] = part.radius_px[f] < 0.0f;
        for (size_t g = 0; g < G; ++g) {
            const PsfBank::Location at = groups[g].bank->locate(std::abs(part.radius_px[f]));
            part.levels[f * G + g] = at.level;
            if (!part.upperWeights.empty())
                part.upperWeights[f * G + g] = at.upperWeight;
            highest[g] = std::max(highest[g], at.level + (at.upperWeight > 0.0f ? 1 : 0));
        }
    }
    return highest;
}

}  // namespace

CocRadiusSet fragmentRadii(const FragmentField& field, double maxRadius_px, int nthreads)
{
    const std::vector<FragmentStretch> stretches = fragmentStretches(field);
    return gatherCocRadii(0, int64_t(stretches.size()), maxRadius_px, nthreads,
                          [&](int64_t first, int64_t last, CocRadiusSet& radii) {
                              for (int64_t i = first; i < last; ++i) {
                                  const FragmentStretch& st = stretches[size_t(i)];
                                  const auto& r = field.slabs[st.slab].parts()[st.part]->radius_px;
                                  for (size_t f = st.begin; f < st.end; ++f)
                                      radii.insert(r[f]);
                              }
                          });
}

void assignFragmentLevels(FragmentField& field, const std::vector<ChannelGroup>& groups, int nthreads)
{
    const size_t G = groups.size();
    // Nearest-level lookups have no weights.
    const bool weighted = std::any_of(groups.begin(), groups.end(), [](const ChannelGroup& g) {
        return g.bank->interpolation() == TableInterpolation::Linear;
    });
    for (SlabFragments& slab : field.slabs)
        for (FragmentRows* part : slab.parts()) {  // uninitialised: the stretches touch them first
            part->levels.resize(part->size() * G);
            part->upperWeights.resize(weighted ? part->size() * G : 0);
            part->inFront.resize(part->size());
        }
    const std::vector<FragmentStretch> stretches = fragmentStretches(field);
    std::vector<PrivateVector<int>> highest(stretches.size());
    forEachBalanced(int64_t(stretches.size()), nthreads, [&](int64_t i) {
        const FragmentStretch& st = stretches[size_t(i)];
        highest[size_t(i)] = assignStretch(*field.slabs[st.slab].parts()[st.part], groups, st.begin, st.end);
    });
    std::vector<std::vector<int>> slabHighest(field.slabs.size(), std::vector<int>(G, 0));
    for (size_t i = 0; i < stretches.size(); ++i)
        for (size_t g = 0; g < G; ++g)
            slabHighest[stretches[i].slab][g] = std::max(slabHighest[stretches[i].slab][g], highest[i][g]);
    for (size_t s = 0; s < field.slabs.size(); ++s) {
        field.slabs[s].maxTableRadius = 0;
        for (size_t g = 0; g < G; ++g)
            field.slabs[s].maxTableRadius =
                std::max(field.slabs[s].maxTableRadius, largestTableRadius(*groups[g].bank, slabHighest[s][g]));
    }
    // What the spread needs of the radii is in the levels now.
    for (SlabFragments& slab : field.slabs)
        for (FragmentRows* part : slab.parts())
            decltype(part->radius_px)().swap(part->radius_px);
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
    PrivateVector<float> scales(layout.widestGroup + 1);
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
    const int unpremultiplied = job_.unpremultiplied, C = job_.field->channels.count();
    if (unpremultiplied < 0 && !job_.opaque)
        return;
    for (int y = part.ybegin; y < part.yend; ++y)
        for (int x = part.xbegin; x < part.xend; ++x) {
            const float alpha = *at(job_.field->channels.alpha, x, y);
            if (unpremultiplied >= 0) {
                float* v = at(unpremultiplied, x, y);
                *v = alpha > 0.0f ? *v / alpha : 0.0f;
            }
            if (!job_.opaque || !(alpha > 0.0f && alpha < 1.0f) || !(*job_.opaque)[pixelIndex(job_.region, x, y)])
                continue;
            const float scale = 1.0f / alpha;
            for (int c = 0; c < C; ++c)
                if (c != unpremultiplied)
                    *at(c, x, y) *= scale;
        }
}

void overLayer(const FragmentChannels& ch, const std::vector<int>& plane, const Band& layer,
               const RunningComposite& running)
{
    const int C = ch.count();
    PrivateVector<float> l(static_cast<size_t>(C));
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
