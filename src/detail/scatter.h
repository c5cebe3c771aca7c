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

/// Where a sample's CoC radius falls on one group's ladder (PsfBank::locate); level < 0: the sample has no
/// usable depth and spreads nothing.
struct SampleLevel {
    int32_t level = -1;
    float upperWeight = 0.0f;
};

/// The input samples on their (supersampled) grid with everything the scatter needs, computed once.
struct SampleField {
    OIIO::ROI window;                 ///< input pixels, absolute coordinates
    int supersample = 1;              ///< input samples per output pixel along each axis
    int channels = 0;                 ///< values per sample
    const float* values = nullptr;    ///< row-major, channels interleaved: the input's own pixels or ownedValues
    std::vector<float> ownedValues;   ///< a float copy when the input's pixels cannot be read in place
    std::vector<SampleLevel> levels;  ///< groups per sample, group-minor
    std::vector<uint8_t> inFront;     ///< 1 where the signed CoC is negative (the sample is before the focus plane)
    int maxTableRadius = 0;           ///< largest radius of any table a sample uses: how far a sample reaches

    size_t sampleIndex(int x, int y) const
    {
        return size_t(y - window.ybegin) * size_t(window.width()) + size_t(x - window.xbegin);
    }
    size_t sampleCount() const { return size_t(window.width()) * size_t(window.height()); }
};

/// Float pixels of the output region, wherever they live (dst's own memory or a staging buffer).
struct OutputPixels {
    float* origin = nullptr;  ///< the region's first pixel
    size_t pixelStride = 0;   ///< floats
    size_t rowStride = 0;     ///< floats

    float* pixel(const OIIO::ROI& region, int x, int y) const
    {
        return origin + size_t(y - region.ybegin) * rowStride + size_t(x - region.xbegin) * pixelStride;
    }
};

/// floor(a / b) for b > 0: the output pixel of an input sample, also left of the origin.
inline int floorDiv(int a, int b) { return a >= 0 ? a / b : -((-a + b - 1) / b); }

struct ScatterJob {
    const SampleField* field = nullptr;
    const std::vector<ChannelGroup>* groups = nullptr;
    OIIO::ROI region;        ///< output pixels to compute, absolute output coordinates
    OutputPixels out;
    bool normalize = true;   ///< eq. 22's division; false keeps the numerators (flux-preserving)
    std::function<void(float)> progress;  ///< called from the calling thread only
    int nthreads = 0;
};

/// job.out ← eq. 22 for every grouped channel of the region; the other channels are left as they are. The result
/// does not depend on nthreads, bit for bit.
void scatter(const ScatterJob& job);

}  // namespace focus::detail
