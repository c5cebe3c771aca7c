#include "detail/layered_defocus.h"

#include <OpenImageIO/deepdata.h>
#include <OpenImageIO/parallel.h>
#include <OpenImageIO/timer.h>

#include <algorithm>
#include <cmath>

#include "detail/channel_groups.h"
#include "detail/defocus_setup.h"
#include "detail/edge_split.h"
#include "detail/fft_layers.h"
#include "detail/fragments.h"
#include "detail/infill.h"
#include "detail/layer_composite.h"
#include "detail/parallel.h"
#include "focus/samples.h"

namespace focus::detail {

namespace {

struct RadiusRange {
    double min_px = 0.0, max_px = 0.0;
};

/// The |CoC radius| range of every sample's front and back: the span the banks' ladders must cover.
RadiusRange measureRadii(const OIIO::ImageBuf& samples, const DepthCoc& coc, int nthreads)
{
    const OIIO::DeepData& deep = *samples.deepdata();
    const int zc = deep.Z_channel(), zbc = deep.Zback_channel();
    const OIIO::ROI w = samples.roi();
    std::vector<RadiusRange> rows(size_t(w.height()), RadiusRange{INFINITY, 0.0});
    OIIO::parallel_for(int64_t(w.ybegin), int64_t(w.yend), [&](int64_t y) {
        RadiusRange& row = rows[size_t(y - w.ybegin)];
        for (int x = w.xbegin; x < w.xend; ++x) {
            const int64_t p = samples.pixelindex(x, int(y), 0);
            for (int s = 0; s < deep.samples(p); ++s)
                for (int c : {zc, zbc}) {
                    const double r = std::abs(coc.radius_px(deep.deep_value(p, c, s)));
                    row.min_px = std::min(row.min_px, r);
                    row.max_px = std::max(row.max_px, r);
                }
        }
    }, parallelItems(nthreads));
    RadiusRange range{INFINITY, 0.0};
    for (const RadiusRange& row : rows)
        range.min_px = std::min(range.min_px, row.min_px), range.max_px = std::max(range.max_px, row.max_px);
    if (!std::isfinite(range.min_px))
        range.min_px = 0.0;
    return range;
}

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

/// The output: src's display window (divided by s), float; for flat src its channels, for deep src the
/// fragments' colour and alpha ones (less an A that src lacked), then coc and focus. outputChannel maps each
/// fragment channel to its output channel.
bool layeredOutputSpec(const OIIO::ImageBuf& src, const OIIO::ImageSpec& fragments, const FragmentChannels& ch,
                       int supersample, OIIO::ImageSpec& out, std::vector<int>& outputChannel, std::string* error)
{
    if (!outputSpec(src.spec(), supersample, out, error))
        return false;
    out.x = out.full_x, out.y = out.full_y, out.width = out.full_width, out.height = out.full_height;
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

void recordLayeredStats(const FragmentField& field, const Banks& banks, const SampleStats& samples,
                        const RadiusRange& radii, DefocusStats& stats)
{
    stats.samples = samples.samples;
    stats.skippedSamples = samples.skipped;
    stats.maxCocDiameter_px = 2.0 * radii.max_px;
    stats.fragments = field.fragments;
    stats.filledFragments = field.fills;
    stats.slabs = int(std::count_if(field.slabs.begin(), field.slabs.end(),
                                    [](const SlabFragments& s) { return s.size() > 0; }));
    recordBankStats(banks, stats);
}

/// Data channels of a flat src, from the pinhole samples, as eq. 22 carries them.
bool passThroughFlatData(const OIIO::ImageBuf& src, const DefocusOptions& options, const OIIO::ROI& region,
                         const OutputPixels& out, std::string* error)
{
    SampleField field;
    const int depthChannel = findDepthChannel(src.spec(), options.depthChannel, error);
    if (depthChannel < 0 || !readSamples(src, options.supersample, field, error))
        return false;
    passThroughDataChannels(field, region, dataChannels(src.spec(), depthChannel), depthChannel, out);
    return true;
}

/// One layered refocus, step by step: the input as tidy samples, the samples as fragments in slabs (with the
/// estimates of what the input lacks), the slabs spread and composited into the output.
class LayeredRun {
public:
    LayeredRun(const OIIO::ImageBuf& src, const Lens& lens, const DefocusOptions& options, int nthreads)
        : src_(src), lens_(lens), options_(options), nthreads_(nthreads),
          coc_(lens, src.spec().full_width, options.supersample),
          slabs_(options.slabWidth_px, options.slabRelativeWidth)
    {
    }

    /// Tidy samples (flat edges split), the output's spec and the range of circles; false with `error`.
    bool prepareSamples(std::string& error)
    {
        if (!toDeepSamples(samples_, src_, lens_, {options_.depthChannel, options_.depth}, &sampleStats_, {},
                           nthreads_)) {
            error = samples_.geterror();
            return false;
        }
        if (!src_.deep() && options_.inFill)
            stats_.splitEdges = splitMixedEdges(samples_, coc_, slabs_, samples_.spec().alpha_channel, nthreads_);
        fragmentSpec_ = fragmentSpec(samples_.spec(), options_, channels_);
        radii_ = measureRadii(samples_, coc_, nthreads_);
        stats_.sampleSeconds = timer_.lap();
        return layeredOutputSpec(src_, fragmentSpec_, channels_, options_.supersample, outSpec_, outputChannel_,
                                 &error)
               && checkCocSize(radii_.max_px, outSpec_, lens_, &error);
    }

    /// The fragments of every slab, in-filled where the input says nothing.
    void sortIntoSlabs()
    {
        const int s = options_.supersample;
        const DepthOfField dof = depthOfField(lens_);
        const double unit_mm = millimetresPer(lens_.sceneUnits);
        const FragmentSettings settings{&coc_, &slabs_, channels_, dof.near_mm / unit_mm, dof.far_mm / unit_mm,
                                        int(std::ceil(radii_.max_px * s)) + s, s};
        buildFragments(samples_, settings, field_, nthreads_);
        samples_.clear();  // the fragments hold all of it now: free the samples before the in-fill grows them
        stats_.fragmentSeconds = timer_.lap();
        if (options_.inFill)
            inFill(field_, nthreads_);
        stats_.inFillSeconds = timer_.lap();
    }

    /// dst's region ← the slabs spread with their tables and composited; false with `error` (empty when the
    /// error is already on dst).
    bool composite(OIIO::ImageBuf& dst, OIIO::ROI roi, std::string& error)
    {
        if (!buildBanks(fragmentSpec_, -1, outSpec_.full_width, lens_, options_, radii_.min_px, radii_.max_px,
                        nthreads_, banks_, &error))
            return false;
        timer_.lap();
        assignFragmentLevels(field_, banks_.groups, nthreads_);
        LayerJob job;
        job.field = &field_;
        job.groups = &banks_.groups;
        job.region = outputRegion(roi, outSpec_.roi(), outSpec_);
        job.window = outSpec_.roi();
        job.outputChannel = outputChannel_;
        job.unpremultiplied = channels_.coc ? channels_.colour : -1;
        job.progress = options_.progress;
        job.nthreads = nthreads_;
        std::vector<float> staging;
        if (!prepareDestination(dst, outSpec_, job.region))
            return false;
        job.out = outputPixels(dst, job.region, src_.deep() ? nullptr : src_.localpixels(), staging);
        if (options_.method == DefocusMethod::Fft)
            stats_.fftKernels = compositeLayersFft(job, options_.fftMergedLevels);
        else
            compositeLayers(job);
        if (!src_.deep() && !passThroughFlatData(src_, options_, job.region, job.out, &error))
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
    OIIO::ImageBuf samples_;
    SampleStats sampleStats_;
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
    run.sortIntoSlabs();
    if (!run.composite(dst, roi, error)) {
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
