#include "defocus/layered_defocus.h"

#include <OpenImageIO/timer.h>

#include <algorithm>
#include <cmath>

#include "defocus/channel_groups.h"
#include "defocus/setup.h"
#include "defocus/fft_layers.h"
#include "defocus/fragments.h"
#include "defocus/infill.h"
#include "defocus/layer_composite.h"
#include "samples/sample_bands.h"
#include "focus/samples.h"
#include "defocus/opacity.h"
#include "util/heap.h"

namespace focus::detail {

namespace {

/// The fragments' channels: the samples' colour and alpha ones, then coc and the focus matte when asked.
OIIO::ImageSpec fragmentSpec(const OIIO::ImageSpec& samples, const DefocusOptions& options, FragmentChannels& ch)
{
    OIIO::ImageSpec spec(1, 1, 0, OIIO::TypeFloat);
    spec.channelnames.assign(samples.channelnames.begin(), samples.channelnames.end() - 2);  // less Z, ZBack
    ch.colour = int(spec.channelnames.size());
    ch.coc = options.cocChannel;
    ch.matte = options.focusMatte;
    if (ch.coc)
        spec.channelnames.push_back("coc");
    if (ch.matte)
        spec.channelnames.push_back("focus");
    spec.nchannels = int(spec.channelnames.size());
    ch.alpha = samples.alpha_channel;
    ch.alphaOf = alphaChannels(spec, spec.nchannels, ch.alpha);
    return spec;
}

/// The output: over the union of src's data and display windows (divided by s) — the whole display window,
/// which a blur reaches past a cropped data window into, and the overscan around it, kept as eq. 22 keeps it —
/// float; for flat src its channels, for deep src the fragments' colour and alpha ones (less an A that src
/// lacked), then coc and focus. outputChannel maps each fragment channel to its output channel.
bool layeredOutputSpec(const OIIO::ImageBuf& src, const OIIO::ImageSpec& fragments, const FragmentChannels& ch,
                       int supersample, OIIO::ImageSpec& out, std::vector<int>& outputChannel, std::string* error)
{
    if (!outputSpec(src.spec(), supersample, out, error))
        return false;
    const OIIO::ROI covered = OIIO::roi_union(out.roi(), out.roi_full());
    out.x = covered.xbegin, out.y = covered.ybegin, out.width = covered.width(), out.height = covered.height();
    std::vector<std::string> names;
    if (!src.deep())
        names = src.spec().channelnames;
    const bool addedAlpha = src.spec().channelindex(fragments.channelnames[size_t(ch.alpha)]) < 0;
    outputChannel.clear();
    for (int c = 0; c < fragments.nchannels; ++c) {
        const std::string& name = fragments.channelnames[size_t(c)];
        if (c == ch.alpha && addedAlpha) {
            outputChannel.push_back(-1);
            continue;
        }
        const auto it = std::find(names.begin(), names.end(), name);
        outputChannel.push_back(int(it - names.begin()));
        if (it == names.end())
            names.push_back(name);
    }
    out.nchannels = int(names.size());
    out.channelnames = names;
    out.alpha_channel = addedAlpha ? -1 : outputChannel[size_t(ch.alpha)];
    if (src.deep())
        out.z_channel = -1;
    out.set_format(OIIO::TypeFloat);
    return true;
}

void recordLayeredStats(const FragmentField& field, const Banks& banks, const BandStats& samples,
                        const RadiusRange& radii, DefocusStats& stats)
{
    stats.samples = samples.samples.samples;
    stats.skippedSamples = samples.samples.skipped;
    stats.splitEdges = samples.splitEdges;
    stats.maxCocDiameter_px = 2.0 * radii.max_px;
    stats.fragments = field.fragments;
    stats.filledFragments = field.fills;
    recordBankStats(banks, stats);
}

/// Data channels of a flat src, from the pinhole samples, as eq. 22 carries them.
bool passThroughFlatData(const OIIO::ImageBuf& src, const DefocusOptions& options, const OIIO::ROI& region,
                         const OutputPixels& out, int nthreads, std::string* error)
{
    SampleField field;
    const int depthChannel = findDepthChannel(src.spec(), options.depthChannel, error);
    if (depthChannel < 0 || !readSamples(src, options.supersample, field, error))
        return false;
    passThroughDataChannels(field, region, dataChannels(src.spec(), depthChannel, options.data), depthChannel, out,
                            nthreads);
    return true;
}

/// One layered refocus, step by step: the input as tidy samples, the samples as fragments in slabs (with the
/// estimates of what the input lacks), the slabs spread and composited into the output.
class LayeredRun {
public:
    LayeredRun(const OIIO::ImageBuf& src, const Lens& lens, const DefocusOptions& options, int nthreads)
        : src_(src), lens_(lens), options_(options), nthreads_(nthreads),
          coc_(lens, src.spec().full_width, options.supersample),
          slabs_(options.slabWidth_px, options.slabRelativeWidth),
          bands_(src, lens, {options.depthChannel, options.depth, options.data},
                 src.deep() || !options.inFill ? nullptr : &coc_,
                 &slabs_)
    {
    }

    /// The samples counted (flat edges split), the output's spec and the range of circles; false with `error`.
    bool prepareSamples(std::string& error)
    {
        if (!bands_.prepare(error))
            return false;
        fragmentSpec_ = fragmentSpec(bands_.spec(), options_, channels_);
        const DepthOfField dof = depthOfField(lens_);
        const double unit_mm = millimetresPer(lens_.sceneUnits);
        settings_ = {&coc_, &slabs_, channels_, dof.near_mm / unit_mm, dof.far_mm / unit_mm, options_.supersample};
        if (!countFragments(bands_, settings_, census_, nthreads_, error))
            return false;
        radii_ = census_.radii;
        sampleStats_ = census_.samples;
        stats_.sampleSeconds = timer_.lap();
        return layeredOutputSpec(src_, fragmentSpec_, channels_, options_.supersample, outSpec_, outputChannel_,
                                 &error)
               && checkCocSize(radii_.max_px, outSpec_, lens_, &error);
    }

