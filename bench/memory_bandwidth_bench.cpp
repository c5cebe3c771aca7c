// How this machine's memory traffic scales from one thread to two, with the heap tuned as focustool runs: the
// ceiling on the two-thread speed-up of passes that mostly write fresh memory (the in-fill's grid, the slabs'
// arrays) or stream through it. Each figure is the fastest of five rounds of a 256 MiB buffer, one thread
// against two in the same run.
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <thread>
#include <vector>

#include "focus/tuned_heap.h"

namespace {

enum class Traffic { FirstTouchWrite, Write, ReadWrite };

/// Seconds for `threads` threads to pass once over a fresh buffer of `bytes`, each over its own share.
double pass(int threads, size_t bytes, Traffic traffic)
{
    float* buffer = static_cast<float*>(std::malloc(bytes));
    if (buffer == nullptr)
        return 0.0;
    const size_t count = bytes / sizeof(float);
    if (traffic != Traffic::FirstTouchWrite)
        std::memset(buffer, 0, bytes);  // its pages faulted in before the clock starts
    const auto start = std::chrono::steady_clock::now();
    std::vector<std::thread> workers;
    for (int t = 0; t < threads; ++t)
        workers.emplace_back([=] {
            const size_t begin = count * size_t(t) / size_t(threads), end = count * size_t(t + 1) / size_t(threads);
            if (traffic == Traffic::ReadWrite)
                for (size_t i = begin; i < end; ++i)
                    buffer[i] = buffer[i] * 1.5f + 1.0f;
            else
                for (size_t i = begin; i < end; ++i)
                    buffer[i] = float(i);
        });
    for (std::thread& w : workers)
        w.join();
    const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    volatile float keep = buffer[count / 3];  // the writes are observed
    (void)keep;
    std::free(buffer);
    return seconds;
}

}  // namespace

int main(int, char** argv)
{
    focus::reexecWithTunedHeap(argv);
    constexpr size_t kBytes = size_t(256) << 20;
    const struct {
        const char* name;
        Traffic traffic;
    } cases[] = {{"write to fresh pages", Traffic::FirstTouchWrite},
                 {"write", Traffic::Write},
                 {"read and write", Traffic::ReadWrite}};
    std::printf("256 MiB, fastest of 5 rounds, one thread against two in this run:\n");
    for (const auto& c : cases) {
        double one = 1e30, two = 1e30;
        for (int round = 0; round < 5; ++round) {
            one = std::min(one, pass(1, kBytes, c.traffic));
            two = std::min(two, pass(2, kBytes, c.traffic));
        }
        std::printf("  %-22s 1 thread %6.1f ms, 2 threads %6.1f ms: %.2fx\n", c.name, one * 1e3, two * 1e3, one / two);
    }
    return 0;
}
