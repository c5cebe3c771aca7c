#include "samples/sample_bands.h"

#include <OpenImageIO/parallel.h>

#include <algorithm>

#include "samples/edge_split.h"
#include "util/parallel.h"

namespace focus::detail {

namespace {

/// Rows per band: small enough that a band's samples stay in cache and the threads share many bands, large
/// enough that the split's neighbour rows (converted twice) cost little.
constexpr int kSampleBandRows = 32;

}  // namespace

SampleBands::SampleBands(const OIIO::ImageBuf& src, const Lens& lens, const SampleOptions& options,
                         const DepthCoc* coc, const SlabScale* slabs)
    : src_(src), lens_(lens), options_(options), coc_(coc), slabs_(slabs), window_(src.roi())
{
    window_.chbegin = 0, window_.chend = 1;
}

bool SampleBands::convert(OIIO::ImageBuf& samples, int ybegin, int yend, SampleStats* stats,
                          std::string& error) const
{
    OIIO::ROI rows = window_;
    rows.ybegin = ybegin, rows.yend = yend;
    rows.chbegin = 0, rows.chend = src_.nchannels();
    if (!toDeepSamples(samples, src_, lens_, options_, stats, rows, 1)) {
        error = samples.geterror();
        return false;
    }
    return true;
}

bool SampleBands::prepare(std::string& error)
{
    OIIO::ImageBuf first;
    if (!convert(first, window_.ybegin, std::min(window_.yend, window_.ybegin + 1), nullptr, error))
        return false;
    spec_ = first.spec();
    spec_.x = window_.xbegin, spec_.y = window_.ybegin;
    spec_.width = window_.width(), spec_.height = window_.height();
    return true;
}

bool SampleBands::forEach(const Visit& visit, int nthreads, std::string& error, BandStats* stats) const
{
    const size_t bands = size_t(std::max(0, (window_.height() + kSampleBandRows - 1) / kSampleBandRows));
    std::vector<BandStats> bandStats(bands);
    std::vector<std::string> errors(bands);
    forEachBalanced(int64_t(bands), nthreads, [&](int64_t b) {
        const int y0 = window_.ybegin + int(b) * kSampleBandRows, y1 = std::min(window_.yend, y0 + kSampleBandRows);
        const int h0 = std::max(window_.ybegin, y0 - halo()), h1 = std::min(window_.yend, y1 + halo());
        BandStats& own = bandStats[size_t(b)];
        OIIO::ImageBuf samples;
        bool converted = convert(samples, h0, h1, stats ? &own.samples : nullptr, errors[size_t(b)]);
        if (converted && stats)  // the neighbour rows are other bands' own: take them out of this band's count
            for (const auto& [r0, r1] : {std::pair(h0, y0), std::pair(y1, h1)}) {
                OIIO::ImageBuf neighbours;
                SampleStats theirs;
                if (r0 < r1 && (converted = convert(neighbours, r0, r1, &theirs, errors[size_t(b)])))
                    own.samples.samples -= theirs.samples, own.samples.skipped -= theirs.skipped;
            }
        if (!converted)
            return;
        if (halo()) {
            OIIO::ROI own_rows = window_;
            own_rows.ybegin = y0, own_rows.yend = y1;
            own.splitEdges = splitMixedEdges(samples, *coc_, *slabs_, samples.spec().alpha_channel, 1, own_rows);
        }
        visit(samples, y0, y1);
    });
    const auto failed = std::find_if(errors.begin(), errors.end(), [](const std::string& e) { return !e.empty(); });
    if (failed != errors.end()) {
        error = *failed;  // the first band's, whichever thread failed first
        return false;
    }
    if (stats) {
        *stats = BandStats{};
        for (const BandStats& s : bandStats) {
            stats->samples.samples += s.samples.samples, stats->samples.skipped += s.samples.skipped;
            stats->splitEdges += s.splitEdges;
        }
    }
    return true;
}

}  // namespace focus::detail
