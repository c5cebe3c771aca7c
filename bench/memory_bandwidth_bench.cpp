// How this machine's memory traffic scales from one thread to two, with the heap tuned as focustool runs: the
// ceiling on the two-thread speed-up of passes that mostly write fresh memory (the in-fill's grid, the slabs'
// arrays) or stream through it, beside arithmetic alone, which two full cores double. Each figure is the fastest
// of five rounds (a 256 MiB buffer), one thread against two in the same run (machine_scaling.h).
#include <cstdio>

#include "tuned_heap.h"
#include "machine_scaling.h"

int main(int, char** argv)
{
    focus::reexecWithTunedHeap(argv);
    std::printf("fastest of 5 rounds, one thread against two in this run (memory: a 256 MiB buffer):\n");
    for (const focus::bench::Scaling& s : focus::bench::machineScaling())
        std::printf("  %-22s 1 thread %6.1f ms, 2 threads %6.1f ms: %.2fx\n", s.name, s.one_s * 1e3, s.two_s * 1e3,
                    s.speedup());
    return 0;
}
