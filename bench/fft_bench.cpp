// The fft method's transform, engine against engine: the built-in Stockham FFT and FFTW (where this build holds
// it) on the padded tiles the fft method convolves (256 px plus twice a PSF radius, rounded up to a product of
// 2s, 3s and 5s), one thread. Per size: the best of seven 2-D forward transforms of a full tile, the same for a
// transform whose rows are half zeros (a slab's edge), and the ratio built-in / FFTW, measured side by side in
// this run. Target (issue 26): the built-in engine within 1.3x of FFTW, else FFTW is the default.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <vector>

#include "math/fft_float.h"

namespace {

using focus::detail::Cf;
using focus::detail::FftEngine;
using focus::detail::FftPlan;

constexpr int kTile_px = 256;           // src/defocus/fft_layers.cpp's tile
constexpr int kRadii_px[] = {8, 32, 64, 101, 128, 202};
constexpr int kRounds = 7;

/// Best-of-kRounds milliseconds of one 2-D transform; halfRows: the lower half of the rows zero and skipped.
double bestMs(const FftPlan& plan, bool halfRows)
{
    const int n = plan.size();
    std::vector<Cf> data(size_t(n) * size_t(n)), scratch(8 * size_t(n));
    std::vector<uint8_t> rowNonzero(size_t(n), 1);
    double best = 1e30;
    for (int round = 0; round < kRounds; ++round) {
        for (int y = 0; y < n; ++y) {
            rowNonzero[size_t(y)] = !halfRows || y < n / 2;
            for (int x = 0; x < n; ++x)
                data[size_t(y) * n + size_t(x)] =
                    rowNonzero[size_t(y)] ? Cf{float(std::sin(0.1 * x + y)), float(std::cos(0.07 * x * y))} : Cf{};
        }
        const auto start = std::chrono::steady_clock::now();
        plan.forward2d(data.data(), scratch.data(), rowNonzero.data());
        best = std::min(best, std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count());
    }
    return best;
}

}  // namespace

int main()
{
    const bool fftw = focus::detail::haveFftw();
    std::printf("fft engines, one thread, best of %d 2-D forward transforms (ms); built-in vs %s\n", kRounds,
                focus::detail::fftEngineName(FftEngine::Fftw));
    std::printf("%6s %6s %10s %10s %8s %12s %12s %8s %10s\n", "radius", "n", "built-in", "fftw", "ratio",
                "half built-in", "half fftw", "ratio", "plan ms");
    double worst = 0.0;
    for (int radius : kRadii_px) {
        const int n = focus::detail::fftSize(kTile_px + 2 * radius);
        const auto builtin = FftPlan::make(n, FftEngine::Builtin);
        const double full = bestMs(*builtin, false), half = bestMs(*builtin, true);
        if (!fftw) {
            std::printf("%6d %6d %10.2f %10s %8s %12.2f %12s %8s %10s\n", radius, n, full, "-", "-", half, "-", "-", "-");
            continue;
        }
        const auto planStart = std::chrono::steady_clock::now();
        const auto other = FftPlan::make(n, FftEngine::Fftw);  // plans once per size and process
        const double planMs = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - planStart).count();
        const double fullFftw = bestMs(*other, false), halfFftw = bestMs(*other, true);
        worst = std::max({worst, full / fullFftw, half / halfFftw});
        std::printf("%6d %6d %10.2f %10.2f %8.2f %12.2f %12.2f %8.2f %10.0f\n", radius, n, full, fullFftw,
                    full / fullFftw, half, halfFftw, half / halfFftw, planMs);
    }
    if (fftw)
        std::printf("built-in / FFTW, worst size: %.2fx (target <= 1.3x; the fft method uses %s)\n", worst,
                    focus::detail::fftEngineName(focus::detail::defaultFftEngine()));
    return 0;
}
