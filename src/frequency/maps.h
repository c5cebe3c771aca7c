// The image a frequency map is written into.
#pragma once
#include <string>
#include <vector>

#include <OpenImageIO/imagebuf.h>

namespace focus::detail {

/// A flat float spec of `channels` over `roi`, with the display window and metadata of `source`.
OIIO::ImageSpec mapSpec(const OIIO::ImageSpec& source, const OIIO::ROI& roi, const std::vector<std::string>& channels);

}  // namespace focus::detail
