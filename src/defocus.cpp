#include "focus/defocus.h"

#include <OpenImageIO/strutil.h>
#include <OpenImageIO/timer.h>

#include <algorithm>
#include <cmath>
#include <limits>

#include "detail/channel_groups.h"
#include "detail/sample_levels.h"
#include "detail/scatter.h"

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
    if (error)
        *error = (requested.empty() ? std::string("no depth channel (Z or depth.Z)")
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

namespace {

bool positiveFinite(double x) { return std::isfinite(x) && x > 0.0; }

/// What defocus() can check before reading a pixel; false with a one-line reason.
bool checkRequest(const OIIO::ImageBuf& src, const Lens& lens, const DefocusOptions& options, std::string* error)
{
    const std::string lensProblem = validateLens(lens);
    if (!src.initialized())
        *error = "no input image";
    else if (src.deep())
        *error = "the input is a deep image; defocus needs a flat one";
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
    return error->empty();
}

/// The input's spec with every size and origin divided by s, in float.
bool outputSpec(const OIIO::ImageSpec& in, int s, OIIO::ImageSpec& out, std::string* error)
{
    for (int v : {in.x, in.y, in.width, in.height, in.full_x, in.full_y, in.full_width, in.full_height})
        if (v % s != 0) {
            *error = OIIO::Strutil::fmt::format(
                "supersample={} needs the image's size and origin to be multiples of {} (data window {}x{}{:+d}{:+d}, "
                "display window {}x{}{:+d}{:+d})",
                s, s, in.width, in.height, in.x, in.y, in.full_width, in.full_height, in.full_x, in.full_y);
            return false;
        }
    out = in;
    out.x /= s, out.y /= s, out.width /= s, out.height /= s;
    out.full_x /= s, out.full_y /= s, out.full_width /= s, out.full_height /= s;
    out.tile_width = out.tile_height = out.tile_depth = 0;
    out.set_format(OIIO::TypeFloat);
    return true;
}

/// True when buf's pixels are local, float and contiguous: they can be read or written in place.
bool hasFloatPixels(const OIIO::ImageBuf& buf)
{
    const OIIO::stride_t pixelBytes = OIIO::stride_t(buf.nchannels()) * OIIO::stride_t(sizeof(float));
    return buf.localpixels() && buf.spec().format == OIIO::TypeFloat && buf.pixel_stride() == pixelBytes
           && buf.scanline_stride() == pixelBytes * buf.spec().width;
}

/// The samples' values: src's own pixels when they are float in memory, else a float copy.
bool readSamples(const OIIO::ImageBuf& src, int supersample, detail::SampleField& field, std::string* error)
{
    field.window = src.roi();
    field.supersample = supersample;
    field.channels = src.nchannels();
    if (hasFloatPixels(src)) {
        field.values = static_cast<const float*>(src.localpixels());
        return true;
    }
    field.ownedValues.resize(field.sampleCount() * size_t(field.channels));
    if (!src.get_pixels(field.window, OIIO::TypeFloat, field.ownedValues.data())) {
        *error = "cannot read the input's pixels: " + src.geterror();
        return false;
    }
    field.values = field.ownedValues.data();
    return true;
}

struct Banks {
    std::vector<PsfBank> banks;
    std::vector<detail::ChannelGroup> groups;
};

/// One bank per wavelength group, covering the field's CoC range (Fig. 10).
bool buildBanks(const OIIO::ImageSpec& inSpec, int depthChannel, const Lens& lens, const DefocusOptions& options,
                const detail::CocRange& range, int nthreads, Banks& banks, std::string* error)
{
    const std::vector<detail::WavelengthGroup> wavelengthGroups = detail::groupChannelsByWavelength(
        inSpec, depthChannel, options.channelWavelengths_nm, options.psf.wavelength_nm);
    PsfBankOptions bankOptions = options.bank;
    bankOptions.subpixelPhases = options.supersample;
    bankOptions.nthreads = nthreads;
    banks.banks.reserve(wavelengthGroups.size());  // the groups point at the banks
    for (const detail::WavelengthGroup& wg : wavelengthGroups) {
        PsfParams params = options.psf;
        params.wavelength_nm = wg.wavelength_nm;
        // The tables are in output pixels, so the PSF sees the output's width (Lommel's v per pixel, eq. 17).
        std::shared_ptr<const Psf> psf = makePsf(params, lens, inSpec.full_width / options.supersample, error);
        if (!psf)
            return false;
        banks.banks.push_back(PsfBank::build(psf, range.minRadius_px, range.maxRadius_px, bankOptions));
        banks.groups.push_back({wg.channels, &banks.banks.back()});
    }
    return true;
}

/// A circle wider than the frame's diagonal spreads each sample thinly over all of it and needs tables of
/// billions of entries: almost always depth in other units than the lens's.
bool checkCocSize(const detail::CocRange& range, const OIIO::ImageSpec& outSpec, const Lens& lens, std::string* error)
{
    const double diagonal_px = std::hypot(double(outSpec.full_width), double(outSpec.full_height));
    if (2.0 * range.maxRadius_px <= diagonal_px)
        return true;
    *error = OIIO::Strutil::fmt::format(
        "the largest circle of confusion ({:.0f} px) is wider than the image's diagonal ({:.0f} px): are the depth "
        "values in {} (the lens's scene units)?",
        2.0 * range.maxRadius_px, diagonal_px, lengthUnitName(lens.sceneUnits));
    return false;
}

/// Data channels of each output pixel from the input sample nearest its centre (input x = s·j + (s − 1)/2).
void passThroughDataChannels(const detail::SampleField& field, const OIIO::ROI& region,
                             const std::vector<int>& channels, const detail::OutputPixels& out)
{
    const int s = field.supersample;
    for (int y = region.ybegin; y < region.yend; ++y)
        for (int x = region.xbegin; x < region.xend; ++x) {
            const size_t sample = field.sampleIndex(x * s + (s - 1) / 2, y * s + (s - 1) / 2);
            float* pixel = out.pixel(region, x, y);
            for (int c : channels)
                pixel[c] = field.values[sample * size_t(field.channels) + size_t(c)];
        }
}

/// dst ready to receive the region: allocated from outSpec when empty (uninitialised pixels when the region
/// covers it all, since every channel of every pixel is then written), else checked to hold the region.
bool prepareDestination(OIIO::ImageBuf& dst, const OIIO::ImageSpec& outSpec, const OIIO::ROI& region)
{
    if (!dst.initialized()) {
        dst.reset(outSpec, region == outSpec.roi() ? OIIO::InitializePixels::No : OIIO::InitializePixels::Yes);
        return true;
    }
    if (dst.nchannels() == outSpec.nchannels && dst.roi().contains(region))
        return true;
    dst.errorfmt("dst ({} channels, {}x{}) cannot hold the defocused region ({} channels, {}x{})", dst.nchannels(),
                 dst.spec().width, dst.spec().height, outSpec.nchannels, region.width(), region.height());
    return false;
}

/// Where the scatter writes: straight into dst when its pixels are float in memory and are not the samples
/// being read (dst may be src), else into `staging`, copied into dst afterwards.
detail::OutputPixels outputPixels(OIIO::ImageBuf& dst, const OIIO::ROI& region, const detail::SampleField& field,
                                  std::vector<float>& staging)
{
    const size_t channels = size_t(dst.nchannels());
    if (hasFloatPixels(dst) && dst.localpixels() != static_cast<const void*>(field.values))
        return {static_cast<float*>(dst.pixeladdr(region.xbegin, region.ybegin)), channels,
                size_t(dst.scanline_stride()) / sizeof(float)};
    staging.resize(region.npixels() * channels);
    return {staging.data(), channels, size_t(region.width()) * channels};
}

/// The output pixels to compute: `roi` within the output's data window (empty when they do not meet), all channels.
OIIO::ROI outputRegion(const OIIO::ROI& roi, const OIIO::ImageSpec& outSpec)
{
    OIIO::ROI region = roi.defined() ? OIIO::roi_intersection(roi, outSpec.roi()) : outSpec.roi();
    region.xend = std::max(region.xbegin, region.xend);
    region.yend = std::max(region.ybegin, region.yend);
    region.chbegin = 0, region.chend = outSpec.nchannels;
    return region;
}

void recordStats(const Banks& banks, const detail::CocRange& range, double scatterSeconds, DefocusStats& stats)
{
    stats = DefocusStats{};
    for (const PsfBank& bank : banks.banks) {
        stats.bankLevels = std::max(stats.bankLevels, bank.levelCount());
        stats.bankSeconds += bank.buildSeconds();
        stats.maxNeighbourDifference = std::max(stats.maxNeighbourDifference, bank.measuredNeighbourDifference());
        stats.bankBytes += bank.memoryBytes();
    }
    stats.scatterSeconds = scatterSeconds;
    stats.maxCocDiameter_px = 2.0 * range.maxRadius_px;
    stats.samples = range.usable;
    stats.skippedSamples = range.skipped;
}

}  // namespace

bool defocus(OIIO::ImageBuf& dst, const OIIO::ImageBuf& src, const Lens& lens, const DefocusOptions& options,
             OIIO::ROI roi, int nthreads)
{
    std::string error;
    OIIO::ImageSpec outSpec;
    detail::SampleField field;
    if (!checkRequest(src, lens, options, &error) || !outputSpec(src.spec(), options.supersample, outSpec, &error)
        || !readSamples(src, options.supersample, field, &error)) {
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
    Banks banks;
    if (!checkCocSize(range, outSpec, lens, &error)
        || !buildBanks(inSpec, coc.depthChannel, lens, options, range, nthreads, banks, &error)) {
        dst.errorfmt("{}", error);
        return false;
    }

    OIIO::Timer scatterTimer;
    detail::assignLevels(field, coc, banks.groups, nthreads);
    detail::ScatterJob job;
    job.field = &field;
    job.groups = &banks.groups;
    job.region = outputRegion(roi, outSpec);
    job.normalize = options.normalize;
    job.progress = options.progress;
    job.nthreads = nthreads;
    std::vector<float> staging;
    if (!prepareDestination(dst, outSpec, job.region))
        return false;
    job.out = outputPixels(dst, job.region, field, staging);
    detail::scatter(job);
    passThroughDataChannels(field, job.region, detail::dataChannels(inSpec, coc.depthChannel), job.out);
    if (!staging.empty() && !dst.set_pixels(job.region, OIIO::TypeFloat, staging.data()))
        return false;
    if (options.stats)
        recordStats(banks, range, scatterTimer(), *options.stats);
    if (options.progress)
        options.progress(1.0f);
    return true;
}

}  // namespace focus
