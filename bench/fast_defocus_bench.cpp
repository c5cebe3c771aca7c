// Space-variant defocus whose cost should not grow with the blur: method=fft (each slab convolved in the
// frequency domain, Potmesil & Chakravarty §5) against the brute-force scatter it replaces (method=layered),
// on the generated 1080p frame (bench_frames.h) flat and deep (about 3 samples a pixel), at apertures whose
// largest circle of confusion is 4, 16, 64 and 128 px across, for the disc, blades and lommel PSFs. Prints
// megapixels per second, every time as a ratio to the brute-force scatter of the flat frame at 4 px (disc)
// measured in the same run, the accuracy of each fast run against the scatter of the same input, the peak
// memory over the input's size, and one thread against two. With --memory instead: the peak memory of the fft
// cases at 4 and 128 px (and the scatter's), each in a process of its own. With --blender-inputs DIR: the flat
// frame as bench/blender_defocus.py feeds it to Blender's Defocus node.
#include <benchmark/benchmark.h>

#include <OpenImageIO/deepdata.h>
#include <OpenImageIO/imagebufalgo.h>

#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <ctime>
#include <map>
#include <string>
#include <tuple>
#include <vector>

#include "accuracy.h"
#include "bench_frames.h"
#include "machine_scaling.h"
#include "process_memory.h"
#include "focus/defocus.h"
#include "focus/image_io.h"
#include "tuned_heap.h"

namespace {

constexpr int kWidth = 1920, kHeight = 1080;
constexpr double kCocDiameters_px[] = {4.0, 16.0, 64.0, 128.0};
constexpr double kThreadCocDiameters_px[] = {4.0, 64.0, 128.0};
constexpr int kThreadRounds = 5;
constexpr focus::PsfKind kPsfs[] = {focus::PsfKind::Disc, focus::PsfKind::Blades, focus::PsfKind::Lommel};

/// The flat frame as deep samples: the surface, a veil at 1.3 m (alpha 0.2, stripes) over all of it and a
/// layer at 4 m (alpha 0.4) in front of the surfaces behind 4 m: 2.8 samples a pixel.
const OIIO::ImageBuf& deepFrame()
{
    static OIIO::ImageBuf deep;
    if (deep.initialized())
        return deep;
    const OIIO::ImageBuf& flat = focus::bench::frame(kWidth, kHeight);
    OIIO::ImageSpec spec(kWidth, kHeight, 6, OIIO::TypeFloat);
    spec.channelnames = {"R", "G", "B", "A", "Z", "ZBack"};
    spec.alpha_channel = 3, spec.z_channel = 4;
    spec.deep = true;
    deep.reset(spec);
    OIIO::DeepData& data = *deep.deepdata();
    std::vector<unsigned> counts;
    for (int y = 0; y < kHeight; ++y)
        for (int x = 0; x < kWidth; ++x)
            counts.push_back(flat.getchannel(x, y, 0, 4) > 4.0f ? 3u : 2u);
    data.set_all_samples(counts);
    for (int y = 0; y < kHeight; ++y)
        for (int x = 0; x < kWidth; ++x) {
            const int64_t p = deep.pixelindex(x, y, 0);
            const float stripe = (x / 16) % 2 ? 0.2f : 0.05f;
            std::vector<std::vector<float>> samples = {{stripe, 0.1f, 0.15f, 0.2f, 1.3f, 1.3f}};
            if (counts[size_t(p)] == 3)
                samples.push_back({0.3f, 0.2f * float(y % 48 < 24), 0.1f, 0.4f, 4.0f, 4.0f});
            std::vector<float> surface(6);
            flat.getpixel(x, y, surface.data(), 5);
            surface[5] = surface[4];
            samples.push_back(surface);
            for (size_t s = 0; s < samples.size(); ++s)
                for (int c = 0; c < 6; ++c)
                    data.set_deep_value(p, c, int(s), samples[s][size_t(c)]);
        }
    return deep;
}

/// The deep samples' values, bytes (what a deep file holds, less its per-pixel counts).
double inputDeepBytes(const OIIO::DeepData& deep)
{
    double samples = 0.0;
    for (unsigned n : deep.all_samples())
        samples += n;
    return samples * double(deep.samplesize());
}

/// The f-number whose largest circle on the frame (at 1 m or 10 m) is `diameter_px` across: CoC ∝ 1/N.
focus::Lens lensFor(double diameter_px)
{
    const focus::Lens f1 = focus::bench::benchLens(1.0);
    double widest_px = 0.0;
    for (double depth_m : {1.0, 10.0})
        widest_px = std::max(widest_px, 2.0 * std::abs(focus::sampleCocRadius_px(f1, depth_m, kWidth, 1)));
    return focus::bench::benchLens(widest_px / diameter_px);
}

using focus::bench::Memory;

struct Case {
    bool deep;
    focus::PsfKind psf;
    double diameter_px;
    focus::DefocusMethod method;
    int threads;      ///< 0 = all
    int merged = -1;  ///< fftMergedLevels; −1 = the default
    bool again = false;  ///< a later round of a case (only its time is kept, for the fastest of the rounds)

