#include "focus/defocus.h"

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

bool isDataChannel(const std::string& channelName)
{
    // The last component names the quantity: "Z", "depth.Z", "ZBack", "id", "objectId", "object_id", "mask.ID";
    // cryptomatte layers hold id hashes and coverage.
    const std::string last = channelName.substr(channelName.rfind('.') + 1);
    const std::string lower = OIIO::Strutil::lower(last);
    return lower == "z" || lower == "zback" || lower == "depth" || lower == "id"
           || OIIO::Strutil::ends_with(lower, "_id") || OIIO::Strutil::ends_with(last, "Id")
           || OIIO::Strutil::ends_with(last, "ID") || OIIO::Strutil::istarts_with(channelName, "crypto");
}

double sampleCocRadius_px(const Lens& lens, double sceneDepth, int inputWidth_px, int supersample)
{
    if (!std::isfinite(sceneDepth) || !(sceneDepth > 0.0))
        return std::numeric_limits<double>::quiet_NaN();
    const double diameter_px = signedCircleOfConfusion_px(lens, sceneToMillimetres(lens, sceneDepth), inputWidth_px);
    return std::isfinite(diameter_px) ? 0.5 * diameter_px / supersample : std::numeric_limits<double>::quiet_NaN();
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
    detail::passThroughDataChannels(field, job.region, detail::dataChannels(inSpec, coc.depthChannel),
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

}  // namespace

bool defocus(OIIO::ImageBuf& dst, const OIIO::ImageBuf& src, const Lens& lens, const DefocusOptions& options,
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

}  // namespace focus
