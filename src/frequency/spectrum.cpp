#include "frequency/spectrum.h"

#include <algorithm>
#include <cmath>
#include <complex>


namespace focus::detail {

PixelPlanes pixelPlanes(const OIIO::ImageBuf& image, const std::vector<int>& channels)
{
    const OIIO::ImageSpec& spec = image.spec();
    PixelPlanes planes{spec.width, spec.height, int(channels.size()), {}};
    planes.values.resize(size_t(planes.width) * planes.height * planes.channels);
    for (int y = 0; y < planes.height; ++y)
        for (int x = 0; x < planes.width; ++x)
            for (int c = 0; c < planes.channels; ++c)
                planes.values[(size_t(y) * planes.width + x) * planes.channels + c] =
                    image.getchannel(spec.x + x, spec.y + y, spec.z, channels[size_t(c)]);
    return planes;
}

int SpectrumWindow::ringsFor(int n) { return int(std::ceil(n / std::sqrt(2.0))) + 1; }

SpectrumWindow::SpectrumWindow(int n) : n_(n), rings_(ringsFor(n)), fft_(FftPlan::make(n))
{
    hann_.resize(size_t(n));
    for (int i = 0; i < n; ++i)
        hann_[size_t(i)] = 0.5 - 0.5 * std::cos(2.0 * M_PI * i / n);
    ring_.resize(size_t(n) * n);
    for (int ky = 0; ky < n; ++ky)
        for (int kx = 0; kx < n; ++kx) {
            // Signed frequencies, so that k and −k fall in one ring (the rings of a real signal's spectrum).
            const int fx = kx <= n / 2 ? kx : kx - n, fy = ky <= n / 2 ? ky : ky - n;
            ring_[size_t(ky) * n + kx] = int(std::lround(std::hypot(double(fx), double(fy))));
        }
}

double RadialSpectrum::acPower() const
{
    double sum = 0.0;
    for (size_t r = 1; r < power.size(); ++r)
        sum += std::max(power[r], 0.0);
    return sum;
}

namespace {

using Complex = std::complex<double>;

/// data ← its 2-D DFT through the window's plan (in float: the rings sum thousands of powers, far above float's
/// rounding).
void transform(std::vector<Cf>& data, const SpectrumWindow& window)
{
    std::vector<Cf> scratch(8 * size_t(window.size()));
    window.fft().forward2d(data.data(), scratch.data());
}

Complex at(const std::vector<Cf>& data, size_t k) { return {data[k].re, data[k].im}; }

/// Hann-weighted mean of channel c of the accepted pixels.
double weightedMean(const PixelPlanes& image, const SpectrumWindow& window, int x0, int y0,
                    const std::vector<uint8_t>& mask, int c)
{
    const int n = window.size();
    double sum = 0.0, weights = 0.0;
    for (int j = 0; j < n; ++j)
        for (int i = 0; i < n; ++i)
            if (mask[size_t(j) * n + i]) {
                sum += window.weight(i, j) * image.at(x0 + i, y0 + j, c);
                weights += window.weight(i, j);
            }
    return weights > 0.0 ? sum / weights : 0.0;
}

/// Parseval's factor: the DFT of n×n values has n² times their energy; the window takes Σ w² of it.
double normalisation(const SpectrumWindow& window, const std::vector<uint8_t>& mask, int channels)
{
    const int n = window.size();
    double w2 = 0.0;
    for (int j = 0; j < n; ++j)
        for (int i = 0; i < n; ++i)
            if (mask[size_t(j) * n + i])
                w2 += window.weight(i, j) * window.weight(i, j);
    return w2 > 0.0 ? 1.0 / (double(n) * n * w2 * channels) : 0.0;
}

/// One real channel of a window: its image, channel, and whether it is there at all.
struct WindowChannel {
    const PixelPlanes* image;
    int channel;
};

/// data ← the window of two real channels as one complex signal, real + i·imaginary, each less its mean and
/// Hann-weighted; masked-out pixels are 0 (they stand at the mean). A null image is a channel of zeros.
void fillWindow(std::vector<Cf>& data, const SpectrumWindow& window, int x0, int y0,
                const std::vector<uint8_t>& mask, WindowChannel real, WindowChannel imaginary)
{
    const int n = window.size();
    const double meanRe = weightedMean(*real.image, window, x0, y0, mask, real.channel);
    const double meanIm =
        imaginary.image ? weightedMean(*imaginary.image, window, x0, y0, mask, imaginary.channel) : 0.0;
    for (int j = 0; j < n; ++j)
        for (int i = 0; i < n; ++i) {
            const size_t k = size_t(j) * n + i;
            if (!mask[k]) {
                data[k] = Cf{};
                continue;
            }
            const double re = real.image->at(x0 + i, y0 + j, real.channel) - meanRe;
            const double im = imaginary.image ? imaginary.image->at(x0 + i, y0 + j, imaginary.channel) - meanIm : 0.0;
            data[k] = {float(window.weight(i, j) * re), float(window.weight(i, j) * im)};
        }
}

}  // namespace

RadialSpectrum maskedPowerSpectrum(const PixelPlanes& image, const SpectrumWindow& window, int x0, int y0,
                                   const std::vector<uint8_t>& mask)
{
    const int n = window.size();
    RadialSpectrum spectrum{n, std::vector<double>(size_t(window.rings()), 0.0)};
    std::vector<Cf> data(size_t(n) * n);
    // Two real channels share one complex transform: |A(k)|² + |B(k)|² = (|F(k)|² + |F(−k)|²)/2, and k and
    // −k lie in one ring, so the ring sums of |F|² are those of the two channels' power.
    for (int c = 0; c < image.channels; c += 2) {
        const WindowChannel second{c + 1 < image.channels ? &image : nullptr, c + 1};
        fillWindow(data, window, x0, y0, mask, {&image, c}, second);
        transform(data, window);
        for (int ky = 0; ky < n; ++ky)
            for (int kx = 0; kx < n; ++kx)
                spectrum.power[size_t(window.ring(kx, ky))] += std::norm(at(data, size_t(ky) * n + kx));
    }
    const double scale = normalisation(window, mask, image.channels);
    for (double& p : spectrum.power)
        p *= scale;
    return spectrum;
}

RadialSpectrum crossPowerSpectrum(const PixelPlanes& a, const PixelPlanes& b, const SpectrumWindow& window, int x0,
                                  int y0)
{
    const int n = window.size();
    RadialSpectrum spectrum{n, std::vector<double>(size_t(window.rings()), 0.0)};
    std::vector<Cf> data(size_t(n) * n);
    const std::vector<uint8_t> all(size_t(n) * n, 1);
    for (int c = 0; c < a.channels; ++c) {
        fillWindow(data, window, x0, y0, all, {&a, c}, {&b, c});
        transform(data, window);
        // With F the transform of a + ib: Re(A(k)·B̄(k)) = Im(F(k)·F(−k)) / 2.
        for (int ky = 0; ky < n; ++ky)
            for (int kx = 0; kx < n; ++kx) {
                const Complex f = at(data, size_t(ky) * n + kx), g = at(data, size_t((n - ky) % n) * n + (n - kx) % n);
                spectrum.power[size_t(window.ring(kx, ky))] += 0.5 * (f * g).imag();
            }
    }
    const double scale = normalisation(window, all, a.channels);
    for (double& p : spectrum.power)
        p *= scale;
    return spectrum;
}

RadialSpectrum withoutPixelFilter(const RadialSpectrum& spectrum)
{
    RadialSpectrum radiance = spectrum;
    for (size_t r = 1; r < radiance.power.size(); ++r) {
        const double f = M_PI * std::min(0.5, double(r) / spectrum.window_px), sinc = std::sin(f) / f;
        radiance.power[r] /= sinc * sinc;
    }
    return radiance;
}

RadialSpectrum withPowerPastNyquist(const RadialSpectrum& spectrum, double maxFrequency)
{
    const int n = spectrum.window_px, nyquist = n / 2, last = int(std::ceil(maxFrequency * n));
    RadialSpectrum extended = spectrum;
    if (last <= nyquist)
        return extended;
    extended.power.resize(std::max(extended.power.size(), size_t(last) + 1), 0.0);
    double topOctave = 0.0, harmonic = 0.0;
    for (int r = n / 4; r < std::min(nyquist, int(spectrum.power.size())); ++r)
        topOctave += std::max(spectrum.power[size_t(r)], 0.0);
    for (int r = nyquist; r <= last; ++r)
        harmonic += 1.0 / r;
    for (int r = nyquist; r <= last; ++r)
        extended.power[size_t(r)] += topOctave / (r * harmonic);
    return extended;
}

RadialSpectrum withSlowerFallOff(const RadialSpectrum& blocker)
{
    RadialSpectrum tilted = blocker;
    for (size_t r = 0; r < tilted.power.size(); ++r)
        tilted.power[r] = std::max(tilted.power[r], 0.0) * double(r);
    return tilted;
}

double powerPercentile(const RadialSpectrum& spectrum, double fraction)
{
    const double target = fraction * spectrum.acPower();
    if (!(target > 0.0))
        return 0.0;
    double below = 0.0;
    for (size_t r = 1; r < spectrum.power.size(); ++r) {
        const double p = std::max(spectrum.power[r], 0.0);
        if (below + p >= target)
            return (double(r) - 0.5 + (target - below) / p) / spectrum.window_px;
        below += p;
    }
    return (double(spectrum.power.size()) - 0.5) / spectrum.window_px;
}

}  // namespace focus::detail
