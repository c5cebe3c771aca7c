#include "focus/image_io.h"

#include <OpenImageIO/filesystem.h>
#include <OpenImageIO/imagecache.h>
#include <OpenImageIO/imageio.h>
#include <OpenImageIO/strutil.h>
#include <OpenImageIO/sysutil.h>

#include <algorithm>
#include <cmath>

#include "focus/defocus.h"
#include "io/atomic_file.h"
#include "io/exr_inspect.h"
#include "io/input_file.h"
#include "io/vdb_inspect.h"

namespace focus {

uint64_t defaultMaxMemory_bytes()
{
    const uint64_t physical = OIIO::Sysutil::physical_memory();
    return physical > 0 ? physical / 2 : uint64_t(4) << 30;
}

std::string memoryLimitProblem(const std::string& what, double needed_bytes, uint64_t maxMemory_bytes)
{
    const uint64_t limit = maxMemory_bytes > 0 ? maxMemory_bytes : defaultMaxMemory_bytes();
    if (needed_bytes <= double(limit))
        return "";
    return OIIO::Strutil::fmt::format("{} needs about {}, more than the memory limit of {} (--maxmem)", what,
                                      OIIO::Strutil::memformat(int64_t(std::min(needed_bytes, 9e18))),
                                      OIIO::Strutil::memformat(int64_t(limit)));
}

namespace {

bool failWith(const std::string& path, const std::string& why, std::string* error)
{
    if (error)
        *error = path + ": " + OIIO::Strutil::replace(why, "\n", " ", true);
    return false;
}

/// What reading takes at its peak: flat, the float pixels plus at most a copy in the file's own types on the
/// way; deep, OIIO's per-pixel sample counts and offsets, OpenEXR's per-pixel channel pointers, and the samples
/// both decoded and stored. A tiled file adds its tiles: OIIO reads the tile-aligned region, and OpenEXR holds a
/// few whole tiles (packed and unpacked) whatever the image's size, so a header claiming huge tiles on a small
/// image is refused here rather than allocated. In double: the claims of damaged files overflow 64 bits.
double readMemory_bytes(const detail::ExrHeader& h, uint64_t sampleBytes)
{
    const double pixels = double(h.width) * double(h.height);
    const bool tiled = h.tileWidth > 0 && h.tileHeight > 0;
    const double tilePixels = tiled ? double(h.tileWidth) * double(h.tileHeight) : 0.0;
    if (h.deep)
        return (pixels + 4.0 * tilePixels) * (12.0 + 8.0 * h.channels) + 2.0 * double(sampleBytes);
    const auto alignedTo = [](int64_t size, int64_t tile) { return std::ceil(double(size) / double(tile)) * tile; };
    const double nativePixels = tiled ? alignedTo(h.width, h.tileWidth) * alignedTo(h.height, h.tileHeight) : pixels;
    return pixels * 4.0 * h.channels + (nativePixels + 4.0 * tilePixels) * double(h.pixelBytes);
}

bool checkMemory(const detail::ExrHeader& h, double needed_bytes, uint64_t maxMemory_bytes, std::string* error)
{
    std::string what = OIIO::Strutil::fmt::format("reading it ({} x {}, {} channel{}", h.width, h.height,
                                                  h.channels, h.channels == 1 ? "" : "s");
    if (h.tileWidth > 0 && h.tileHeight > 0)
        what += OIIO::Strutil::fmt::format(", in tiles of {} x {}", h.tileWidth, h.tileHeight);
    const std::string problem = memoryLimitProblem(what + ")", needed_bytes, maxMemory_bytes);
    if (!problem.empty() && error)
        *error = problem;
    return problem.empty();
}

/// The header facts readMemory_bytes() weighs, for a file of another format as OIIO describes it.
detail::ExrHeader footprintOf(const OIIO::ImageSpec& spec)
{
    detail::ExrHeader h;
    h.deep = spec.deep;
    h.width = spec.width;
    h.height = spec.height;
    h.channels = spec.nchannels;
    h.pixelBytes = spec.pixel_bytes(true);
    h.tileWidth = spec.tile_width;
    h.tileHeight = spec.tile_height;
    return h;
}

bool isExrByName(const std::string& path) { return OIIO::Strutil::iends_with(path, ".exr"); }

/// The OpenEXR guard of checkImageFile(): headers, the memory they imply, every chunk's leader, and for deep
/// files the memory their samples add.
bool checkExr(const std::string& path, int subimage, uint64_t maxMemory_bytes, std::string* error)
{
    detail::ExrInspector exr;
    detail::ExrHeader h;
    uint64_t decodedBytes = 0;
    const auto fits = [&](uint64_t sampleBytes) {
        return checkMemory(h, readMemory_bytes(h, sampleBytes), maxMemory_bytes, error);
    };
    return exr.open(path, subimage, h, error) && fits(0) && exr.checkChunks(&decodedBytes, error)
           && (!h.deep || fits(decodedBytes));
}

/// The subimage's spec as OIIO's reader sees it: the OpenEXR reader itself for OpenEXR files, so its own
/// message names the problem rather than "no reader found" after every other format was tried.
bool readSpec(const std::string& path, int subimage, bool exr, OIIO::ImageSpec& spec, std::string* error)
{
    std::unique_ptr<OIIO::ImageInput> in;
    if (!exr)
        in = OIIO::ImageInput::open(path);
    else if ((in = OIIO::ImageInput::create("openexr")) && !in->open(path, spec)) {
        *error = in->geterror();
        return false;
    }
    if (!in) {
        *error = OIIO::geterror();
        return false;
    }
    if (!in->seek_subimage(subimage, 0)) {
        *error = "has no subimage " + std::to_string(subimage);
        return false;
    }
    spec = in->spec();
    return true;
}

}  // namespace

bool checkImageFile(const std::string& path, int subimage, uint64_t maxMemory_bytes, std::string* error,
                    OIIO::ImageSpec* spec)
{
    if (const std::string problem = detail::inputFileProblem(path, "an image file"); !problem.empty())
        return failWith(path, problem, error);
    const uint64_t limit = maxMemory_bytes > 0 ? maxMemory_bytes : defaultMaxMemory_bytes();
    const bool exr = isExrByName(path) || detail::hasExrMagic(path);
    std::string why;
    if (exr && !checkExr(path, subimage, limit, &why))
        return failWith(path, why, error);
    if (!exr && detail::isVdbFile(path))  // OIIO reads VDB files through OpenVDB, as --vdbdeep does
        if (const std::string problem = detail::vdbFileProblem(path, limit); !problem.empty())
            return failWith(path, problem, error);
    OIIO::ImageSpec read;
    if (!readSpec(path, subimage, exr, read, &why))
        return failWith(path, why, error);
    if (!exr) {  // checkExr() weighed an OpenEXR file before its spec was read
        const detail::ExrHeader footprint = footprintOf(read);
        if (!checkMemory(footprint, readMemory_bytes(footprint, 0), limit, &why))
            return failWith(path, why, error);
    }
    if (spec)
        *spec = read;
    return true;
}

bool readImage(const std::string& path, OIIO::ImageBuf& dst, std::string* error, int subimage,
               uint64_t maxMemory_bytes)
{
    if (!checkImageFile(path, subimage, maxMemory_bytes, error))
        return false;
    OIIO::ImageBuf buf(path, subimage, 0);
    const bool ok = buf.read(subimage, 0, true, OIIO::TypeFloat);
    // ImageBuf looked the file up through the shared cache, which would keep it open and remember its header:
    // a later read of the same path, after an output replaced it, would see the old file.
    OIIO::ImageCache::create(true)->invalidate(OIIO::ustring(path));
    if (!ok)
        return failWith(path, buf.geterror(), error);
    dst = std::move(buf);
    return true;
}

namespace {

/// The output ImageBuf::write would open for `path`, or why there is none: the format goes by the extension.
std::unique_ptr<OIIO::ImageOutput> createOutput(const std::string& path, std::string& why)
{
    const std::string extension = OIIO::Filesystem::extension(path);
    if (extension.size() < 2) {
        why = "has no extension to choose the file format by (.exr, .png, .jpg, .tif, ...)";
        return nullptr;
    }
    auto out = OIIO::ImageOutput::create(path);
    if (!out) {
        OIIO::geterror();  // OIIO's own words are a paragraph; the line says it plainly
        why = "unknown output format '" + extension + "'";
    }
    return out;
}

/// The pixel type a format stores when `requested` is asked for: it takes the nearest it holds. Found by
/// writing one pixel to memory, so no half-written file of the real output is ever abandoned (libpng prints
/// on abandoning one).
OIIO::TypeDesc typeStoredFor(const std::string& path, OIIO::TypeDesc requested)
{
    auto out = OIIO::ImageOutput::create(path);
    std::vector<unsigned char> bytes;
    OIIO::Filesystem::IOVecOutput memory(bytes);
    if (!out || !out->supports("ioproxy") || !out->set_ioproxy(&memory))
        return requested;
    OIIO::ImageSpec probe(1, 1, 1, requested);
    if (!out->open(path, probe))
        return requested;
    const OIIO::TypeDesc stored = out->spec().format;
    const double zero = 0.0;
    out->write_image(OIIO::TypeDesc::DOUBLE, &zero);
    out->close();
    return stored;
}

/// Whether `out` writes into the checked file (AtomicFileProxy) rather than opening the temporary file by name
/// (its own writes then unchecked, the read back in commit() the check). OIIO 2.4's TIFF writer, given a proxy,
/// points the file's first directory at its Exif directory, so the file no longer reads as an image.
bool writesThroughProxy(const OIIO::ImageOutput& out)
{
    return out.supports("ioproxy") && std::string(out.format_name()) != "tiff";
}

/// ImageBuf::write's spec for `src`: scanlines, and the requested type; without one, for OpenEXR each channel's
/// kept or chosen type (writeImageAtomically), for other formats the pixels' native ones.
OIIO::ImageSpec outputSpec(const OIIO::ImageBuf& src, OIIO::TypeDesc format, bool exr, const ChannelTypes* keep)
{
    OIIO::ImageSpec spec = src.spec();
    spec.tile_width = spec.tile_height = spec.tile_depth = 0;
    spec.channelformats.clear();
    if (format != OIIO::TypeUnknown) {
        spec.set_format(format);
    } else if (exr) {
        std::vector<OIIO::TypeDesc> types;
        for (const std::string& name : spec.channelnames) {
            const auto kept = keep ? keep->find(name) : ChannelTypes::const_iterator{};
            types.push_back(keep && kept != keep->end() ? kept->second : outputChannelType(name));
        }
        spec.set_format(types.empty() ? OIIO::TypeHalf : types.front());
        if (std::any_of(types.begin(), types.end(), [&](OIIO::TypeDesc t) { return t != types.front(); }))
            spec.channelformats = types;
    } else {
        spec.set_format(src.nativespec().format);
        spec.channelformats = src.nativespec().channelformats;
    }
    return spec;
}

/// Why the file at `path` does not read back as an image of `written`'s size; "" when it does. OpenEXR reports
/// every failure as it writes, so its files are opened only; the other codecs' files are decoded whole.
std::string problemReadingBack(const std::string& path, const OIIO::ImageSpec& written, bool decodeAll)
{
    auto in = OIIO::ImageInput::open(path);
    if (!in)
        return OIIO::geterror();
    const OIIO::ImageSpec& spec = in->spec();
    if (spec.width != written.width || spec.height != written.height)
        return OIIO::Strutil::fmt::format("it reads as {}x{}, not {}x{}", spec.width, spec.height, written.width,
                                          written.height);
    if (decodeAll && !spec.deep) {
        std::vector<unsigned char> pixels(spec.image_bytes());
        if (!in->read_image(0, 0, 0, spec.nchannels, spec.format, pixels.data()))
            return in->geterror();
    }
    return "";
}

}  // namespace

ChannelTypes channelTypesOf(const OIIO::ImageSpec& spec)
{
    ChannelTypes types;
    for (int c = 0; c < spec.nchannels; ++c)
        types[spec.channel_name(c)] = spec.channelformat(c);
    return types;
}

OIIO::TypeDesc outputChannelType(const std::string& channelName)
{
    return isDataChannel(channelName) ? OIIO::TypeFloat : OIIO::TypeHalf;
}

bool writeImageAtomically(const OIIO::ImageBuf& src, const std::string& path, std::string* error,
                          const std::string& dataFormat, const ChannelTypes* keepTypes)
{
    OIIO::TypeDesc format = dataFormat.empty() ? OIIO::TypeUnknown : OIIO::TypeDesc(dataFormat);
    if (!dataFormat.empty() && format == OIIO::TypeUnknown)
        return failWith(path, "unknown data format '" + dataFormat + "'", error);
    detail::AtomicFile file;
    if (!file.create(path, error))
        return false;
    std::string why;
    std::unique_ptr<OIIO::ImageOutput> out = createOutput(path, why);
    if (!out)
        return failWith(path, why, error);
    if (format != OIIO::TypeUnknown) {
        if (const OIIO::TypeDesc stored = typeStoredFor(path, format); stored != format)
            return failWith(path, OIIO::Strutil::fmt::format("{} files cannot hold {} pixels (type={}); the nearest "
                                                             "they hold is {}",
                                                             out->format_name(), format, dataFormat, stored),
                            error);
    }
    const OIIO::ImageSpec spec = outputSpec(src, format, isExrByName(path), keepTypes);
    detail::AtomicFileProxy proxy(file);
    if (writesThroughProxy(*out))
        out->set_ioproxy(&proxy);
    const bool written = out->open(file.temporaryPath(), spec) && src.write(out.get());
    // A failed call is the writer's verdict; an error it recorded without failing is not: OIIO 2.4's TIFF
    // writer records "failed TIFFWriteCustomDirectory() of the Exif data" on every file it writes whole. The
    // read back in commit() judges the file itself.
    if (!out->close() || !written) {
        std::string problem = src.geterror();
        if (problem.empty())
            problem = out->geterror();
        return failWith(path, problem.empty() ? "the writer failed" : problem, error);
    }
    out.reset();
    const bool decodeAll = !isExrByName(path);
    if (!file.commit([&](const std::string& tmp) { return problemReadingBack(tmp, spec, decodeAll); }, error))
        return false;
    OIIO::ImageCache::create(true)->invalidate(OIIO::ustring(path));  // a later read must see the new file
    return true;
}

}  // namespace focus
