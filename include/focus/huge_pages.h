// Transparent huge pages for the process's heap. One 1080p refocus touches a few hundred MB of fresh memory; on
// 4 KiB pages the kernel's page faults took a fifth of the run, mostly in the thread that allocates, and held
// two threads to 1.1–1.25× one (bench/fast_defocus_bench; 1.8–1.9× on huge pages). glibc (2.35 and later)
// backs its heap with 2 MiB pages under the tunable glibc.malloc.hugetlb=1, which it reads only when a
// program starts; where the kernel's THP setting is "never" the tunable changes nothing.
#pragma once

namespace focus {

/// Runs the program again (same executable, same argv) with glibc.malloc.hugetlb=1 added to GLIBC_TUNABLES,
/// unless GLIBC_TUNABLES already sets it or FOCUS_HUGE_PAGES=0. Returns only when it did not run it again, with
/// the environment as it found it. Call it first thing in main, before any thread starts.
void reexecWithHugePages(char* const* argv);

}  // namespace focus
