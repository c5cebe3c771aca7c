#include "util/heap.h"

#if defined(__GLIBC__)
#include <malloc.h>
#endif

namespace focus::detail {

void releaseFreedHeap()
{
#if defined(__GLIBC__)
    malloc_trim(0);
#endif
}

}  // namespace focus::detail
