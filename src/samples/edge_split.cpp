#include "samples/edge_split.h"

#include <OpenImageIO/deepdata.h>
#include <OpenImageIO/parallel.h>

#include <algorithm>
#include <climits>
#include <cstring>
#include <numeric>

#include "defocus/channel_groups.h"
#include "defocus/fragments.h"
#include "util/parallel.h"
#include "util/roi_index.h"

namespace focus::detail {

namespace {

/// Slabs apart that make a depth step, not a slope.
constexpr int kStepSlabs = 2;
/// Coverages closer than this to 0 or 1 are left unsplit: the pixel is one side.
constexpr float kLeastShare = 0.02f;

struct Neighbour {
    const float* values;
    int slab;
};

/// The mean values and depth of a set of neighbours.
struct Side {
    std::vector<float> mean;
    float depth = 0.0f;
    int count = 0;

    void reset(int channels)
    {
        mean.assign(size_t(channels), 0.0f);
        depth = 0.0f, count = 0;
    }
};

/// A thread's two sides, reused from pixel to pixel.
struct SplitScratch {
    Side same, farther;
};

class EdgeSplitter {
public:
    EdgeSplitter(const OIIO::ImageBuf& samples, const DepthCoc& coc, const SlabScale& slabs, int alphaChannel,
                 int nthreads)
        : deep_(*samples.deepdata()), roi_(samples.roi()), channels_(deep_.channels()), z_(deep_.Z_channel()),
          alpha_(alphaChannel), alphaOf_(alphaChannels(samples.spec(), channels_ - 2, alphaChannel)),
          opaque_(roi_.npixels(), Neighbour{nullptr, 0})
    {
        // Each pixel's opaque sample and slab once: every pixel is the neighbour of eight others.
        OIIO::parallel_for(int64_t(roi_.ybegin), int64_t(roi_.yend), [&](int64_t y) {
            for (int x = roi_.xbegin; x < roi_.xend; ++x) {
                const size_t p = index(x, int(y));
                if (deep_.samples(int64_t(p)) != 1)
                    continue;
                const float* v = static_cast<const float*>(deep_.data_ptr(int64_t(p), 0, 0));
                if (v[alpha_] >= kOpaqueAlpha)
                    opaque_[p] = {v, slabs.slab(coc.radius_px(v[z_]))};
            }
        }, parallelItems(nthreads));
    }

    /// Pixel (x, y) split: its two samples appended to `out` (channels per sample), true; false, and `out` as it
    /// was, when the pixel keeps its samples.
    bool split(int x, int y, std::vector<float>& out, SplitScratch& scratch) const;

private:
    /// The pixel's sample when it holds exactly one, opaque; {nullptr} otherwise.
    Neighbour opaqueSample(int x, int y) const;
    /// f(n) for each opaque 8-neighbour n of (x, y), in scan order.
    template <class F>
    void forOpaqueNeighbours(int x, int y, F&& f) const
    {
        for (int dy = -1; dy <= 1; ++dy)
            for (int dx = -1; dx <= 1; ++dx)
                if (const Neighbour n = (dx || dy) ? opaqueSample(x + dx, y + dy) : Neighbour{nullptr, 0}; n.values)
                    f(n);
    }
    /// Whether an opaque 8-neighbour of (x, y) lies a step (kStepSlabs) beyond `slab`: most pixels have none,
    /// and are known to keep their samples before any mean is taken.
    bool hasFartherNeighbour(int x, int y, int slab) const;
    void accumulate(Side& side, const Neighbour& n) const;
    void finish(Side& side) const;
    /// w of c = w·f + (1 − w)·b, held where the side keeping the residual would turn negative; 1 when f ≈ b.
    float nearShare(const float* c, const std::vector<float>& f, const std::vector<float>& b) const;
    /// The partial near sample and the opaque far one of a pixel c split at share w.
    void writeSplit(const float* c, const Side& same, const Side& farther, float w, float* nearSample,
                    float* farSample) const;
    bool isAlpha(int c) const { return alphaOf_[size_t(c)] == c; }

