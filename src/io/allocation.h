// OIIO 2.4's ImageBuf catches a failed allocation of its pixels and stays empty rather than throwing; drawing
// into it then divides by zero (SIGFPE). Every image a render allocates is checked with this first.
#pragma once
#include <string>

#include <OpenImageIO/imagebuf.h>
#include <OpenImageIO/strutil.h>

namespace focus::detail {

/// "" when `image` holds its pixels; else one line saying that the machine had not the memory for them.
inline std::string allocationProblem(const OIIO::ImageBuf& image)
{
    if (image.localpixels())
        return "";
    image.geterror();  // OIIO's own account of it, replaced by this line
    const OIIO::ImageSpec& spec = image.spec();
    return OIIO::Strutil::fmt::format("out of memory: the machine could not supply the {} of a {}x{} image",
                                      OIIO::Strutil::memformat(int64_t(spec.image_bytes())), spec.width,
                                      spec.height);
}

}  // namespace focus::detail
