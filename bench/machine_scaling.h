// How this machine itself scales from one thread to two: arithmetic alone (the control: two cores that the host
// gives in full double it) and passes over a 256 MiB buffer (writing fresh pages, writing, reading and writing).
// A two-thread speed-up of real work is read against these, measured in the same run: this shared VM's memory
// traffic scales less than its arithmetic, and by how much drifts from minute to minute.
#pragma once
#include <algorithm>
#include <chrono>
#include <cstdlib>
#include <cstring>
#include <thread>
#include <vector>

namespace focus::bench {

enum class Traffic { Arithmetic, FirstTouchWrite, Write, ReadWrite };

/// Seconds for `threads` threads to do a fixed amount of work of kind `traffic`, each its share: a chain of
/// multiply-adds (Arithmetic), or one pass over a buffer of `bytes` (fresh from malloc for FirstTouchWrite,
/// faulted in before the clock starts otherwise).
inline double scalingPass(int threads, size_t bytes, Traffic traffic)
{
    constexpr long kMultiplyAdds = 200'000'000;
    float* buffer = nullptr;
    const size_t count = bytes / sizeof(float);
    if (traffic != Traffic::Arithmetic) {
        buffer = static_cast<float*>(std::malloc(bytes));
        if (buffer == nullptr)
            return 0.0;
        if (traffic != Traffic::FirstTouchWrite)
            std::memset(buffer, 0, bytes);
    }
    std::vector<double> results(size_t(threads) * 8);  // a cache line each
    const auto start = std::chrono::steady_clock::now();
    std::vector<std::thread> workers;
    for (int t = 0; t < threads; ++t)
        workers.emplace_back([=, &results] {
            const size_t begin = count * size_t(t) / size_t(threads), end = count * size_t(t + 1) / size_t(threads);
            if (traffic == Traffic::Arithmetic) {
                double x = 1.0 + t;
                for (long i = 0; i < kMultiplyAdds / threads; ++i)
                    x = x * 1.0000001 + 1e-9;
                results[size_t(t) * 8] = x;
            }
            else if (traffic == Traffic::ReadWrite)
                for (size_t i = begin; i < end; ++i)
                    buffer[i] = buffer[i] * 1.5f + 1.0f;
            else
                for (size_t i = begin; i < end; ++i)
                    buffer[i] = float(i);
        });
    for (std::thread& w : workers)
        w.join();
    const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    if (buffer) {
        volatile float keep = buffer[count / 3];  // the writes are observed
        (void)keep;
        std::free(buffer);
    }
    volatile double keep = results[0];  // and the arithmetic
    (void)keep;
    return seconds;
}

struct Scaling {
    const char* name;
    double one_s, two_s;  ///< the fastest of the rounds on one thread and on two
    double speedup() const { return one_s / two_s; }
};

/// One thread against two for each kind of traffic, the fastest of `rounds` interleaved rounds.
inline std::vector<Scaling> machineScaling(int rounds = 5)
{
    constexpr size_t kBytes = size_t(256) << 20;
    const struct {
        const char* name;
        Traffic traffic;
    } kinds[] = {{"arithmetic", Traffic::Arithmetic},
                 {"write to fresh pages", Traffic::FirstTouchWrite},
                 {"write", Traffic::Write},
                 {"read and write", Traffic::ReadWrite}};
    std::vector<Scaling> out;
    for (const auto& k : kinds) {
        Scaling s{k.name, 1e30, 1e30};
        for (int round = 0; round < rounds; ++round) {
            s.one_s = std::min(s.one_s, scalingPass(1, kBytes, k.traffic));
            s.two_s = std::min(s.two_s, scalingPass(2, kBytes, k.traffic));
        }
        out.push_back(s);
    }
    return out;
}

}  // namespace focus::bench