    std::string name() const
    {
        return std::string(deep ? "deep/" : "flat/") + focus::psfKindName(psf) + "/coc:"
               + std::to_string(int(diameter_px)) + (method == focus::DefocusMethod::Fft ? "/fft" : "/scatter")
               + (threads ? "/threads:" + std::to_string(threads) : "")
               + (merged >= 0 ? "/merged:" + std::to_string(merged) : "") + (again ? "/again" : "");
    }
    auto key() const { return std::make_tuple(deep, int(psf), diameter_px); }
};

struct Result {
    Case c;
    double seconds = 0.0, maxCoc_px = 0.0, peakOverInput = 0.0, rmse = -1.0, maxError = -1.0;
    double cpuSeconds = 0.0;  ///< all threads: the work, which a loaded machine does not inflate
    int fftKernels = 0;
};

std::vector<Result> results;
std::map<std::tuple<bool, int, double>, OIIO::ImageBuf> references;  ///< the scatter's output per input

using focus::bench::accuracy;

const OIIO::ImageBuf& inputOf(const Case& c) { return c.deep ? deepFrame() : focus::bench::frame(kWidth, kHeight); }

/// What the peak is measured against: the flat frame's pixels, the deep frame's sample values.
double inputBytes(const OIIO::ImageBuf& src)
{
    return src.deep() ? inputDeepBytes(*src.deepdata()) : double(src.spec().image_bytes());
}

focus::DefocusOptions optionsOf(const Case& c)
{
    focus::DefocusOptions options;
    options.method = c.method;
    options.psf.kind = c.psf;
    if (c.merged >= 0)
        options.fftMergedLevels = c.merged;
    options.releaseFreedMemory = true;  // as focustool runs it
    return options;
}

void run(benchmark::State& state, Case c)
{
    const OIIO::ImageBuf& src = inputOf(c);
    focus::DefocusOptions options = optionsOf(c);
    focus::DefocusStats stats;
    options.stats = &stats;
    OIIO::ImageBuf dst;
    const double before = Memory::restart();
    const std::clock_t cpuStart = std::clock();
    for (auto _ : state) {
        dst.reset();
        if (!focus::defocus(dst, src, lensFor(c.diameter_px), options, {}, c.threads)) {
            state.SkipWithError(dst.geterror().c_str());
            return;
        }
    }
    Result r{c};
    r.cpuSeconds = double(std::clock() - cpuStart) / CLOCKS_PER_SEC;
    r.peakOverInput = (Memory::peak() - before) / inputBytes(src);
    r.maxCoc_px = stats.maxCocDiameter_px;
    r.fftKernels = stats.fftKernels;
    if (c.method == focus::DefocusMethod::Layered && c.threads == 0) {
        references.clear();  // keep one frame's worth: the cases of one input follow its scatter
        references[c.key()] = dst;
    }
    else if (references.count(c.key()))
        std::tie(r.rmse, r.maxError) = accuracy(dst, references[c.key()]);
    results.push_back(r);
    state.counters["MP/s"] = benchmark::Counter(kWidth * kHeight * 1e-6, benchmark::Counter::kIsIterationInvariantRate);
    state.counters["maxCoC_px"] = stats.maxCocDiameter_px;
    state.counters["peak/input"] = r.peakOverInput;
}

/// Per input the scatter first (the fft runs' reference), then fft; at the largest circles of the flat disc
/// frame also fft with other merged levels. Then the flat frame's fft at 4 and 128 px twice more, side by side,
/// and last the flat disc frame on one and two threads at 4, 64 and 128 px in kThreadRounds interleaved rounds:
/// the aperture ratios keep the fastest of three, the thread ratios also the median of the rounds' own, since
/// this machine's speed drifts from minute to minute (by ±40 % between runs seconds apart) and a ratio of two
/// single runs minutes apart says more about the drift than about the aperture or the threads.
void registerCases()
{
    std::vector<Case> cases;
    for (bool deep : {false, true})
        for (focus::PsfKind psf : kPsfs)
            for (double d : kCocDiameters_px) {
                cases.push_back({deep, psf, d, focus::DefocusMethod::Layered, 0});
                cases.push_back({deep, psf, d, focus::DefocusMethod::Fft, 0});
                if (deep || psf != focus::PsfKind::Disc || d < 64.0)
                    continue;
                for (int merged : {0, 1, 2, 4})
                    cases.push_back({deep, psf, d, focus::DefocusMethod::Fft, 0, merged});
            }
    for (int round = 1; round < 3; ++round)  // the flat frame's 4 and 128 px cases again, side by side
        for (focus::PsfKind psf : kPsfs)
            for (double d : {4.0, 128.0})
                cases.push_back({false, psf, d, focus::DefocusMethod::Fft, 0, -1, true});
    for (double d : kThreadCocDiameters_px)
        for (int round = 0; round < kThreadRounds; ++round)  // 1 then 2 threads, then 2 then 1: drift cancels
            for (int threads : round % 2 ? std::vector<int>{2, 1} : std::vector<int>{1, 2})
                cases.push_back({false, focus::PsfKind::Disc, d, focus::DefocusMethod::Fft, threads});
    for (const Case& c : cases)
        benchmark::RegisterBenchmark(c.name().c_str(), run, c)
            ->Iterations(1)->Unit(benchmark::kMillisecond)->UseRealTime();
}

class Reporter : public benchmark::ConsoleReporter {
public:
    void ReportRuns(const std::vector<Run>& runs) override
    {
        for (const Run& run : runs)
            if (!run.error_occurred && !results.empty() && results.back().seconds == 0.0)  // the run just pushed
                results.back().seconds = run.GetAdjustedRealTime() / benchmark::GetTimeUnitMultiplier(run.time_unit);
        ConsoleReporter::ReportRuns(runs);
    }
};

/// The fastest run of a case (cases repeated in rounds have several).
const Result* find(bool deep, focus::PsfKind psf, double d, focus::DefocusMethod method, int threads = 0)
{
    const Result* fastest = nullptr;
    for (const Result& r : results)
        if (r.c.deep == deep && r.c.psf == psf && r.c.diameter_px == d && r.c.method == method
            && r.c.threads == threads && r.c.merged < 0 && r.seconds > 0.0
            && (!fastest || r.seconds < fastest->seconds))
            fastest = &r;
    return fastest;
}

/// The median over the thread rounds of one thread's time over two threads' in the same round: the two runs of
/// a round are seconds apart, so the machine's drift between rounds leaves it alone.
double medianThreadRatio(double d)
{
    std::vector<double> one, two;
    for (const Result& r : results)
        if (!r.c.deep && r.c.psf == focus::PsfKind::Disc && r.c.diameter_px == d && r.c.threads > 0 && r.seconds > 0.0)
            (r.c.threads == 1 ? one : two).push_back(r.seconds);
    std::vector<double> ratios;
    for (size_t i = 0; i < std::min(one.size(), two.size()); ++i)
        ratios.push_back(one[i] / two[i]);
    if (ratios.empty())
        return 0.0;
    std::sort(ratios.begin(), ratios.end());
    return ratios[ratios.size() / 2];
}

void printSummary()
{
    const Result* baseline = find(false, focus::PsfKind::Disc, 4.0, focus::DefocusMethod::Layered);
    if (!baseline)
        return;
    std::printf("\nx base: time over the baseline's; cpu s: all threads' CPU time; speedup: scatter time over fft "
                "time; RMSE and max error of the colour over the scatter's mean colour; mem: peak resident memory "
                "added by the run (output included) over the input's size (flat: RGBA+Z float; deep: its samples' "
                "values)\n");
    const double mp = kWidth * kHeight * 1e-6;
    std::printf("\nbaseline: the scatter (method=layered), flat 1080p, disc, max CoC 4 px: %.0f ms, %.2f MP/s\n",
                baseline->seconds * 1e3, mp / baseline->seconds);
    std::printf("%-5s %-7s %9s | %9s %7s %6s %7s | %9s %7s %6s %7s %7s | %9s %9s | %5s %5s\n", "input", "psf", "CoC",
                "scatter", "MP/s", "x base", "cpu s", "fft", "MP/s", "x base", "cpu s", "speedup", "RMSE/mean",
                "max/mean", "mem s", "mem f");
    for (const Result& r : results) {
        if (r.c.method != focus::DefocusMethod::Fft || r.c.threads != 0 || r.c.again)
            continue;
        const std::string variant = r.c.merged >= 0 ? " m" + std::to_string(r.c.merged) : "";
        const Result* s = find(r.c.deep, r.c.psf, r.c.diameter_px, focus::DefocusMethod::Layered);
        const double st = s ? s->seconds : NAN;
        std::printf("%-5s %-7s %6.1f%-3s | %7.0fms %7.2f %6.2f %7.1f | %7.0fms %7.2f %6.2f %7.1f %7.1f | %9.2e %9.2e | "
                    "%5.2f %5.2f\n",
                    r.c.deep ? "deep" : "flat", focus::psfKindName(r.c.psf), r.maxCoc_px, variant.c_str(), st * 1e3,
                    mp / st, st / baseline->seconds, s ? s->cpuSeconds : NAN, r.seconds * 1e3, mp / r.seconds,
                    r.seconds / baseline->seconds, r.cpuSeconds, st / r.seconds, r.rmse, r.maxError,
                    s ? s->peakOverInput : NAN, r.peakOverInput);
    }
    for (bool deep : {false, true})
        for (focus::PsfKind psf : kPsfs) {
            const Result* small = find(deep, psf, 4.0, focus::DefocusMethod::Fft);
            const Result* large = find(deep, psf, 128.0, focus::DefocusMethod::Fft);
            if (small && large)
                std::printf("fft %s %-7s time(CoC 128 px) / time(CoC 4 px) = %.2f (cpu time %.2f)%s\n",
                            deep ? "deep" : "flat", focus::psfKindName(psf), large->seconds / small->seconds,
                            large->cpuSeconds / small->cpuSeconds, deep ? "" : ", fastest of 3 rounds");
        }
}

/// One thread against two: the thread rounds, then the machine's own scaling measured right after them (the
/// ceiling the memory traffic sets, beside arithmetic alone), since both drift from minute to minute here.
void printThreadSummary()
{
    bool any = false;
    for (double d : kThreadCocDiameters_px) {
        const Result* one = find(false, focus::PsfKind::Disc, d, focus::DefocusMethod::Fft, 1);
        const Result* two = find(false, focus::PsfKind::Disc, d, focus::DefocusMethod::Fft, 2);
        if (!one || !two)
            continue;
        if (!any)
            std::printf("\n");
        any = true;
        std::printf("fft flat disc CoC %.0f px, %d rounds: fastest 1 thread %.0f ms, 2 threads %.0f ms: %.2fx; "
                    "median of the rounds' ratios %.2fx\n",
                    d, kThreadRounds, one->seconds * 1e3, two->seconds * 1e3, one->seconds / two->seconds,
                    medianThreadRatio(d));
    }
    if (!any)
        return;
    std::printf("this machine right after, one thread against two (fastest of 5; memory: a 256 MiB buffer):");
    for (const focus::bench::Scaling& s : focus::bench::machineScaling())
        std::printf(" %s %.2fx;", s.name, s.speedup());
    std::printf("\n");
}

/// The peak memory of one case over its input, measured in a child forked before any frame or thread exists:
/// in one long process the heap that earlier cases left fragmented inflates the peaks of the later ones.
double isolatedPeak(const Case& c)
{
    int channel[2];
    if (pipe(channel) != 0)
        return NAN;
    const pid_t child = fork();
    if (child == 0) {
        close(channel[0]);
        const OIIO::ImageBuf& src = inputOf(c);
        OIIO::ImageBuf dst;
        const double before = Memory::restart();
        double peak = NAN;
        if (focus::defocus(dst, src, lensFor(c.diameter_px), optionsOf(c), {}, c.threads))
            peak = (Memory::peak() - before) / inputBytes(src);
        const bool sent = write(channel[1], &peak, sizeof peak) == sizeof peak;
        _exit(sent ? 0 : 1);
    }
    close(channel[1]);
    double peak = NAN;
    if (child < 0 || read(channel[0], &peak, sizeof peak) != sizeof peak)
        peak = NAN;
    close(channel[0]);
    if (child > 0)
        waitpid(child, nullptr, 0);
    return peak;
}

void printIsolatedPeaks()
{
    std::printf("peak resident memory added by one run (output included) over the input's size (flat: RGBA+Z "
                "float; deep: its samples' values), each run in a process of its own\n");
    std::printf("%-5s %-7s %6s %9s %9s\n", "input", "psf", "CoC", "scatter", "fft");
    for (bool deep : {false, true})
        for (focus::PsfKind psf : kPsfs)
            for (double d : {4.0, 128.0}) {
                const double scatter = isolatedPeak({deep, psf, d, focus::DefocusMethod::Layered, 0});
                const double fft = isolatedPeak({deep, psf, d, focus::DefocusMethod::Fft, 0});
                std::printf("%-5s %-7s %6.0f %9.2f %9.2f\n", deep ? "deep" : "flat", focus::psfKindName(psf), d,
                            scatter, fft);
                std::fflush(stdout);
            }
}

/// DIR/frame.exr, the flat frame (RGBA+Z, what focustool reads), and for Blender DIR/rgba.exr, its colour and
/// alpha, and DIR/z.exr, its depth as a grey image (Blender's Image node gives only R, G, B and A), in float.
int writeBlenderInputs(const std::string& dir)
{
    const OIIO::ImageBuf& frame = focus::bench::frame(kWidth, kHeight);
    const OIIO::ImageBuf rgba = OIIO::ImageBufAlgo::channels(frame, 4, {0, 1, 2, 3});
    const OIIO::ImageBuf depth = OIIO::ImageBufAlgo::channels(frame, 3, {4, 4, 4}, {}, {"R", "G", "B"});
    std::string error;
    if (!focus::writeImageAtomically(frame, dir + "/frame.exr", &error, "float")
        || !focus::writeImageAtomically(rgba, dir + "/rgba.exr", &error, "float")
        || !focus::writeImageAtomically(depth, dir + "/z.exr", &error, "float")) {
        std::fprintf(stderr, "fast_defocus_bench: %s\n", error.c_str());
        return 1;
    }
    return 0;
}

}  // namespace

int main(int argc, char** argv)
{
    focus::reexecWithTunedHeap(argv);  // as focustool runs
    if (argc == 3 && std::string(argv[1]) == "--blender-inputs")
        return writeBlenderInputs(argv[2]);
    if (argc == 2 && std::string(argv[1]) == "--memory") {
        printIsolatedPeaks();
        return 0;
    }
    benchmark::Initialize(&argc, argv);
    if (benchmark::ReportUnrecognizedArguments(argc, argv))
        return 1;
    registerCases();
    Reporter reporter;
    benchmark::RunSpecifiedBenchmarks(&reporter);
    printSummary();
    printThreadSummary();
    benchmark::Shutdown();
    return 0;
}
