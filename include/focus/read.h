// Depth that arrives in a file of its own (a depth AOV written beside the beauty pass): attached to the image
// as its "Z" channel so that the focus processors find it.
#pragma once
#include <string>

#include <OpenImageIO/imagebuf.h>

namespace focus {

/// The depth channel of a depth image: `requested` when given, else Z, depth.Z, the first *.Z, or the only
/// channel of a one-channel image; −1 with a one-line *error naming the channels when none.
int findDepthAovChannel(const OIIO::ImageSpec& spec, const std::string& requested, std::string* error);

/// dst ← the flat `image` with `depthImage`'s depth channel as its "Z" (replacing a Z it has, else appended),
/// float. The two must have the same data and display windows: false with an error giving both otherwise.
bool attachDepth(OIIO::ImageBuf& dst, const OIIO::ImageBuf& image, const OIIO::ImageBuf& depthImage,
                 const std::string& channel = "", int nthreads = 0);

}  // namespace focus
