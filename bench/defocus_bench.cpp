// The focus processor's cost against blur size (Potmesil & Chakravarty Table 2: the time roughly doubles per
// f-stop, with the area of the circle of confusion). The generated frame of bench_frames.h, disc PSF; ratios
// are against f/16 measured in the same run.
#include <benchmark/benchmark.h>

#include <OpenImageIO/imagebufalgo.h>

#include <cmath>
#include <cstdio>
#include <map>
#include <utility>

#include "bench_frames.h"
#include "focus/defocus.h"
#include "tuned_heap.h"

namespace {

using focus::bench::benchLens;
using focus::bench::frame;

constexpr double kFStops[] = {16.0, 8.0, 4.0, 2.8, 2.0, 1.4};

void defocusFrame(benchmark::State& state, int width, int height)
{
    const double fNumber = kFStops[state.range(0)];
    const OIIO::ImageBuf& src = frame(width, height);
    focus::DefocusOptions options;
    options.method = focus::DefocusMethod::Potmesil;  // eq. 22: the processor of Table 2
    options.psf.kind = focus::PsfKind::Disc;
    focus::DefocusStats stats;
    options.stats = &stats;
    for (auto _ : state) {
        OIIO::ImageBuf dst;
        if (!focus::defocus(dst, src, benchLens(fNumber), options)) {
            state.SkipWithError(dst.geterror().c_str());
            return;
        }
        benchmark::DoNotOptimize(dst.localpixels());
    }
    state.SetLabel("f/" + std::to_string(fNumber).substr(0, 4));
    state.counters["samples/s"] = benchmark::Counter(double(width) * height, benchmark::Counter::kIsIterationInvariantRate);
    state.counters["fstop"] = fNumber;
    state.counters["width"] = width;
    state.counters["maxCoC_px"] = stats.maxCocDiameter_px;
    state.counters["levels"] = stats.bankLevels;
    state.counters["bank_ms"] = stats.bankSeconds * 1e3;
    state.counters["scatter_ms"] = stats.scatterSeconds * 1e3;
}

void BM_Defocus1080p(benchmark::State& state) { defocusFrame(state, 1920, 1080); }
void BM_Defocus270p(benchmark::State& state) { defocusFrame(state, 480, 270); }

BENCHMARK(BM_Defocus1080p)->DenseRange(0, 5)->Iterations(1)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_Defocus270p)->DenseRange(0, 5)->Unit(benchmark::kMillisecond)->UseRealTime();

/// The console report, keeping each run's time and counters for the ratios printed afterwards.
class RatioReporter : public benchmark::ConsoleReporter {
public:
    struct Measurement {
        double time_ms, maxCoc_px;
    };
    std::map<int, std::map<double, Measurement>> byWidth;  ///< width → f-number → measurement

    void ReportRuns(const std::vector<Run>& runs) override
    {
        for (const Run& run : runs)
            if (run.run_type == Run::RT_Iteration && !run.error_occurred && run.counters.count("fstop"))
                byWidth[int(run.counters.at("width"))][run.counters.at("fstop")] = {
                    run.GetAdjustedRealTime() * 1e3 / benchmark::GetTimeUnitMultiplier(run.time_unit),
                    run.counters.at("maxCoC_px")};
        ConsoleReporter::ReportRuns(runs);
    }

    void printRatios() const
    {
        for (const auto& [width, runs] : byWidth) {
            auto baseline = runs.find(16.0);
            if (baseline == runs.end())
                continue;
            std::printf("\n%d px wide, time against f/16 (%.1f ms) in this run:\n", width, baseline->second.time_ms);
            for (auto it = runs.rbegin(); it != runs.rend(); ++it)
                std::printf("  f/%-4g  max CoC %6.2f px  %8.1f ms  %6.2f x\n", it->first, it->second.maxCoc_px,
                            it->second.time_ms, it->second.time_ms / baseline->second.time_ms);
            auto widest = runs.find(1.4);
            if (widest != runs.end())
                std::printf("  time(f/1.4) : time(f/16) = %.2f\n", widest->second.time_ms / baseline->second.time_ms);
        }
    }
};

}  // namespace

int main(int argc, char** argv)
{
    focus::reexecWithTunedHeap(argv);  // as focustool runs
    benchmark::Initialize(&argc, argv);
    if (benchmark::ReportUnrecognizedArguments(argc, argv))
        return 1;
    RatioReporter reporter;
    benchmark::RunSpecifiedBenchmarks(&reporter);
    reporter.printRatios();
    benchmark::Shutdown();
    return 0;
}
