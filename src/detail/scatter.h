// The focus processor's second step (Potmesil & Chakravarty §3.2): every input sample spreads its channels with
// its PSF table into the output pixels it reaches; each pixel keeps the numerators of eq. 22 and their common
// denominator, and divides at the end.
#pragma once
#include <OpenImageIO/imagebuf.h>

#include <cstdint>
#include <functional>
#include <vector>

#include "focus/psf_bank.h"

namespace focus::detail {

/// Channels spread with one bank's tables and sharing one eq. 22 denominator.
struct ChannelGroup {
    std::vector<int> channels;
    const PsfBank* bank = nullptr;
};

/// The tables a sample spreads with in one group: one (nearest) or two (linear), each with its weight.
struct SampleKernel {
    const PsfTable* table[2] = {nullptr, nullptr};
    float weight[2] = {0.0f, 0.0f};

    bool skipped() const { return table[0] == nullptr; }  ///< no usable depth: the sample spreads nothing
};

/// The input samples on their (supersampled) grid with everything the scatter needs, computed once.
struct SampleField {
    OIIO::ROI window;                   ///< input pixels, absolute coordinates
    int supersample = 1;                ///< input samples per output pixel along each axis
    int channels = 0;                   ///< values per sample
    std::vector<float> values;          ///< row-major, channels interleaved
    std::vector<SampleKernel> kernels;  ///< groups per sample, group-minor
    std::vector<uint8_t> inFront;       ///< 1 where the signed CoC is negative (the sample is before the focus plane)
    int maxTableRadius = 0;             ///< largest radius of any sample's table: how far a sample reaches

    size_t sampleIndex(int x, int y) const
    {
        return size_t(y - window.ybegin) * size_t(window.width()) + size_t(x - window.xbegin);
    }
};

/// floor(a / b) for b > 0: the output pixel of an input sample, also left of the origin.
inline int floorDiv(int a, int b) { return a >= 0 ? a / b : -((-a + b - 1) / b); }

struct ScatterJob {
    const SampleField* field = nullptr;
    const std::vector<ChannelGroup>* groups = nullptr;
    OIIO::ROI region;        ///< output pixels to compute, absolute output coordinates
    int outputChannels = 0;  ///< floats per pixel of the output buffer
    bool normalize = true;   ///< eq. 22's division; false keeps the numerators (flux-preserving)
    std::function<void(float)> progress;  ///< called from the calling thread only
    int nthreads = 0;
};

/// out (region.npixels() × outputChannels floats, row-major over region) ← eq. 22 for every grouped channel;
/// the other channels of `out` are left as they are. The result does not depend on nthreads, bit for bit.
void scatter(const ScatterJob& job, float* out);

}  // namespace focus::detail