    const OIIO::DeepData& deep_;
    OIIO::ROI roi_;
    int channels_, z_, alpha_;
    std::vector<int> alphaOf_;
    size_t index(int x, int y) const
    {
        return pixelIndex(roi_, x, y);
    }
    std::vector<Neighbour> opaque_;  ///< per pixel, its one opaque sample and its slab, or {nullptr}
};

Neighbour EdgeSplitter::opaqueSample(int x, int y) const
{
    if (!roi_.contains(x, y))
        return {nullptr, 0};
    return opaque_[index(x, y)];
}

void EdgeSplitter::accumulate(Side& side, const Neighbour& n) const
{
    for (int c = 0; c < channels_; ++c)
        side.mean[size_t(c)] += n.values[c];
    side.depth += n.values[z_];
    ++side.count;
}

void EdgeSplitter::finish(Side& side) const
{
    for (float& v : side.mean)
        v /= float(side.count);
    side.depth /= float(side.count);
}

float EdgeSplitter::nearShare(const float* c, const std::vector<float>& f, const std::vector<float>& b) const
{
    double dot = 0.0, norm = 0.0;
    for (int k = 0; k < channels_ - 2; ++k)
        if (!isAlpha(k)) {
            dot += double(c[k] - b[size_t(k)]) * (f[size_t(k)] - b[size_t(k)]);
            norm += double(f[size_t(k)] - b[size_t(k)]) * (f[size_t(k)] - b[size_t(k)]);
        }
    if (!(norm > 1e-8))
        return 1.0f;  // the two sides look alike: nothing to split
    float w = float(std::clamp(dot / norm, 0.0, 1.0));
    // The larger share keeps the residual; w is held where the residual would turn negative.
    const bool nearResidual = w >= 0.5f;
    for (int k = 0; k < channels_ - 2; ++k)
        if (!isAlpha(k)) {
            if (nearResidual && b[size_t(k)] > 0.0f)
                w = std::max(w, 1.0f - c[k] / b[size_t(k)]);
            else if (!nearResidual && f[size_t(k)] > 0.0f)
                w = std::min(w, c[k] / f[size_t(k)]);
        }
    return w;
}

void EdgeSplitter::writeSplit(const float* c, const Side& same, const Side& farther, float w, float* nearSample,
                              float* farSample) const
{
    const std::vector<float>&f = same.mean, &b = farther.mean;
    for (int k = 0; k < channels_ - 2; ++k) {
        if (isAlpha(k)) {
            nearSample[k] = w, farSample[k] = 1.0f;
        } else if (w >= 0.5f) {
            nearSample[k] = c[k] - (1.0f - w) * b[size_t(k)], farSample[k] = b[size_t(k)];
        } else {
            nearSample[k] = w * f[size_t(k)], farSample[k] = (c[k] - nearSample[k]) / (1.0f - w);
        }
    }
    nearSample[z_] = nearSample[z_ + 1] = c[z_];
    farSample[z_] = farSample[z_ + 1] = farther.depth;
}

bool EdgeSplitter::split(int x, int y, std::vector<float>& out, SplitScratch& scratch) const
{
    const Neighbour centre = opaqueSample(x, y);
    if (!centre.values || !hasFartherNeighbour(x, y, centre.slab))
        return false;
    Side &same = scratch.same, &farther = scratch.farther;
    same.reset(channels_), farther.reset(channels_);
    forOpaqueNeighbours(x, y, [&](const Neighbour& n) {
        if (n.slab > centre.slab - kStepSlabs)
            accumulate(n.slab >= centre.slab + kStepSlabs ? farther : same, n);
    });
    // Renderers give an edge pixel the nearest depth (a min filter, as ours) or the centre ray's: a pixel with
    // the far depth is taken as far, so only a pixel nearer than some neighbours is taken as mixed.
    if (!same.count)
        return false;
    finish(farther), finish(same);
    const float w = nearShare(centre.values, same.mean, farther.mean);
    if (w < kLeastShare || w > 1.0f - kLeastShare)
        return false;
    const size_t first = out.size();
    out.resize(first + 2 * size_t(channels_));
    writeSplit(centre.values, same, farther, w, &out[first], &out[first + size_t(channels_)]);
    return true;
}

bool EdgeSplitter::hasFartherNeighbour(int x, int y, int slab) const
{
    bool farther = false;
    forOpaqueNeighbours(x, y, [&](const Neighbour& n) { farther = farther || n.slab >= slab + kStepSlabs; });
    return farther;
}

}  // namespace

long long splitMixedEdges(OIIO::ImageBuf& samples, const DepthCoc& coc, const SlabScale& slabs, int alphaChannel,
                          int nthreads, OIIO::ROI region)
{
    const OIIO::ROI roi = samples.roi();
    const int channels = samples.nchannels();
    const EdgeSplitter splitter(samples, coc, slabs, alphaChannel, nthreads);
    // Each row's split pixels' samples, in order; the other pixels are copied from `samples` itself.
    std::vector<std::vector<float>> splitRows(size_t(roi.height()));
    std::vector<char> isSplit(roi.npixels(), 0);
    OIIO::parallel_for(int64_t(roi.ybegin), int64_t(roi.yend), [&](int64_t y) {
        const size_t r = size_t(y - roi.ybegin);
        SplitScratch scratch;
        std::vector<float> row;  // splitRows[r]'s header shares a cache line with rows other threads grow
        for (int x = roi.xbegin; x < roi.xend; ++x)
            if (!region.defined() || region.contains(x, int(y)))
                isSplit[r * size_t(roi.width()) + size_t(x - roi.xbegin)] = splitter.split(x, int(y), row, scratch);
        splitRows[r] = std::move(row);
    }, parallelItems(nthreads));
    const long long split = std::count(isSplit.begin(), isSplit.end(), char(1));
    if (split == 0)
        return 0;  // the samples as they are
    const OIIO::DeepData& in = *samples.deepdata();
    std::vector<unsigned> counts(roi.npixels());
    for (size_t p = 0; p < counts.size(); ++p)
        counts[p] = isSplit[p] ? 2u : unsigned(in.samples(int64_t(p)));
    OIIO::ImageBuf out(samples.spec());
    OIIO::DeepData& deep = *out.deepdata();
    deep.set_all_samples(counts);
    deep.data_ptr(0, 0, 0);  // allocates, once, before the threads write into it
    OIIO::parallel_for(int64_t(0), int64_t(splitRows.size()), [&](int64_t r) {
        const float* next = splitRows[size_t(r)].data();
        for (int i = 0; i < roi.width(); ++i) {
            const int64_t pixel = r * roi.width() + i;
            const size_t floats = size_t(counts[size_t(pixel)]) * size_t(channels);
            if (!floats)
                continue;
            const bool own = isSplit[size_t(pixel)];
            std::memcpy(deep.data_ptr(pixel, 0, 0), own ? next : in.data_ptr(pixel, 0, 0), floats * sizeof(float));
            next += own ? floats : 0;
        }
    }, parallelItems(nthreads));
    samples = std::move(out);
    return split;
}

}  // namespace focus::detail
