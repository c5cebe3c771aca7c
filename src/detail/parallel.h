// One thread-pool option for every parallel loop of the library.
#pragma once
#include <OpenImageIO/parallel.h>

namespace focus::detail {

/// OIIO's paropt(n) keeps at least 1024 items in a task, so a loop over the rows of a 1080-row frame, a frame's
/// 40 tiles or a bank's tables would run on one thread. Our loops' items are rows, tiles, slabs and tables —
/// each real work — so any item may be a task of its own; OIIO still splits the range into a few chunks per
/// thread, not one task per item.
inline OIIO::paropt parallelItems(int nthreads) { return OIIO::paropt(nthreads, OIIO::paropt::SplitDir::Y, 1); }

}  // namespace focus::detail
