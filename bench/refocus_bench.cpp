// Adaptive against uniform refocus of deep images (Soler et al. 2009 §4.2, Figs. 8–9: 14.7–61× fewer primary
// rays at equal quality). Per scene: a high-spp uniform refocus is the reference; the adaptive result's RMSE
// against it is matched by doubling the uniform spp until it is reached (the spp interpolated in log–log between
// the last two), and the ratios of lens rays and of wall time at that spp, measured in the same run, are printed.
// Scenes: samples/potmesil.json, edges.json, bokeh.json rendered deep (every surface), and the Weta deep passes
// Balls + Trunks of ../shared/data/openexr-images/deep/ when present (a crop, merged).
#include <benchmark/benchmark.h>

#include <OpenImageIO/imagebufalgo.h>

#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "focus/tuned_heap.h"
#include "focus/refocus.h"
#include "focus/render.h"
#include "focus/scene.h"

namespace {

constexpr int kReferenceSpp = 1024;
constexpr int kLargestSpp = 512;

struct Case {
    std::string name;
    OIIO::ImageBuf deep;
    focus::Lens lens;
    OIIO::ROI roi;  ///< the pixels compared (and refocused)
};

struct Result {
    std::string name;
    double quality = 0.0, adaptiveRmse = 0.0, matchedSpp = 0.0, rayRatio = 0.0, timeRatio = 0.0;
    long long adaptiveRays = 0, imageSamples = 0;
    std::string note;
};

std::vector<Result>& results()
{
    static std::vector<Result> all;
    return all;
}

bool sceneCase(const char* file, double fNumber, double focus, int width, Case& c, std::string& why)
{
    focus::Scene scene;
    if (!focus::loadScene(std::string(FOCUS_BENCH_SAMPLES) + "/" + file, scene, &why))
        return false;
    focus::DeepOptions options;
    options.width = width;
    options.height = width * scene.camera.height / scene.camera.width;
    options.supersample = 3;
    options.hits = focus::DeepHits::All;
    if (!focus::renderDeep(c.deep, scene, options)) {
        why = c.deep.geterror();
        return false;
    }
    c.name = file;
    c.lens.focalLength_mm = scene.camera.focalLength_mm;
    c.lens.sensorWidth_mm = scene.camera.sensorWidth_mm;
    c.lens.sceneUnits = scene.units;
    c.lens.fNumber = fNumber;
    c.lens.focusDistance_mm = focus * focus::millimetresPer(scene.units);
    c.roi = c.deep.roi();
    c.roi.chbegin = 0, c.roi.chend = 4;
    return true;
}

/// Weta's Balls and Trunks passes merged, a 256 × 144 crop of the 1024 × 576 frame; depth read as centimetres,
/// a 50 mm lens on 36 mm film at f/2 focused at 3 m.
bool wetaCase(Case& c, std::string& why)
{
    const std::string dir = std::string(FOCUS_BENCH_SHARED) + "/data/openexr-images/deep/";
    OIIO::ImageBuf balls(dir + "Balls.exr"), trunks(dir + "Trunks.exr");
    if (!balls.read(0, 0, true, OIIO::TypeFloat) || !trunks.read(0, 0, true, OIIO::TypeFloat)) {
        why = "no Weta deep passes in " + dir;
        return false;
    }
    const OIIO::ROI crop(448, 704, 232, 376);
    OIIO::ImageBuf merged = OIIO::ImageBufAlgo::deep_merge(balls, trunks);
    if (!OIIO::ImageBufAlgo::copy(c.deep, merged, OIIO::TypeFloat, crop)) {
        why = c.deep.geterror();
        return false;
    }
    c.name = "weta Balls+Trunks";
    c.lens.focalLength_mm = 50.0;
    c.lens.sensorWidth_mm = 36.0;
    c.lens.sceneUnits = focus::LengthUnit::Centimetre;
    c.lens.fNumber = 2.0;
    c.lens.focusDistance_mm = 3000.0;
    c.roi = crop;
    c.roi.chbegin = 0, c.roi.chend = 4;
    return true;
}

/// RMS error of R, G, B over roi less a margin of a sixteenth of its width: rays from the frame's edge leave
/// it, a steep fall-off neither sampler is about.
double rmse(const OIIO::ImageBuf& a, const OIIO::ImageBuf& b, const OIIO::ROI& roi)
{
    const int margin = roi.width() / 16;
    const OIIO::ROI interior(roi.xbegin + margin, roi.xend - margin, roi.ybegin + margin, roi.yend - margin, 0, 1,
                             0, 3);
    return OIIO::ImageBufAlgo::compare(a, b, 0.0f, 0.0f, interior).rms_error;
}

bool run(const Case& c, bool adaptive, double parameter, OIIO::ImageBuf& out, focus::RefocusStats& stats)
{
    focus::RefocusOptions options;
    options.adaptive = adaptive;
    options.spp = int(parameter);
    options.frequency.quality = parameter;
    options.stats = &stats;
    return focus::refocus(out, c.deep, c.lens, options, c.roi);
}

/// One uniform run of the doubling ladder.
struct Rung {
    double spp, rmse, seconds;
};

/// The adaptive run matched on the ladder: the spp whose RMSE equals it, log–log between the two rungs around
/// it, and the time linear in spp between them.
void match(const std::vector<Rung>& ladder, long long pixels, const focus::RefocusStats& a, Result& r)
{
    for (size_t i = 0; i < ladder.size(); ++i) {
        if (ladder[i].rmse > r.adaptiveRmse)
            continue;
        double seconds = ladder[i].seconds;
        r.matchedSpp = ladder[i].spp;
        if (i > 0) {
            const Rung& p = ladder[i - 1];
            const double f = std::log(p.rmse / r.adaptiveRmse) / std::log(p.rmse / ladder[i].rmse);
            r.matchedSpp = p.spp * std::pow(ladder[i].spp / p.spp, f);
            seconds = p.seconds + (ladder[i].seconds - p.seconds) * (r.matchedSpp - p.spp) / (ladder[i].spp - p.spp);
        }
        r.rayRatio = r.matchedSpp * double(pixels) / double(a.lens_rays);
        r.timeRatio = seconds / a.seconds;
        return;
    }
    r.note = "(uniform spp " + std::to_string(kLargestSpp) + " did not reach it)";
}

constexpr double kQualities[] = {100.0, 1000.0};

void BM_AdaptiveAgainstUniform(benchmark::State& state, bool weta, const char* file, double fNumber, double focus)
{
    Case c;
    std::string why;
    if (!(weta ? wetaCase(c, why) : sceneCase(file, fNumber, focus, 160, c, why))) {
        std::printf("skipped %s: %s\n", weta ? "the Weta deep passes" : file, why.c_str());
        state.SkipWithError(why.c_str());
        return;
    }
    for (auto _ : state) {
        OIIO::ImageBuf reference, image;
        focus::RefocusStats stats;
        if (!run(c, false, kReferenceSpp, reference, stats)) {
            state.SkipWithError(reference.geterror().c_str());
            return;
        }
        std::vector<Rung> ladder;
        for (int spp = 1; spp <= kLargestSpp; spp *= 2) {
            run(c, false, spp, image, stats);
            ladder.push_back({double(spp), rmse(image, reference, c.roi), stats.seconds});
        }
        const long long pixels = stats.image_samples;
        for (double quality : kQualities) {
            Result r;
            r.name = c.name;
            r.quality = quality;
            if (!run(c, true, quality, image, stats)) {
                state.SkipWithError(image.geterror().c_str());
                return;
            }
            r.adaptiveRmse = rmse(image, reference, c.roi);
            r.adaptiveRays = stats.lens_rays;
            r.imageSamples = stats.image_samples;
            match(ladder, pixels, stats, r);
            state.counters["lens_ray_ratio_k" + std::to_string(int(quality))] = r.rayRatio;
            state.counters["time_ratio_k" + std::to_string(int(quality))] = r.timeRatio;
            results().push_back(r);
        }
    }
}

BENCHMARK_CAPTURE(BM_AdaptiveAgainstUniform, potmesil, false, "potmesil.json", 2.8, 550.0)
    ->Iterations(1)->Unit(benchmark::kSecond)->UseRealTime();
BENCHMARK_CAPTURE(BM_AdaptiveAgainstUniform, edges, false, "edges.json", 1.4, 3.0)
    ->Iterations(1)->Unit(benchmark::kSecond)->UseRealTime();
BENCHMARK_CAPTURE(BM_AdaptiveAgainstUniform, bokeh, false, "bokeh.json", 1.4, 2.0)
    ->Iterations(1)->Unit(benchmark::kSecond)->UseRealTime();
BENCHMARK_CAPTURE(BM_AdaptiveAgainstUniform, weta, true, "", 0.0, 0.0)
    ->Iterations(1)->Unit(benchmark::kSecond)->UseRealTime();

}  // namespace

int main(int argc, char** argv)
{
    focus::reexecWithTunedHeap(argv);  // as focustool runs
    benchmark::Initialize(&argc, argv);
    if (benchmark::ReportUnrecognizedArguments(argc, argv))
        return 1;
    benchmark::RunSpecifiedBenchmarks();
    std::printf("\nAdaptive against uniform refocus at equal RMSE (reference: uniform spp=%d; ratios from this "
                "run):\n", kReferenceSpp);
    for (const Result& r : results())
        std::printf("  %-18s k=%-5g adaptive RMSE %.5f, %lld image samples, %lld lens rays; matching uniform spp "
                    "%.1f: lens rays %.2f x, time %.2f x %s\n",
                    r.name.c_str(), r.quality, r.adaptiveRmse, r.imageSamples, r.adaptiveRays, r.matchedSpp,
                    r.rayRatio, r.timeRatio, r.note.c_str());
    benchmark::Shutdown();
    return 0;
}
