// Adaptive against uniform refocus of deep images (Soler et al. 2009 §4.2, Figs. 8–9: 14.7–61× fewer primary
// rays at equal quality). Per scene: a high-spp uniform refocus is the reference; the adaptive result's RMSE
// against it is matched by doubling the uniform spp until it is reached (the spp interpolated in log–log between
// the last two), and the ratios of lens rays and of wall time at that spp, measured in the same run, are printed:
// the defaults at k = 100 and 1000, and at k = 1000 with ρ scaled by a tenth (RefocusOptions::densityScale).
// Scenes: samples/potmesil.json, edges.json, bokeh.json rendered deep (every surface), and the Weta deep passes
// Balls + Trunks of ../shared/data/openexr-images/deep/ when present (a crop, merged).
#include <benchmark/benchmark.h>

#include <OpenImageIO/imagebufalgo.h>

#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "tuned_heap.h"
#include "focus/refocus.h"
#include "focus/render.h"
#include "focus/scene.h"

namespace {

constexpr int kReferenceSpp = 2048;
constexpr int kLargestSpp = 4096;

struct Case {
    std::string name;
    OIIO::ImageBuf deep;
    focus::Lens lens;
    OIIO::ROI roi;  ///< the pixels compared (and refocused)
};

struct Result {
    std::string name;
    double quality = 0.0, densityScale = 1.0, adaptiveRmse = 0.0, matchedSpp = 0.0, rayRatio = 0.0, timeRatio = 0.0,
           bound = 0.0;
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

/// The pixels compared: roi less a margin of a sixteenth of its width (rays from the frame's edge leave it, a
/// steep fall-off neither sampler is about), R, G, B.
OIIO::ROI compared(const OIIO::ROI& roi)
{
    const int margin = roi.width() / 16;
    return OIIO::ROI(roi.xbegin + margin, roi.xend - margin, roi.ybegin + margin, roi.yend - margin, 0, 1, 0, 3);
}

/// The reference: two uniform runs of kReferenceSpp with other seeds, averaged, and the mean square of its own
/// noise, |r₁ − r₂|²/4. A reference is a Monte Carlo estimate too (bokeh's highlights leave 0.02 RMS at 1024
/// spp): its noise adds to every error measured against it, and is taken out (errorAgainst).
struct Reference {
    OIIO::ImageBuf image;
    double noiseMeanSquare = 0.0;
};

/// RMS error against the reference's expectation: E|a − r|² = |a − t|² + E|r − t|² for independent noise.
double errorAgainst(const OIIO::ImageBuf& a, const Reference& reference, const OIIO::ROI& roi)
{
    const double rms = OIIO::ImageBufAlgo::compare(a, reference.image, 0.0f, 0.0f, compared(roi)).rms_error;
    return std::sqrt(std::max(0.0, rms * rms - reference.noiseMeanSquare));
}

bool run(const Case& c, bool adaptive, double parameter, OIIO::ImageBuf& out, focus::RefocusStats& stats,
         uint32_t seed = 0, double densityScale = 1.0)
{
    focus::RefocusOptions options;
    options.seed = seed;
    options.densityScale = densityScale;
    options.adaptive = adaptive;
    options.spp = int(parameter);
    options.frequency.quality = parameter;
    options.stats = &stats;
    return focus::refocus(out, c.deep, c.lens, options, c.roi);
}

/// Per compared pixel, the variance of one ray's R, G, B (their mean) about the pixel's value: from kOneRayRuns
/// uniform runs of one ray each, seeded apart.
std::vector<double> oneRayVariance(const Case& c)
{
    constexpr int kOneRayRuns = 64;
    const OIIO::ROI in = compared(c.roi);
    std::vector<double> sum(size_t(in.npixels()) * 3, 0.0), squares(sum.size(), 0.0);
    for (int k = 0; k < kOneRayRuns; ++k) {
        OIIO::ImageBuf image;
        focus::RefocusStats stats;
        run(c, false, 1, image, stats, 100 + uint32_t(k));
        size_t i = 0;
        for (OIIO::ImageBuf::ConstIterator<float> it(image, in); !it.done(); ++it)
            for (int ch = 0; ch < 3; ++ch, ++i)
                sum[i] += it[ch], squares[i] += double(it[ch]) * it[ch];
    }
    std::vector<double> variance(size_t(in.npixels()), 0.0);
    for (size_t i = 0; i < sum.size(); ++i) {
        const double mean = sum[i] / kOneRayRuns;
        variance[i / 3] += std::max(0.0, squares[i] / kOneRayRuns - mean * mean) / 3.0 * kOneRayRuns
                           / (kOneRayRuns - 1);
    }
    return variance;
}

/// The most any per-pixel allocation of rays could save against uniform spp N, knowing every pixel's one-ray
/// variance V: at least one ray per pixel, n ∝ √V elsewhere (the fewest rays for a mean square error of
/// mean(V)/N when error falls as 1/n), N·pixels / Σn. What adaptive lens sampling can reach at best, unless it
/// shares rays between pixels.
double perPixelBound(const std::vector<double>& variance, double uniformSpp)
{
    double meanVariance = 0.0;
    for (double v : variance)
        meanVariance += v / double(variance.size());
    const double target = meanVariance / uniformSpp;
    auto allocate = [&](double scale, double* error) {
        double total = 0.0, squares = 0.0;
        for (double v : variance) {
            const double n = std::max(1.0, scale * std::sqrt(v));
            total += n, squares += v / n;
        }
        *error = squares / double(variance.size());
        return total;
    };
    double low = 1e-6, high = 1e9, error = 0.0;
    for (int i = 0; i < 200; ++i) {
        const double mid = std::sqrt(low * high);
        allocate(mid, &error);
        (error > target ? low : high) = mid;
    }
    return uniformSpp * double(variance.size()) / allocate(high, &error);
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

/// The adaptive runs: k of eq. 6 and the density scale, the defaults at two k and ρ scaled by a tenth at k=1000.
struct Variant {
    double quality, densityScale;
};
constexpr Variant kVariants[] = {{100.0, 1.0}, {1000.0, 1.0}, {1000.0, 0.1}};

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
        OIIO::ImageBuf first, second, image;
        focus::RefocusStats stats;
        if (!run(c, false, kReferenceSpp, first, stats, 1) || !run(c, false, kReferenceSpp, second, stats, 2)) {
            state.SkipWithError(first.geterror().c_str());
            return;
        }
        Reference reference;
        OIIO::ImageBufAlgo::add(reference.image, first, second);
        OIIO::ImageBufAlgo::mul(reference.image, reference.image, 0.5f);
        const double halves = OIIO::ImageBufAlgo::compare(first, second, 0.0f, 0.0f, compared(c.roi)).rms_error;
        reference.noiseMeanSquare = halves * halves / 4.0;
        std::printf("%s: reference (uniform %d spp, two seeds) noise %.5f RMS, taken out of every error\n",
                    c.name.c_str(), 2 * kReferenceSpp, std::sqrt(reference.noiseMeanSquare));
        std::vector<Result> adaptive;
        std::vector<focus::RefocusStats> adaptiveStats;
        for (const Variant& v : kVariants) {
            Result r;
            r.name = c.name;
            r.quality = v.quality;
            r.densityScale = v.densityScale;
            if (!run(c, true, v.quality, image, stats, 0, v.densityScale)) {
                state.SkipWithError(image.geterror().c_str());
                return;
            }
            r.adaptiveRmse = errorAgainst(image, reference, c.roi);
            r.adaptiveRays = stats.lens_rays;
            r.imageSamples = stats.image_samples;
            adaptive.push_back(r);
            adaptiveStats.push_back(stats);
        }
        // The ladder climbs until it is below every adaptive error (or at kLargestSpp).
        double lowest = adaptive.front().adaptiveRmse;
        for (const Result& r : adaptive)
            lowest = std::min(lowest, r.adaptiveRmse);
        std::vector<Rung> ladder;
        for (int spp = 1; spp <= kLargestSpp && (ladder.empty() || ladder.back().rmse > lowest); spp *= 2) {
            run(c, false, spp, image, stats);
            ladder.push_back({double(spp), errorAgainst(image, reference, c.roi), stats.seconds});
        }
        const long long pixels = stats.image_samples;
        const std::vector<double> variance = oneRayVariance(c);
        for (size_t i = 0; i < adaptive.size(); ++i) {
            Result& r = adaptive[i];
            match(ladder, pixels, adaptiveStats[i], r);
            if (r.matchedSpp > 0.0)
                r.bound = perPixelBound(variance, r.matchedSpp);
            const std::string name = "k" + std::to_string(int(r.quality)) + (r.densityScale < 1.0 ? "_ds" : "");
            state.counters["lens_ray_ratio_" + name] = r.rayRatio;
            state.counters["time_ratio_" + name] = r.timeRatio;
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
    std::printf("\nAdaptive against uniform refocus at equal RMSE (reference: uniform spp=%d, its noise "
                "taken out; ratios from this run):\n", 2 * kReferenceSpp);
    for (const Result& r : results())
        std::printf("  %-18s k=%-5g densityscale %-4g adaptive RMSE %.5f, %lld image samples, %lld lens rays; "
                    "matching uniform spp %.1f: lens rays %.2f x (per-pixel bound %.1f x), time %.2f x %s\n",
                    r.name.c_str(), r.quality, r.densityScale, r.adaptiveRmse, r.imageSamples, r.adaptiveRays,
                    r.matchedSpp,
                    r.rayRatio, r.bound, r.timeRatio, r.note.c_str());
    benchmark::Shutdown();
    return 0;
}
