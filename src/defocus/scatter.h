// The focus processor's second step (Potmesil & Chakravarty §3.2): every input sample spreads its channels with
// its PSF table into the output pixels it reaches; each pixel keeps the numerators of eq. 22 and their common
// denominator, and divides at the end.
#pragma once
#include <OpenImageIO/imagebuf.h>

#include <cstdint>
#include <functional>
#include <vector>

#include "focus/psf_bank.h"
#include "util/roi_index.h"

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
        return pixelIndex(window, x, y);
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

/// Output rows per band: a band's accumulators (rows × width × planes floats) stay in cache.
constexpr int kBandRows = 16;

inline int bandCount(const OIIO::ROI& region) { return (region.height() + kBandRows - 1) / kBandRows; }

/// Runs band(b) for every band of the region on nthreads threads (OIIO paropt), reporting the fraction of bands
/// done to `progress` (may be empty) from the calling thread only.
void forEachBand(const OIIO::ROI& region, int nthreads, const std::function<void(float)>& progress,
                 const std::function<void(int)>& band);

/// Accumulator planes over one band of output rows, zeroed on construction. The floats live in `storage`, which
/// the caller keeps from band to band so that the scatter does not fault in fresh pages for every band.
class Band {
public:
    Band(const OIIO::ROI& region, int band, int planes, std::vector<float>& storage);
    /// The planes over an arbitrary rectangle of output pixels (a tile), zeroed likewise.
    Band(const OIIO::ROI& tile, int planes, std::vector<float>& storage);

    float* at(int plane, int x, int y) const
    {
        return data_ + size_t(plane) * planeStride_ + size_t(y - y0) * size_t(x1 - x0) + size_t(x - x0);
    }
    size_t planeStride() const { return planeStride_; }

    const int x0, x1, y0, y1;

private:
    size_t planeStride_;
    float* data_ = nullptr;
};

/// Where each group's planes start in a band: one plane per channel and, with a denominator, one for Σh.
struct GroupLayout {
    std::vector<int> firstPlane;
    std::vector<uint8_t> rotatesInFront;  ///< the kernel lacks point symmetry
    int planes = 0;
    size_t widestGroup = 0;
    bool withDenominator = true;

    GroupLayout(const std::vector<ChannelGroup>& groups, bool withDenominator);
};

/// The table a sample at input (x, y) spreads with at `level`: its sub-pixel phase's, or, rotated (in front of
/// focus, kernel without point symmetry), the mirrored phase's, which the spread reads reversed:
/// T'_o(d) = T_{−o}(−d).
const PsfTable& sampleTable(const PsfBank& bank, int level, int x, int y, bool rotated);

/// One table of one sample in group g: the table of `level` times `weight` · values into the group's channel
/// planes and, with a denominator, `weight` · table into its Σh plane. Arguments as for spreadSample.
void spreadLevel(const std::vector<ChannelGroup>& groups, const GroupLayout& layout, size_t g, int level,
                 float weight, int ix, int iy, int s, bool inFront, const float* values, float* scales, Band& band);

/// One sample's terms of eq. 22 in group g: table · value into the group's channel planes and, with a
/// denominator, the table itself into its Σh plane. (ix, iy) is the sample's input position, s input samples
/// per output pixel; values[group.channels[c]] is channel c's value; `scales` holds widestGroup + 1 floats.
void spreadSample(const std::vector<ChannelGroup>& groups, const GroupLayout& layout, size_t g, const SampleLevel& at,
                  int ix, int iy, int s, bool inFront, const float* values, float* scales, Band& band);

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
