#include "focus/image_io.h"

#include <OpenImageIO/filesystem.h>
#include <OpenImageIO/imagecache.h>
#include <OpenImageIO/imageio.h>
#include <OpenImageIO/strutil.h>
#include <OpenImageIO/sysutil.h>

#include <algorithm>
#include <cerrno>
#include <csignal>
#include <cstring>
#include <sys/stat.h>
#include <unistd.h>

#include "io/exr_inspect.h"

namespace focus {

uint64_t defaultMaxMemory_bytes()
{
    const uint64_t physical = OIIO::Sysutil::physical_memory();
    return physical > 0 ? physical / 2 : uint64_t(4) << 30;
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
/// both decoded and stored. In double: the claims of damaged files overflow 64 bits.
double readMemory_bytes(bool deep, int64_t width, int64_t height, int channels, uint64_t nativePixelBytes,
                        uint64_t sampleBytes)
{
    const double pixels = double(width) * double(height);
    if (deep)
        return pixels * (12.0 + 8.0 * channels) + 2.0 * double(sampleBytes);
    return pixels * (4.0 * channels + double(nativePixelBytes));
}

bool checkMemory(double needed_bytes, uint64_t maxMemory_bytes, int64_t width, int64_t height, int channels,
                 std::string* error)
{
    if (needed_bytes <= double(maxMemory_bytes))
        return true;
    if (error)
        *error = OIIO::Strutil::fmt::format(
            "reading it ({} x {}, {} channel{}) needs about {}, more than the memory limit of {} (--maxmem)", width,
            height, channels, channels == 1 ? "" : "s", OIIO::Strutil::memformat(int64_t(std::min(needed_bytes, 9e18))),
            OIIO::Strutil::memformat(int64_t(maxMemory_bytes)));
    return false;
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
        return checkMemory(readMemory_bytes(h.deep, h.width, h.height, h.channels, h.pixelBytes, sampleBytes),
                           maxMemory_bytes, h.width, h.height, h.channels, error);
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
    struct stat st {};
    if (::stat(path.c_str(), &st) != 0)
        return failWith(path, errno == ENOENT ? "no such file" : std::strerror(errno), error);
    if (!S_ISREG(st.st_mode))  // a folder, a pipe or a device could block or never end
        return failWith(path, S_ISDIR(st.st_mode) ? "is a folder, not an image file" : "is not a regular file", error);
    const uint64_t limit = maxMemory_bytes > 0 ? maxMemory_bytes : defaultMaxMemory_bytes();
    const bool exr = isExrByName(path) || detail::hasExrMagic(path);
    std::string why;
    if (exr && !checkExr(path, subimage, limit, &why))
        return failWith(path, why, error);
    OIIO::ImageSpec read;
    if (!readSpec(path, subimage, exr, read, &why))
        return failWith(path, why, error);
    if (!exr
        && !checkMemory(readMemory_bytes(read.deep, read.width, read.height, read.nchannels, read.pixel_bytes(true), 0),
                        limit, read.width, read.height, read.nchannels, &why))
        return failWith(path, why, error);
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

/// The temporary file being written, where a signal handler can reach it without allocating. One at a time:
/// focustool writes its outputs in turn.
char g_unfinished[4096];
volatile std::sig_atomic_t g_hasUnfinished = 0;

void markUnfinished(const std::string& tmp)
{
    if (tmp.size() >= sizeof(g_unfinished))
        return;
    std::memcpy(g_unfinished, tmp.c_str(), tmp.size() + 1);
    g_hasUnfinished = 1;
}

void removeTemporary(const std::string& tmp)
{
    g_hasUnfinished = 0;
    OIIO::Filesystem::remove(tmp);
}

std::string temporarySibling(const std::string& path)
{
    const std::string dir = OIIO::Filesystem::parent_path(path);
    const std::string name = OIIO::Filesystem::filename(path);
    const std::string ext = OIIO::Filesystem::extension(path);
    // Keep the extension last so the format is still chosen by it; a leading dot hides the file.
    std::string tmp = "." + name + ".focus-" + std::to_string(getpid()) + ext;
    return dir.empty() ? tmp : dir + "/" + tmp;
}

}  // namespace

void removeUnfinishedOutput()
{
    if (g_hasUnfinished)
        ::unlink(g_unfinished);
}

bool writeImageAtomically(const OIIO::ImageBuf& src, const std::string& path, std::string* error,
                          const std::string& dataFormat)
{
    if (OIIO::Filesystem::is_directory(path))
        return failWith(path, "is a folder; name a file to write", error);
    OIIO::TypeDesc format = dataFormat.empty() ? OIIO::TypeUnknown : OIIO::TypeDesc(dataFormat);
    if (!dataFormat.empty() && format == OIIO::TypeUnknown)
        return failWith(path, "unknown data format '" + dataFormat + "'", error);
    if (format == OIIO::TypeUnknown && isExrByName(path))
        format = OIIO::TypeHalf;
    const std::string tmp = temporarySibling(path);
    const std::string fileformat = OIIO::Filesystem::extension(path, false);
    markUnfinished(tmp);
    if (!src.write(tmp, format, fileformat)) {
        removeTemporary(tmp);
        return failWith(path, src.geterror(), error);
    }
    std::string why;
    if (!OIIO::Filesystem::rename(tmp, path, why)) {
        removeTemporary(tmp);
        return failWith(path, "cannot rename the finished file into place: " + why, error);
    }
    g_hasUnfinished = 0;
    OIIO::ImageCache::create(true)->invalidate(OIIO::ustring(path));  // a later read must see the new file
    return true;
}

}  // namespace focus
