// The focus processor's per-sample pass: depth → signed circle of confusion → where it falls on each group's
// ladder of PSF tables (Potmesil & Chakravarty §3.2, "the table nearest to the sample's z' depth").
#pragma once
#include <OpenImageIO/parallel.h>

#include <mutex>
#include <vector>

#include "util/parallel.h"
#include "defocus/scatter.h"
#include "focus/lens.h"

namespace focus::detail {

/// How a sample's depth becomes its CoC radius in output pixels.
struct DepthToCoc {
    const Lens* lens = nullptr;
    int depthChannel = -1;
    int inputWidth_px = 0;  ///< full (display) width of the input: the film pitch of the samples

    /// Signed radius, NaN when the sample's depth is unusable.
    double cocRadius_px(const SampleField& field, size_t sample) const;
};

struct CocRange {
    double minRadius_px = 0.0;  ///< smallest |radius| of the usable samples (0 when there are none)
    double maxRadius_px = 0.0;
    long long usable = 0;
    long long skipped = 0;      ///< depth not a positive finite number
};

/// The range of CoC radii in the field: the span the bank's ladder must cover (Fig. 10).
CocRange measureCocRange(const SampleField& field, const DepthToCoc& coc, int nthreads);

/// The radii that fill(first, last, set) inserts into `set` for the items [begin, end), in parallel chunks, each
/// into a set of its own merged into the result: a set per item would take more memory than the items.
template <class Fill>
CocRadiusSet gatherCocRadii(int64_t begin, int64_t end, double maxRadius_px, int nthreads, Fill&& fill)
{
    CocRadiusSet all(maxRadius_px);
    std::mutex merging;
    OIIO::parallel_for_chunked(begin, end, 0, [&](int64_t first, int64_t last) {
        CocRadiusSet chunk(maxRadius_px);
        fill(first, last, chunk);
        const std::lock_guard<std::mutex> lock(merging);
        all.merge(chunk);
    }, parallelItems(nthreads));
    return all;
}

/// The |CoC radii| of the field's usable samples, kept up to maxRadius_px: what the banks need to serve.
CocRadiusSet measureCocRadii(const SampleField& field, const DepthToCoc& coc, double maxRadius_px, int nthreads);

/// Largest radius of the tables at levels 0 … highestLevel of `bank`, over every phase: how far a sample reaches.
int largestTableRadius(const PsfBank& bank, int highestLevel);

/// field.levels, inFront and maxTableRadius from each sample's CoC radius.
void assignLevels(SampleField& field, const DepthToCoc& coc, const std::vector<ChannelGroup>& groups, int nthreads);

}  // namespace focus::detail
