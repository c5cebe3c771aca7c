#include "detail/scatter.h"

#include <OpenImageIO/parallel.h>

#include <algorithm>
#include <atomic>
#include <thread>

namespace focus::detail {

namespace {

/// Output rows per band: a band's accumulators (rows × width × planes floats) stay in cache.
constexpr int kBandRows = 16;

/// Accumulators of one band of output rows: per group, one plane of eq. 22 numerators per channel and, when
/// normalising, one plane for the common denominator Σh.
class Band {
public:
    Band(const OIIO::ROI& region, int band, int planes)
        : x0(region.xbegin), x1(region.xend), y0(region.ybegin + band * kBandRows),
          y1(std::min(region.yend, y0 + kBandRows)), planeStride_(size_t(y1 - y0) * size_t(x1 - x0)),
          data_(planeStride_ * size_t(planes), 0.0f)
    {
    }

    float* at(int plane, int x, int y)
    {
        return data_.data() + size_t(plane) * planeStride_ + size_t(y - y0) * size_t(x1 - x0) + size_t(x - x0);
    }
    size_t planeStride() const { return planeStride_; }

    const int x0, x1, y0, y1;

private:
    size_t planeStride_;
    std::vector<float> data_;
};

/// First plane of each group, and the total number of planes.
std::vector<int> planeBases(const std::vector<ChannelGroup>& groups, bool normalize, int* planes)
{
    std::vector<int> bases;
    *planes = 0;
    for (const ChannelGroup& g : groups) {
        bases.push_back(*planes);
        *planes += int(g.channels.size()) + (normalize ? 1 : 0);
    }
    return bases;
}

template <bool Reversed>
void addScaledRow(float* acc, const float* row, int n, float scale)
{
    for (int i = 0; i < n; ++i)
        acc[i] += (Reversed ? row[-i] : row[i]) * scale;
}

/// One table of one sample (output pixel jx, jy) into the band: plane p gains table · scales[p].
void spreadTable(const PsfTable& t, bool reversed, int jx, int jy, const float* scales, int planes, int firstPlane,
                 Band& band)
{
    const int r = t.radius;
    const int dyLo = std::max(-r, band.y0 - jy), dyHi = std::min(r, band.y1 - 1 - jy);
    const int dxLo = std::max(-r, band.x0 - jx), dxHi = std::min(r, band.x1 - 1 - jx);
    if (dyLo > dyHi || dxLo > dxHi)
        return;
    const int n = dxHi - dxLo + 1;
    const size_t w = size_t(t.width());
    for (int dy = dyLo; dy <= dyHi; ++dy) {
        float* acc = band.at(firstPlane, jx + dxLo, jy + dy);
        if (reversed) {
            // T'_o(d) = T_{−o}(−d): row −dy read backwards from column −dxLo (the caller chose phase −o).
            const float* row = &t.weights[size_t(r - dy) * w + size_t(r - dxLo)];
            for (int p = 0; p < planes; ++p)
                addScaledRow<true>(acc + p * band.planeStride(), row, n, scales[p]);
        } else {
            const float* row = &t.weights[size_t(r + dy) * w + size_t(r + dxLo)];
            for (int p = 0; p < planes; ++p)
                addScaledRow<false>(acc + p * band.planeStride(), row, n, scales[p]);
        }
    }
}

/// Eq. 22's numerators and denominators of every sample that reaches the band. Samples are visited in the
/// input's scan order, so each pixel sums its terms in the same order however the output is banded: the
/// result does not depend on the number of threads.
void accumulateBand(const ScatterJob& job, const std::vector<int>& bases, Band& band)
{
    const SampleField& f = *job.field;
    const std::vector<ChannelGroup>& groups = *job.groups;
    const int s = f.supersample, reach = f.maxTableRadius;
    const int iy0 = std::max(f.window.ybegin, (band.y0 - reach) * s);
    const int iy1 = std::min(f.window.yend, (band.y1 + reach) * s);
    const int ix0 = std::max(f.window.xbegin, (band.x0 - reach) * s);
    const int ix1 = std::min(f.window.xend, (band.x1 + reach) * s);
    const size_t groupCount = groups.size();
    std::vector<uint8_t> rotatesInFront;
    size_t widest = 0;
    for (const ChannelGroup& g : groups) {
        rotatesInFront.push_back(!g.bank->psf().hasPointSymmetry());
        widest = std::max(widest, g.channels.size());
    }
    std::vector<float> scales(widest + 1);
    for (int iy = iy0; iy < iy1; ++iy) {
        const int jy = floorDiv(iy, s);
        for (int ix = ix0; ix < ix1; ++ix) {
            const size_t sample = f.sampleIndex(ix, iy);
            const SampleKernel* kernels = &f.kernels[sample * groupCount];
            if (groupCount == 0 || kernels[0].skipped())
                continue;
            const float* values = &f.values[sample * size_t(f.channels)];
            const int jx = floorDiv(ix, s);
            for (size_t g = 0; g < groupCount; ++g) {
                const std::vector<int>& channels = groups[g].channels;
                const bool reversed = f.inFront[sample] && rotatesInFront[g];
                for (int e = 0; e < 2; ++e) {
                    const float weight = kernels[g].weight[e];
                    if (weight == 0.0f)
                        continue;
                    for (size_t c = 0; c < channels.size(); ++c)
                        scales[c] = weight * values[channels[c]];
                    scales[channels.size()] = weight;  // the denominator's h
                    const int planes = int(channels.size()) + (job.normalize ? 1 : 0);
                    spreadTable(*kernels[g].table[e], reversed, jx, jy, scales.data(), planes, bases[g], band);
                }
            }
        }
    }
}

/// The band's pixels into `out`: numerators over the denominator (eq. 22), or the numerators themselves.
/// A pixel no sample reached (denominator 0) is 0.
void resolveBand(const ScatterJob& job, const std::vector<int>& bases, Band& band, float* out)
{
    const OIIO::ROI& region = job.region;
    const std::vector<ChannelGroup>& groups = *job.groups;
    for (int y = band.y0; y < band.y1; ++y)
        for (int x = band.x0; x < band.x1; ++x) {
            float* pixel = out + (size_t(y - region.ybegin) * size_t(region.width()) + size_t(x - region.xbegin))
                                     * size_t(job.outputChannels);
            for (size_t g = 0; g < groups.size(); ++g) {
                const std::vector<int>& channels = groups[g].channels;
                const float denominator = job.normalize ? *band.at(bases[g] + int(channels.size()), x, y) : 1.0f;
                for (size_t c = 0; c < channels.size(); ++c) {
                    const float numerator = *band.at(bases[g] + int(c), x, y);
                    pixel[channels[c]] = !job.normalize ? numerator
                                         : denominator > 0.0f ? numerator / denominator
                                                              : 0.0f;
                }
            }
        }
}

}  // namespace

void scatter(const ScatterJob& job, float* out)
{
    int planes = 0;
    const std::vector<int> bases = planeBases(*job.groups, job.normalize, &planes);
    const int bands = (job.region.height() + kBandRows - 1) / kBandRows;
    std::atomic<int> done{0};
    const std::thread::id caller = std::this_thread::get_id();
    OIIO::parallel_for_chunked(0, bands, 1,
                               [&](int64_t begin, int64_t end) {
                                   for (int64_t b = begin; b < end; ++b) {
                                       Band band(job.region, int(b), planes);
                                       accumulateBand(job, bases, band);
                                       resolveBand(job, bases, band, out);
                                       const int finished = ++done;
                                       if (job.progress && std::this_thread::get_id() == caller)
                                           job.progress(float(finished) / float(bands));
                                   }
                               },
                               OIIO::paropt(job.nthreads));
}

}  // namespace focus::detail
