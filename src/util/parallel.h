// One thread-pool option for every parallel loop of the library.
#pragma once
#include <OpenImageIO/parallel.h>

#include <algorithm>
#include <atomic>
#include <cstdint>

namespace focus::detail {

/// OIIO's paropt(n) keeps at least 1024 items in a task, so a loop over the rows of a 1080-row frame, a frame's
/// 40 tiles or a bank's tables would run on one thread. Our loops' items are rows, tiles, slabs and tables —
/// each real work — so any item may be a task of its own; OIIO still splits the range into a few chunks per
/// thread, not one task per item.
inline OIIO::paropt parallelItems(int nthreads) { return OIIO::paropt(nthreads, OIIO::paropt::SplitDir::Y, 1); }

/// f(i) for i in [0, count), each thread taking the next item from a shared counter as it finishes one: for
/// items as unequal as a slab's tiles (those it covers beside those it barely reaches), which fixed chunks
/// leave one thread waiting on the other. For callers whose items write apart, so that order does not matter.
template <class F>
void forEachBalanced(int64_t count, int nthreads, F&& f)
{
    const int threads = nthreads > 0 ? nthreads : OIIO::default_thread_pool()->size() + 1;
    std::atomic<int64_t> next{0};
    OIIO::parallel_for(int64_t(0), std::min<int64_t>(count, threads), [&](int64_t) {
        for (int64_t i = next++; i < count; i = next++)
            f(i);
    }, parallelItems(nthreads));
}

}  // namespace focus::detail
