// Side-by-side contact sheets, for previews that compare a pinhole render, a refocus and its ground truth.
#pragma once
#include <vector>

#include <OpenImageIO/imagebuf.h>

namespace focus {

/// dst ← `images` laid out left to right, top to bottom, `columns` per row, each in a cell the size of the
/// largest image, `pad_px` of background between cells. Channels are those of the first image; every image
/// must have the same number of channels.
bool mosaic(OIIO::ImageBuf& dst, const std::vector<const OIIO::ImageBuf*>& images, int columns, int pad_px = 0,
            int nthreads = 0);

}  // namespace focus
