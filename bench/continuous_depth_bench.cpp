// Production-style frames (issue 26): the continuous-depth frame of bench_frames.h (a receding ground plane, a
// wall at an angle, spheres, a far wall; 55 mm on 36 mm film focused at 0.55 m), flat and deep (one sample a
// pixel), through method=fft as focustool runs it. Every case runs in a process of its own, forked before any
// frame exists, so its peak memory is its own. Prints, each a ratio of two runs of this program:
//   - time(f/1.4) / time(f/22) at 1080p, flat and deep (fastest of two interleaved rounds each);
//   - time(4K) / time(1080p) at f/1.4, the same framing at twice the resolution;
//   - peak resident memory added over reading the input, over the input frame's size, at 1080p and 4K;
//   - CPU time on two threads over one thread's (clock() around the call), 1080p f/1.4;
//   - the fft method against the brute-force scatter (method=layered) at f/1.4 on the frame at a quarter of the
//     size (the scatter at full size takes hours): colour RMSE over the mean colour.
#include <OpenImageIO/deepdata.h>
#include <OpenImageIO/imagebufalgo.h>

#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <ctime>
#include <string>
#include <vector>

#include "accuracy.h"
#include "bench_frames.h"
#include "focus/defocus.h"
#include "math/fft_float.h"
#include "process_memory.h"
#include "tuned_heap.h"

namespace {

constexpr double kWide = 1.4, kNarrow = 22.0;

struct Case {
    int width, height;
    bool deep;
    double fNumber;
    int threads = 0;  ///< 0 = all
    bool compareToScatter = false;
};

struct Outcome {
    double seconds = NAN, cpuSeconds = NAN, peakOverInput = NAN, maxCoc_px = NAN, rmse = NAN;
};

OIIO::ImageBuf inputOf(const Case& c)
{
    OIIO::ImageBuf flat = focus::bench::continuousFrame(c.width, c.height);
    return c.deep ? OIIO::ImageBufAlgo::deepen(flat) : flat;
}

double inputBytes(const OIIO::ImageBuf& src)
{
    if (!src.deep())
        return double(src.spec().image_bytes());
    double samples = 0.0;
    for (unsigned n : src.deepdata()->all_samples())
        samples += n;
    return samples * double(src.deepdata()->samplesize());
}

focus::DefocusOptions optionsFor(focus::DefocusMethod method, focus::DefocusStats* stats)
{
    focus::DefocusOptions options;
    options.method = method;
    options.releaseFreedMemory = true;  // as focustool runs it
    options.stats = stats;
    return options;
}

/// The case, measured in this (child) process.
Outcome measure(const Case& c)
{
    const OIIO::ImageBuf src = inputOf(c);
    const focus::Lens lens = focus::bench::continuousLens(c.fNumber);
    focus::DefocusStats stats;
    OIIO::ImageBuf dst;
    Outcome o;
    const double before = focus::bench::Memory::restart();
    const std::clock_t cpuStart = std::clock();
    const auto start = std::chrono::steady_clock::now();
    if (!focus::defocus(dst, src, lens, optionsFor(focus::DefocusMethod::Fft, &stats), {}, c.threads))
        return o;
    o.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    o.cpuSeconds = double(std::clock() - cpuStart) / CLOCKS_PER_SEC;
    o.peakOverInput = (focus::bench::Memory::peak() - before) / inputBytes(src);
    o.maxCoc_px = stats.maxCocDiameter_px;
    if (c.compareToScatter) {
        OIIO::ImageBuf reference;
        if (focus::defocus(reference, src, lens, optionsFor(focus::DefocusMethod::Layered, nullptr), {}, c.threads))
            o.rmse = focus::bench::accuracy(dst, reference).first;
    }
    return o;
}

/// measure(c) in a child process, its outcome sent back through a pipe.
Outcome isolated(const Case& c)
{
    int channel[2];
    Outcome o;
    if (pipe(channel) != 0)
        return o;
    std::fflush(stdout);
    const pid_t child = fork();
    if (child == 0) {
        close(channel[0]);
        const Outcome measured = measure(c);
        _exit(write(channel[1], &measured, sizeof measured) == sizeof measured ? 0 : 1);
    }
    close(channel[1]);
    if (child < 0 || read(channel[0], &o, sizeof o) != sizeof o)
        o = Outcome{};
    close(channel[0]);
    if (child > 0)
        waitpid(child, nullptr, 0);
    return o;
}

std::string nameOf(const Case& c)
{
    char name[96];
    std::snprintf(name, sizeof name, "%s %dx%d f/%g%s%s", c.deep ? "deep" : "flat", c.width, c.height, c.fNumber,
                  c.threads ? (c.threads == 1 ? " 1 thread" : " 2 threads") : "",
                  c.compareToScatter ? " vs layered" : "");
    return name;
}

Outcome run(const Case& c)
{
    const Outcome o = isolated(c);
    std::printf("%-36s %8.2f s %8.2f cpu s  max CoC %5.0f px  peak %5.2fx input", nameOf(c).c_str(), o.seconds,
                o.cpuSeconds, o.maxCoc_px, o.peakOverInput);
    if (c.compareToScatter)
        std::printf("  RMSE/mean %.2e", o.rmse);
    std::printf("\n");
    return o;
}

/// Fastest of two interleaved rounds of f/1.4 and f/22: the machine's drift between rounds cancels.
double apertureRatio(int width, int height, bool deep, double* wideSeconds)
{
    double wide = 1e30, narrow = 1e30;
    for (int round = 0; round < 2; ++round) {
        narrow = std::min(narrow, run({width, height, deep, kNarrow}).seconds);
        wide = std::min(wide, run({width, height, deep, kWide}).seconds);
    }
    if (wideSeconds)
        *wideSeconds = wide;
    return wide / narrow;
}

}  // namespace

int main(int, char** argv)
{
    focus::reexecWithTunedHeap(argv);  // as focustool runs
    std::printf("continuous-depth frame, method=fft (%s), each case in its own process\n",
                focus::detail::fftEngineName(focus::detail::defaultFftEngine()));
    double hd = 0.0;
    const double flatRatio = apertureRatio(1920, 1080, false, &hd);
    const double deepRatio = apertureRatio(1920, 1080, true, nullptr);
    const Outcome hdWide = run({1920, 1080, false, kWide});
    const Outcome uhd = run({3840, 2160, false, kWide});
    const Outcome one = run({1920, 1080, false, kWide, 1}), two = run({1920, 1080, false, kWide, 2});
    const Outcome flatAccuracy = run({480, 270, false, kWide, 0, true});
    const Outcome deepAccuracy = run({480, 270, true, kWide, 0, true});

    std::printf("\ntime(f/1.4) / time(f/22), 1080p: flat %.2f, deep %.2f (target <= 1.5)\n", flatRatio, deepRatio);
    std::printf("time(4K) / time(1080p), f/1.4: %.2f (target <= 4.5)\n", uhd.seconds / std::min(hd, hdWide.seconds));
    std::printf("peak memory added over the input frame, f/1.4: 1080p %.2fx, 4K %.2fx (target <= 4)\n",
                hdWide.peakOverInput, uhd.peakOverInput);
    std::printf("cpu time, 2 threads / 1 thread, 1080p f/1.4: %.2f (target <= 1.15)\n", two.cpuSeconds / one.cpuSeconds);
    std::printf("fft vs layered, f/1.4 at 480x270: RMSE/mean flat %.2e, deep %.2e (target <= 1e-3)\n",
                flatAccuracy.rmse, deepAccuracy.rmse);
    return 0;
}
