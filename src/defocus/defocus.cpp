#include "focus/defocus.h"

#include <OpenImageIO/imagebufalgo.h>
#include <OpenImageIO/strutil.h>
#include <OpenImageIO/timer.h>

#include <algorithm>
#include <cmath>
#include <limits>

#include "defocus/channel_groups.h"
#include "defocus/setup.h"
#include "defocus/layered_defocus.h"
#include "defocus/sample_levels.h"
#include "defocus/scatter.h"
#include "focus/camera.h"
#include "math/fft_float.h"
#include "samples/layers.h"

namespace focus {

int findDepthChannel(const OIIO::ImageSpec& spec, const std::string& requested, std::string* error)
{
    const std::vector<std::string> candidates = requested.empty() ? std::vector<std::string>{"Z", "depth.Z"}
                                                                  : std::vector<std::string>{requested};
    for (const std::string& name : candidates) {
        const int index = spec.channelindex(name);
        if (index >= 0)
            return index;
    }
    for (int c = 0; requested.empty() && c < spec.nchannels; ++c)
        if (OIIO::Strutil::ends_with(spec.channel_name(c), ".Z"))
            return c;
    if (error)
        *error = (requested.empty() ? std::string("no depth channel (Z or depth.Z, or any *.Z)")
                                    : "no depth channel \"" + requested + "\"")
                 + " among the channels " + OIIO::Strutil::join(spec.channelnames, ", ");
    return -1;
}

double sampleCocRadius_px(const Lens& lens, double sceneDepth, int inputWidth_px, int supersample)
{
    if (!std::isfinite(sceneDepth) || !(sceneDepth > 0.0))
        return std::numeric_limits<double>::quiet_NaN();
    const double diameter_px = signedCircleOfConfusion_px(lens, sceneToMillimetres(lens, sceneDepth), inputWidth_px);
    return std::isfinite(diameter_px) ? 0.5 * diameter_px / supersample : std::numeric_limits<double>::quiet_NaN();
}

const char* defocusMethodName(DefocusMethod method)
{
    switch (method) {
    case DefocusMethod::Layered: return "layered";
    case DefocusMethod::Potmesil: return "potmesil";
    case DefocusMethod::Fft: return "fft";
    }
    return "";
}

const char* fftEngineDescription()
{
    static const std::string description = detail::haveFftw()
                                               ? std::string(detail::fftEngineName(detail::FftEngine::Fftw))
                                                     + " (GPL-2+: a binary holding it is distributed under the GPL)"
                                               : "built-in";
    return description.c_str();
}

std::optional<DefocusMethod> parseDefocusMethod(const std::string& name)
{
    if (name == "layered") return DefocusMethod::Layered;
    if (name == "potmesil") return DefocusMethod::Potmesil;
    if (name == "fft") return DefocusMethod::Fft;
    return std::nullopt;
}

namespace {

bool positiveFinite(double x) { return std::isfinite(x) && x > 0.0; }

/// What defocus() can check before reading a pixel; false with a one-line reason.
bool checkRequest(const OIIO::ImageBuf& src, const Lens& lens, const DefocusOptions& options, std::string* error)
{
    const std::string lensProblem = validateLens(lens);
    const bool potmesil = options.method == DefocusMethod::Potmesil;
    if (!src.initialized())
        *error = "no input image";
    else if (src.deep() && potmesil)
        *error = "the input is a deep image; method=potmesil needs a flat one (method=layered or fft takes both)";
    else if (!lensProblem.empty())
        *error = "lens: " + lensProblem;
    else if (options.supersample < 1)
        *error = "supersample must be at least 1 (got " + std::to_string(options.supersample) + ")";
    else if (!positiveFinite(options.bank.maxNeighbourDifference))
        *error = "the bank's neighbour difference bound must be a positive number";
    else if (!options.channelWavelengths_nm.empty() && options.psf.kind != PsfKind::Lommel)
        *error = "per-channel wavelengths apply to the lommel PSF only";
    else if (!options.channelWavelengths_nm.empty() && options.channelWavelengths_nm.size() != 3)
        *error = "per-channel wavelengths need three values (R, G, B)";
    else if (!std::all_of(options.channelWavelengths_nm.begin(), options.channelWavelengths_nm.end(), positiveFinite))
        *error = "per-channel wavelengths must be positive numbers of nm";
    else if (potmesil && (options.cocChannel || options.focusMatte))
        *error = "the coc and focus-matte outputs come with method=layered or fft";
    else if (!positiveFinite(options.slabWidth_px) || !positiveFinite(options.slabRelativeWidth))
        *error = "the slab widths must be positive numbers";
    else if (options.fftMergedLevels < 0)
        *error = "the merged table levels of method=fft must not be negative";
    else if (options.coarsestCell_px < 1 || options.coarsestCell_px > 16 || !detail::isPowerOfTwo(options.coarsestCell_px))
        *error = "the coarsest cell must be 1, 2, 4, 8 or 16 px";
    else
        *error = validateDepthInterpretation(options.depth);
    return error->empty();
}

/// Eq. 22 over a flat image whose depth is planar in the lens's units.
bool defocusPotmesil(OIIO::ImageBuf& dst, const OIIO::ImageBuf& src, const Lens& lens, const DefocusOptions& options,
                     OIIO::ROI roi, int nthreads)
{
    std::string error;
    OIIO::ImageSpec outSpec;
    detail::SampleField field;
    if (!detail::outputSpec(src.spec(), options.supersample, outSpec, &error)
        || !detail::readSamples(src, options.supersample, field, &error)) {
        dst.errorfmt("{}", error);
        return false;
    }
    const OIIO::ImageSpec inSpec = src.spec();  // src may be dst, which is written in place of it below
    const detail::DepthToCoc coc{&lens, findDepthChannel(inSpec, options.depthChannel, &error), inSpec.full_width};
    if (coc.depthChannel < 0) {
        dst.errorfmt("{}", error);
        return false;
    }
    if (options.progress)
        options.progress(0.0f);
    const detail::CocRange range = detail::measureCocRange(field, coc, nthreads);
    const CocRadiusSet served = detail::measureCocRadii(field, coc, range.maxRadius_px, nthreads);
    detail::Banks banks;
    if (!detail::checkCocSize(range.maxRadius_px, outSpec, lens, &error)
        || !detail::buildBanks(inSpec, coc.depthChannel, inSpec.full_width / options.supersample, lens, options,
                               range.minRadius_px, range.maxRadius_px, &served, nthreads, banks, &error)) {
        dst.errorfmt("{}", error);
        return false;
    }

    OIIO::Timer scatterTimer;
    detail::assignLevels(field, coc, banks.groups, nthreads);
    detail::ScatterJob job;
    job.field = &field;
    job.groups = &banks.groups;
    job.region = detail::outputRegion(roi, outSpec.roi(), outSpec);
    job.normalize = options.normalize;
    job.progress = options.progress;
    job.nthreads = nthreads;
    std::vector<float> staging;
    if (!detail::prepareDestination(dst, outSpec, job.region))
        return false;
    job.out = detail::outputPixels(dst, job.region, field.values, staging);
    detail::scatter(job);
    detail::passThroughDataChannels(field, job.region, detail::dataChannels(inSpec, coc.depthChannel, options.data),
                                    coc.depthChannel, job.out, nthreads);
    if (!staging.empty() && !dst.set_pixels(job.region, OIIO::TypeFloat, staging.data()))
        return false;
    if (options.stats) {
        DefocusStats& stats = *options.stats;
        stats = DefocusStats{};
        detail::recordBankStats(banks, stats);
        stats.scatterSeconds = scatterTimer();
        stats.maxCocDiameter_px = 2.0 * range.maxRadius_px;
        stats.samples = range.usable;
        stats.skippedSamples = range.skipped;
    }
    if (options.progress)
        options.progress(1.0f);
    return true;
}

/// One layer, or a whole image of one layer, through the processor options.method names.
bool defocusLayer(OIIO::ImageBuf& dst, const OIIO::ImageBuf& src, const Lens& lens, const DefocusOptions& options,
                  OIIO::ROI roi, int nthreads)
{
    std::string error;
    if (!checkRequest(src, lens, options, &error)) {
        dst.errorfmt("{}", error);
        return false;
    }
    if (options.method != DefocusMethod::Potmesil)
        return detail::defocusLayered(dst, src, lens, options, roi, nthreads);
    if (options.depth.isIdentity())
        return defocusPotmesil(dst, src, lens, options, roi, nthreads);
    OIIO::ImageBuf planar;
    const int depthChannel = findDepthChannel(src.spec(), options.depthChannel, &error);
    if (depthChannel < 0 || !convertDepth(planar, src, depthChannel, options.depth, lens, {}, nthreads)) {
        dst.errorfmt("{}", depthChannel < 0 ? error : planar.geterror());
        return false;
    }
    return defocusPotmesil(dst, planar, lens, options, roi, nthreads);
}

/// The layer record of a flat `spec` refocused by its channel `depth`: what it spread is all but depth and data.
DefocusStats::Layer layerRecord(const std::string& name, const OIIO::ImageSpec& spec, int depth,
                                const DataChannels& data)
{
    DefocusStats::Layer layer{name, depth >= 0 ? spec.channel_name(depth) : "", {}};
    for (int c = 0; c < spec.nchannels; ++c)
        if (c != depth && !data.contains(spec.channel_name(c)))
            layer.spread.push_back(spec.channel_name(c));
    return layer;
}

/// A layer as messages name it: its prefix, or "(unprefixed)" for channels without one.
std::string layerLabel(const std::string& name) { return name.empty() ? "(unprefixed)" : name; }

std::string layerNames(const std::vector<detail::ChannelLayer>& layers)
{
    std::vector<std::string> names;
    for (const detail::ChannelLayer& l : layers)
        names.push_back(layerLabel(l.name));
    return OIIO::Strutil::join(names, ", ");
}

/// The layers to refocus (options.layer's, or all of them) with the data channels of no layer given to the
/// first; false with *error when a layer is asked for that has no depth, or light belongs to no layer.
bool chooseLayers(const OIIO::ImageSpec& spec, const DefocusOptions& options, std::vector<detail::ChannelLayer>& layers,
                  std::string* error)
{
    std::vector<int> orphans;
    layers = detail::channelLayers(spec, &orphans);
    if (!options.layer.empty()) {
        const auto it = std::find_if(layers.begin(), layers.end(),
                                     [&](const detail::ChannelLayer& l) { return l.name == options.layer; });
        if (it == layers.end()) {
            *error = "no layer \"" + options.layer + "\" with a depth channel of its own (the layers: "
                     + layerNames(layers) + ")";
            return false;
        }
        layers = {*it};
        return true;
    }
    std::vector<std::string> light;
    for (int c : orphans)
        if (!options.data.contains(spec.channel_name(c)))
            light.push_back(spec.channel_name(c));
    if (!light.empty()) {
        *error = "channels " + OIIO::Strutil::join(light, ", ") + " belong to no layer with a depth of its own ("
                 + layerNames(layers) + "): refocus one with layer=NAME, or name a depth with z=CHANNEL";
        return false;
    }
    std::vector<int>& first = layers.front().channels;
    first.insert(first.end(), orphans.begin(), orphans.end());
    std::sort(first.begin(), first.end());
    return true;
}

/// A multi-layer flat image: each chosen layer refocused by its own depth, the results in src's channel order,
/// the channels a processor adds (coc, focus) named after their layer.
bool defocusLayers(OIIO::ImageBuf& dst, const OIIO::ImageBuf& src, const Lens& lens, const DefocusOptions& options,
                   OIIO::ROI roi, int nthreads)
{
    std::vector<detail::ChannelLayer> layers;
    std::string error;
    if (!chooseLayers(src.spec(), options, layers, &error)) {
        dst.errorfmt("{}", error);
        return false;
    }
    DefocusStats total;
    OIIO::ImageBuf all;
    std::vector<std::string> added;
    for (size_t i = 0; i < layers.size(); ++i) {
        const detail::ChannelLayer& layer = layers[i];
        OIIO::ImageBuf part, refocused;
        if (!OIIO::ImageBufAlgo::channels(part, src, int(layer.channels.size()), layer.channels, {}, {}, true,
                                          nthreads)) {
            dst.errorfmt("{}", part.geterror());
            return false;
        }
        DefocusOptions one = options;
        DefocusStats stats;
        one.depthChannel = src.spec().channel_name(layer.depthChannel);
        one.layer.clear();
        one.stats = &stats;
        if (options.progress)
            one.progress = [&, i](float f) { options.progress((float(i) + f) / float(layers.size())); };
        if (!defocusLayer(refocused, part, lens, one, roi, nthreads)) {
            dst.errorfmt("layer {}: {}", layerLabel(layer.name), refocused.geterror());
            return false;
        }
        OIIO::ImageSpec& spec = refocused.specmod();
        for (int c = part.nchannels(); c < spec.nchannels; ++c) {
            spec.channelnames[size_t(c)] = (layer.name.empty() ? "" : layer.name + ".") + spec.channelnames[size_t(c)];
            added.push_back(spec.channelnames[size_t(c)]);
        }
        total.samples += stats.samples, total.skippedSamples += stats.skippedSamples;
        total.maxCocDiameter_px = std::max(total.maxCocDiameter_px, stats.maxCocDiameter_px);
        total.layers.push_back(
            layerRecord(layer.name, part.spec(), part.spec().channelindex(one.depthChannel), options.data));
        if (!all.initialized()) {
            all = std::move(refocused);
            continue;
        }
        OIIO::ImageBuf joined;
        if (!OIIO::ImageBufAlgo::channel_append(joined, all, refocused, {}, nthreads)) {
            dst.errorfmt("{}", joined.geterror());
            return false;
        }
        all = std::move(joined);
    }
    // Back into src's channel order, then what the processors added.
    std::vector<int> order;
    std::vector<std::string> names;
    for (const std::string& name : src.spec().channelnames)
        if (all.spec().channelindex(name) >= 0)
            order.push_back(all.spec().channelindex(name)), names.push_back(name);
    for (const std::string& name : added)
        order.push_back(all.spec().channelindex(name)), names.push_back(name);
    if (!OIIO::ImageBufAlgo::channels(dst, all, int(order.size()), order, {}, names, false, nthreads))
        return false;
    if (options.stats)
        *options.stats = total;
    return true;
}

/// The image's own layers, or the image as one layer.
bool defocusImage(OIIO::ImageBuf& dst, const OIIO::ImageBuf& src, const Lens& lens, const DefocusOptions& options,
                  OIIO::ROI roi, int nthreads)
{
    if (!src.deep() && options.depthChannel.empty()) {
        std::vector<int> orphans;
        if (!options.layer.empty() || detail::channelLayers(src.spec(), &orphans).size() > 1)
            return defocusLayers(dst, src, lens, options, roi, nthreads);
    }
    const OIIO::ImageSpec inSpec = src.spec();  // src may be dst
    if (!defocusLayer(dst, src, lens, options, roi, nthreads))
        return false;
    if (options.stats && !src.deep())
        options.stats->layers = {
            layerRecord("", inSpec, findDepthChannel(inSpec, options.depthChannel, nullptr), options.data)};
    return true;
}

}  // namespace

bool defocus(OIIO::ImageBuf& dst, const OIIO::ImageBuf& src, const Lens& lens, const DefocusOptions& options,
             OIIO::ROI roi, int nthreads)
{
    if (!src.initialized()) {
        dst.errorfmt("no input image");
        return false;
    }
    if (options.data.listed)
        for (const std::string& name : *options.data.listed)
            if (src.spec().channelindex(name) < 0) {
                dst.errorfmt("data channel \"{}\" is not a channel of the image (it has {})", name,
                             OIIO::Strutil::join(src.spec().channelnames, ", "));
                return false;
            }
    DefocusOptions own = options;
    own.psf.aspect = options.psf.aspect / pixelAspectRatio(src.spec());
    // NaN or Inf colour would turn every pixel its PSF reaches into NaN: handled once, before any layer.
    OIIO::ImageBuf finite;
    const int depth = src.deep() ? -1 : findDepthChannel(src.spec(), options.depthChannel, nullptr);
    const long long nonFinite = fixNonFinite(finite, src, depth, options.nonFinite, nthreads, options.data);
    const Lens filmWidth = lensForImage(lens, src.spec().full_width, src.spec().full_height);
    if (!defocusImage(dst, nonFinite > 0 ? finite : src, filmWidth, own, roi, nthreads))
        return false;
    if (options.stats)
        options.stats->nonFiniteSamples = nonFinite;
    // What made the image, for the pipeline downstream (and a later lensFromHeader).
    writeLensAttributes(dst.specmod(), lens);
    dst.specmod().attribute("focus:psf", psfKindName(options.psf.kind));
    dst.specmod().attribute("focus:method", defocusMethodName(options.method));
    return true;
}

}  // namespace focus