    /// The fragments of every slab, in-filled where the input says nothing; false with `error`.
    bool sortIntoSlabs(std::string& error)
    {
        const int s = options_.supersample;
        if (!buildFragments(bands_, settings_, std::move(census_), int(std::ceil(radii_.max_px * s)) + s, field_,
                            nthreads_, error))
            return false;
        stats_.fragmentSeconds = timer_.lap();
        if (options_.inFill)
            inFill(field_, options_.coarsestCell_px, nthreads_, options_.releaseFreedMemory);
        stats_.slabs = int(std::count_if(field_.slabs.begin(), field_.slabs.end(),
                                         [](const SlabFragments& s) { return s.size() > 0; }));  // the fft spends them
        field_.releaseRecords();
        if (options_.releaseFreedMemory)
            releaseFreedHeap();  // the in-fill's grid (and the records, when no in-fill freed them), before the banks
        stats_.inFillSeconds = timer_.lap();
        return true;
    }

    /// dst's region ← the slabs spread with their tables and composited; false with `error` (empty when the
    /// error is already on dst).
    bool composite(OIIO::ImageBuf& dst, OIIO::ROI roi, std::string& error)
    {
        // Only the tables the fragments use are integrated, except where the fft merges neighbouring levels
        // (fftMergedLevels), which must then be the ladder's neighbours.
        const bool merging = options_.method == DefocusMethod::Fft && options_.fftMergedLevels > 0;
        const CocRadiusSet served = merging ? CocRadiusSet() : fragmentRadii(field_, radii_.max_px, nthreads_);
        if (!buildBanks(fragmentSpec_, -1, outSpec_.full_width, lens_, options_, radii_.min_px, radii_.max_px,
                        merging ? nullptr : &served, nthreads_, banks_, &error))
            return false;
        timer_.lap();
        assignFragmentLevels(field_, banks_.groups, nthreads_);
        if (options_.releaseFreedMemory)
            releaseFreedHeap();  // the fragments' radii, before the output and the spread's scratch
        LayerJob job;
        job.field = &field_;
        job.groups = &banks_.groups;
        job.region = outputRegion(roi, outSpec_.roi(), outSpec_);
        job.window = outSpec_.roi();
        job.outputChannel = outputChannel_;
        job.unpremultiplied = channels_.coc ? channels_.colour : -1;
        job.progress = options_.progress;
        job.nthreads = nthreads_;
        // With the in-fill, what the samples do not hold is estimated; where every sample is opaque, so is the
        // output (opacity.h). Without it, what is unknown stays uncovered, as asked.
        std::vector<uint8_t> opaque;
        if (options_.inFill) {
            const int s = options_.supersample;
            opaque = opaqueSupport(src_, s, job.region, int(std::ceil(radii_.max_px * s)) + s, options_.data,
                                   nthreads_);
            job.opaque = &opaque;
        }
        std::vector<float> staging;
        if (!prepareDestination(dst, outSpec_, job.region))
            return false;
        job.out = outputPixels(dst, job.region, src_.deep() ? nullptr : src_.localpixels(), staging);
        if (options_.method == DefocusMethod::Fft)
            stats_.fftKernels = compositeLayersFft(job, options_.fftMergedLevels, options_.coarsestCell_px);
        else
            compositeLayers(job);
        if (!src_.deep() && !passThroughFlatData(src_, options_, job.region, job.out, nthreads_, &error))
            return false;
        if (!staging.empty() && !dst.set_pixels(job.region, OIIO::TypeFloat, staging.data()))
            return false;
        stats_.scatterSeconds = timer_.lap();
        return true;
    }

    DefocusStats stats() const
    {
        DefocusStats stats = stats_;
        recordLayeredStats(field_, banks_, sampleStats_, radii_, stats);
        return stats;
    }

private:
    const OIIO::ImageBuf& src_;
    const Lens& lens_;
    const DefocusOptions& options_;
    const int nthreads_;
    const DepthCoc coc_;
    const SlabScale slabs_;
    OIIO::Timer timer_;
    SampleBands bands_;
    FragmentSettings settings_;
    FragmentCensus census_;
    BandStats sampleStats_;
    FragmentChannels channels_;
    OIIO::ImageSpec fragmentSpec_, outSpec_;
    std::vector<int> outputChannel_;
    RadiusRange radii_;
    FragmentField field_;
    Banks banks_;
    DefocusStats stats_;
};

}  // namespace

bool defocusLayered(OIIO::ImageBuf& dst, const OIIO::ImageBuf& src, const Lens& lens, const DefocusOptions& options,
                    OIIO::ROI roi, int nthreads)
{
    if (options.progress)
        options.progress(0.0f);
    LayeredRun run(src, lens, options, nthreads);
    std::string error;
    if (!run.prepareSamples(error)) {
        dst.errorfmt("{}", error);
        return false;
    }
    if (!run.sortIntoSlabs(error) || !run.composite(dst, roi, error)) {
        if (!error.empty())
            dst.errorfmt("{}", error);
        return false;
    }
    if (options.stats)
        *options.stats = run.stats();
    if (options.progress)
        options.progress(1.0f);
    return true;
}

}  // namespace focus::detail
