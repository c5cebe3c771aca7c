// glibc's heap tuned for whole-frame passes, which glibc reads only when a program starts. One 1080p refocus
// allocates a few hundred MB, much of it in short-lived buffers of a few MB per band of rows and per thread. On
// glibc's defaults those buffers are returned to the kernel when freed and faulted in again by the next band,
// and every return interrupts the other thread to flush its TLB, enough to make two threads slower than one. So:
//   glibc.malloc.hugetlb=1           the heap on 2 MiB transparent huge pages (fewer faults);
//   glibc.malloc.mmap_threshold=32M  allocations below 32 MiB come from the heap, which reuses them;
//   glibc.malloc.trim_threshold=256M the heap keeps up to 256 MiB of freed memory for reuse.
// Allocations of 32 MiB and more (a frame's arrays) are still mapped and returned when freed: the peak is what
// is live plus what the heap keeps, 0.15–0.6× the flat input's size more (bench --memory), unless a pass that
// has freed much hands it back (DefocusOptions::releaseFreedMemory, which the tool sets) before the next allocates.
#pragma once

namespace focus {

/// Runs the program again (same executable, same argv) with those of the three tunables above that
/// GLIBC_TUNABLES does not set already added to it, unless FOCUS_TUNED_HEAP=0. Returns only when it did not run
/// it again, with the environment as it found it. Call it first thing in main, before any thread starts.
void reexecWithTunedHeap(char* const* argv);

}  // namespace focus
