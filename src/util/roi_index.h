// Where a pixel lies in a buffer that holds a region's pixels row by row: the one index expression every
// per-pixel array of the library uses.
#pragma once
#include <cstddef>

#include <OpenImageIO/imageio.h>

namespace focus::detail {

/// The row-major index of pixel (x, y) among `roi`'s pixels, its first pixel (xbegin, ybegin) being 0.
inline size_t pixelIndex(const OIIO::ROI& roi, int x, int y)
{
    return size_t(y - roi.ybegin) * size_t(roi.width()) + size_t(x - roi.xbegin);
}

}  // namespace focus::detail
