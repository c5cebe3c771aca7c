#include "focus/image_io.h"

#include <OpenImageIO/filesystem.h>
#include <OpenImageIO/imagebufalgo.h>
#include <OpenImageIO/strutil.h>

#include <cstdio>
#include <unistd.h>

namespace focus {

bool readImage(const std::string& path, OIIO::ImageBuf& dst, std::string* error, int subimage)
{
    auto fail = [&](const std::string& why) {
        if (error)
            *error = path + ": " + why;
        return false;
    };
    if (!OIIO::Filesystem::exists(path))
        return fail("no such file");
    OIIO::ImageBuf buf(path, subimage, 0);
    if (!buf.init_spec(path, subimage, 0))
        return fail(OIIO::Strutil::replace(buf.geterror(), "\n", " "));
    if (!buf.read(subimage, 0, true, OIIO::TypeFloat))
        return fail(OIIO::Strutil::replace(buf.geterror(), "\n", " "));
    dst = std::move(buf);
    return true;
}

namespace {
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

bool writeImageAtomically(const OIIO::ImageBuf& src, const std::string& path, std::string* error,
                          const std::string& dataFormat)
{
    auto fail = [&](const std::string& why) {
        if (error)
            *error = path + ": " + why;
        return false;
    };
    const std::string tmp = temporarySibling(path);
    OIIO::TypeDesc format = dataFormat.empty() ? OIIO::TypeUnknown : OIIO::TypeDesc(dataFormat);
    if (!dataFormat.empty() && format == OIIO::TypeUnknown)
        return fail("unknown data format '" + dataFormat + "'");
    if (format == OIIO::TypeUnknown) {
        const std::string ext = OIIO::Strutil::lower(OIIO::Filesystem::extension(path));
        if (ext == ".exr")
            format = OIIO::TypeHalf;
    }
    const std::string fileformat = OIIO::Filesystem::extension(path, false);
    if (!src.write(tmp, format, fileformat)) {
        OIIO::Filesystem::remove(tmp);
        return fail(OIIO::Strutil::replace(src.geterror(), "\n", " "));
    }
    std::string why;
    if (!OIIO::Filesystem::rename(tmp, path, why)) {
        OIIO::Filesystem::remove(tmp);
        return fail("cannot rename the finished file into place: " + why);
    }
    return true;
}

}  // namespace focus
