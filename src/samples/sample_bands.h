// The input's tidy samples a band of rows at a time: toDeepSamples of the band and, for a flat image whose edges
// are split, one row of neighbours either side for splitMixedEdges. The layered defocus reads its samples twice
// — once to measure and count, once to write the fragments where they belong — instead of holding a deep copy of
// the whole frame, which for a flat frame is nearly twice the frame's own size (and twice that while built).
#pragma once
#include <OpenImageIO/imagebuf.h>

#include <functional>
#include <string>

#include "defocus/slabs.h"
#include "focus/samples.h"

namespace focus::detail {

struct BandStats {
    SampleStats samples;      ///< of the bands' own rows
    long long splitEdges = 0; ///< pixels splitMixedEdges split
};

class SampleBands {
public:
    /// Bands of src's data window, converted by toDeepSamples with `options`; with `coc` and `slabs` given, the
    /// mixed edges of a flat src are split too (splitMixedEdges).
    SampleBands(const OIIO::ImageBuf& src, const Lens& lens, const SampleOptions& options,
                const DepthCoc* coc = nullptr, const SlabScale* slabs = nullptr);

    /// The samples' spec (channels, alpha) from the first band; false with `error` when src cannot be converted.
    bool prepare(std::string& error);
    const OIIO::ImageSpec& spec() const { return spec_; }
    /// The pixels the bands cover: src's data window.
    const OIIO::ROI& window() const { return window_; }

    /// The samples of one band: `samples` holds rows [ybegin, yend) of the window, and may hold a row either side
    /// (the edge split's neighbours) that belong to the next bands.
    using Visit = std::function<void(const OIIO::ImageBuf& samples, int ybegin, int yend)>;
    /// visit() for every band, the bands shared between the threads (each converted on one). `stats`, when
    /// given, ← the samples of the bands' own rows and the pixels split. False with `error`.
    bool forEach(const Visit& visit, int nthreads, std::string& error, BandStats* stats = nullptr) const;

private:
    bool convert(OIIO::ImageBuf& samples, int ybegin, int yend, SampleStats* stats, std::string& error) const;
    int halo() const { return coc_ && !src_.deep() ? 1 : 0; }

    const OIIO::ImageBuf& src_;
    const Lens& lens_;
    const SampleOptions options_;
    const DepthCoc* coc_;
    const SlabScale* slabs_;
    OIIO::ImageSpec spec_;
    OIIO::ROI window_;
};

}  // namespace focus::detail
