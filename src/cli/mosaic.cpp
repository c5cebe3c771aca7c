#include "focus/cli/mosaic.h"

#include <OpenImageIO/imagebufalgo.h>

#include <algorithm>

namespace focus {

bool mosaic(OIIO::ImageBuf& dst, const std::vector<const OIIO::ImageBuf*>& images, int columns, int pad_px,
            int nthreads)
{
    if (images.empty() || columns < 1 || pad_px < 0) {
        dst.errorfmt("mosaic: needs at least one image, columns ≥ 1 and padding ≥ 0");
        return false;
    }
    int cellW = 0, cellH = 0;
    const int nchannels = images.front()->nchannels();
    for (const OIIO::ImageBuf* img : images) {
        if (img->nchannels() != nchannels || img->deep()) {
            dst.errorfmt("mosaic: every image must be flat with {} channels", nchannels);
            return false;
        }
        cellW = std::max(cellW, img->spec().width);
        cellH = std::max(cellH, img->spec().height);
    }
    const int cols = std::min(columns, int(images.size()));
    const int rows = (int(images.size()) + cols - 1) / cols;
    OIIO::ImageSpec spec(cols * cellW + (cols - 1) * pad_px, rows * cellH + (rows - 1) * pad_px, nchannels,
                         OIIO::TypeFloat);
    spec.channelnames = images.front()->spec().channelnames;
    spec.alpha_channel = images.front()->spec().alpha_channel;
    dst.reset(spec);
    OIIO::ImageBufAlgo::zero(dst);
    for (size_t i = 0; i < images.size(); ++i) {
        const int x = int(i % size_t(cols)) * (cellW + pad_px), y = int(i / size_t(cols)) * (cellH + pad_px);
        if (!OIIO::ImageBufAlgo::paste(dst, x, y, 0, 0, *images[i], {}, nthreads)) {
            dst.errorfmt("mosaic: {}", dst.geterror());
            return false;
        }
    }
    return true;
}

}  // namespace focus
