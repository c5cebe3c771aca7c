// Handing the memory the heap keeps from earlier frees back to the kernel (glibc's malloc_trim). It is a
// process-wide act, so the library does it only where its caller asked (DefocusOptions::releaseFreedMemory):
// a tool that owns its process wants it between passes, so that what one pass freed does not stay resident under
// the next one's peak; a host application may not.
#pragma once

namespace focus::detail {

/// malloc_trim(0) where the C library is glibc; nothing elsewhere.
void releaseFreedHeap();

}  // namespace focus::detail
