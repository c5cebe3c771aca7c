#include "detail/layer_composite.h"

#include <OpenImageIO/parallel.h>

#include <cmath>

#include "detail/parallel.h"
#include "detail/sample_levels.h"

namespace focus::detail {

void assignFragmentLevels(FragmentField& field, const std::vector<ChannelGroup>& groups, int nthreads)
{
    const size_t G = groups.size();
    OIIO::parallel_for(int64_t(0), int64_t(field.slabs.size()), [&](int64_t i) {
        SlabFragments& slab = field.slabs[size_t(i)];
        slab.levels.resize(slab.size() * G);
        std::vector<int> highest(G, 0);
        for (size_t f = 0; f < slab.size(); ++f)
            for (size_t g = 0; g < G; ++g) {
                const PsfBank::Location at = groups[g].bank->locate(std::abs(slab.radius_px[f]));
                slab.levels[f * G + g] = {at.level, at.upperWeight};
                highest[g] = std::max(highest[g], at.level + (at.upperWeight > 0.0f ? 1 : 0));
            }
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

/// One slab's fragments that reach the band, spread in the slab's row-major order.
void spreadSlab(const LayerJob& job, const GroupLayout& layout, const SlabFragments& slab, Band& band)
{
    const int C = job.field->channels.count();
    const size_t G = job.groups->size();
    std::vector<float> scales(layout.widestGroup + 1);
    forEachFragmentNear(*job.field, slab, band, slab.maxTableRadius, [&](uint32_t i, int ix, int iy) {
        const float* values = &slab.values[size_t(i) * size_t(C)];
        for (size_t g = 0; g < G; ++g)
            spreadSample(*job.groups, layout, g, slab.levels[i * G + g], ix, iy, job.field->supersample,
                         slab.radius_px[i] < 0.0f, values, scales.data(), band);
    });
}

}  // namespace

void overLayer(const FragmentChannels& ch, const std::vector<int>& plane, const Band& layer, Band& running)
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
                    float* r = running.at(plane[size_t(c)], x, y);
                    *r += (1.0f - *running.at(plane[size_t(a)], x, y)) * l[size_t(c)];
                }
        }
}

void writeBand(const LayerJob& job, const std::vector<int>& plane, const Band& running)
{
    const FragmentChannels& ch = job.field->channels;
    for (int y = running.y0; y < running.y1; ++y)
        for (int x = running.x0; x < running.x1; ++x) {
            float* pixel = job.out.pixel(job.region, x, y);
            const float alpha = *running.at(plane[size_t(ch.alpha)], x, y);
            for (int c = 0; c < ch.count(); ++c) {
                if (job.outputChannel[size_t(c)] < 0)
                    continue;
                const float v = *running.at(plane[size_t(c)], x, y);
                pixel[job.outputChannel[size_t(c)]] = c != job.unpremultiplied ? v : alpha > 0.0f ? v / alpha : 0.0f;
            }
        }
}

void compositeLayers(const LayerJob& job)
{
    const GroupLayout layout(*job.groups, false);
    const std::vector<int> plane = planesOfChannels(*job.groups, layout, job.field->channels.count());
    forEachBand(job.region, job.nthreads, job.progress, [&](int b) {
        thread_local std::vector<float> runningStorage, layerStorage;
        Band running(job.region, b, layout.planes, runningStorage);
        for (const SlabFragments& slab : job.field->slabs) {
            Band layer(job.region, b, layout.planes, layerStorage);
            spreadSlab(job, layout, slab, layer);
            overLayer(job.field->channels, plane, layer, running);
        }
        writeBand(job, plane, running);
    });
}

}  // namespace focus::detail
