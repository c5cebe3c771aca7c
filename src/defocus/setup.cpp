#include "defocus/setup.h"

#include <OpenImageIO/strutil.h>

#include <cmath>
#include <limits>

#include "defocus/channel_groups.h"
#include "util/parallel.h"

namespace focus::detail {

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
    out.deep = false;
    out.channelformats.clear();
    out.set_format(OIIO::TypeFloat);
    return true;
}

bool hasFloatPixels(const OIIO::ImageBuf& buf)
{
    const OIIO::stride_t pixelBytes = OIIO::stride_t(buf.nchannels()) * OIIO::stride_t(sizeof(float));
    return buf.localpixels() && buf.spec().format == OIIO::TypeFloat && buf.pixel_stride() == pixelBytes
           && buf.scanline_stride() == pixelBytes * buf.spec().width;
}

bool readSamples(const OIIO::ImageBuf& src, int supersample, SampleField& field, std::string* error)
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

bool buildBanks(const OIIO::ImageSpec& spec, int depthChannel, int outputWidth_px, const Lens& lens,
                const DefocusOptions& options, double minRadius_px, double maxRadius_px,
                const CocRadiusSet* served, int nthreads, Banks& banks, std::string* error)
{
    const std::vector<WavelengthGroup> wavelengthGroups =
        groupChannelsByWavelength(spec, depthChannel, options.data, options.channelWavelengths_nm,
                                  options.psf.wavelength_nm);
    PsfBankOptions bankOptions = options.bank;
    bankOptions.subpixelPhases = options.supersample;
    bankOptions.nthreads = nthreads;
    banks.banks.reserve(wavelengthGroups.size());  // the groups point at the banks
    for (const WavelengthGroup& wg : wavelengthGroups) {
        PsfParams params = options.psf;
        params.wavelength_nm = wg.wavelength_nm;
        // The tables are in output pixels, so the PSF sees the output's width (Lommel's v per pixel, eq. 17).
        std::shared_ptr<const Psf> psf = makePsf(params, lens, outputWidth_px, error);
        if (!psf)
            return false;
        banks.banks.push_back(PsfBank::build(psf, minRadius_px, maxRadius_px, bankOptions, served));
        banks.groups.push_back({wg.channels, &banks.banks.back()});
    }
    return true;
}

bool checkCocSize(double maxRadius_px, const OIIO::ImageSpec& outSpec, const Lens& lens, std::string* error)
{
    const double diagonal_px = std::hypot(double(outSpec.full_width), double(outSpec.full_height));
    if (2.0 * maxRadius_px <= diagonal_px)
        return true;
    *error = OIIO::Strutil::fmt::format(
        "the largest circle of confusion ({:.0f} px) is wider than the image's diagonal ({:.0f} px): are the depth "
        "values in {} (the lens's scene units)?",
        2.0 * maxRadius_px, diagonal_px, lengthUnitName(lens.sceneUnits));
    return false;
}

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

OutputPixels outputPixels(OIIO::ImageBuf& dst, const OIIO::ROI& region, const void* input, std::vector<float>& staging)
{
    const size_t channels = size_t(dst.nchannels());
    if (hasFloatPixels(dst) && dst.localpixels() != input)
        return {static_cast<float*>(dst.pixeladdr(region.xbegin, region.ybegin)), channels,
                size_t(dst.scanline_stride()) / sizeof(float)};
    staging.resize(region.npixels() * channels);
    return {staging.data(), channels, size_t(region.width()) * channels};
}

OIIO::ROI outputRegion(const OIIO::ROI& roi, const OIIO::ROI& window, const OIIO::ImageSpec& outSpec)
{
    OIIO::ROI region = roi.defined() ? OIIO::roi_intersection(roi, window) : window;
    region.xend = std::max(region.xbegin, region.xend);
    region.yend = std::max(region.ybegin, region.yend);
    region.zbegin = 0, region.zend = 1;
    region.chbegin = 0, region.chend = outSpec.nchannels;
    return region;
}

void passThroughDataChannels(const SampleField& field, const OIIO::ROI& region, const std::vector<int>& channels,
                             int depthChannel, const OutputPixels& out, int nthreads)
{
    const int s = field.supersample;
    OIIO::parallel_for(int64_t(region.ybegin), int64_t(region.yend), [&](int64_t row) {
        const int y = int(row);
        for (int x = region.xbegin; x < region.xend; ++x) {
            const int ix = x * s + (s - 1) / 2, iy = y * s + (s - 1) / 2;
            const bool inside = field.window.contains(ix, iy);
            float* pixel = out.pixel(region, x, y);
            for (int c : channels)
                pixel[c] = inside ? field.values[field.sampleIndex(ix, iy) * size_t(field.channels) + size_t(c)]
                           : c == depthChannel ? std::numeric_limits<float>::infinity()
                                               : 0.0f;
        }
    }, parallelItems(nthreads));
}

void recordBankStats(const Banks& banks, DefocusStats& stats)
{
    for (const PsfBank& bank : banks.banks) {
        stats.bankLevels = std::max(stats.bankLevels, bank.levelCount());
        stats.bankSeconds += bank.buildSeconds();
        stats.maxNeighbourDifference = std::max(stats.maxNeighbourDifference, bank.measuredNeighbourDifference());
        stats.bankBytes += bank.memoryBytes();
    }
}

}  // namespace focus::detail
