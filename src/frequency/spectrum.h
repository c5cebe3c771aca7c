// Local windowed spectra of an image reduced to rings of radial frequency (the isotropy of §3.2): where the
// estimator reads the spatial content of the visible surface, and what the validation measures (§4.1).
#pragma once
#include <cstdint>
#include <memory>
#include <vector>

#include <OpenImageIO/imagebuf.h>

#include "math/fft_float.h"

namespace focus::detail {

/// Float pixels of a few channels, row-major over the image's data window (x, y counted from its corner).
struct PixelPlanes {
    int width = 0, height = 0, channels = 0;
    std::vector<float> values;  ///< (y·width + x)·channels + c

    float at(int x, int y, int c) const { return values[(size_t(y) * width + x) * channels + c]; }
};

/// The planes of `channels` of a flat image.
PixelPlanes pixelPlanes(const OIIO::ImageBuf& image, const std::vector<int>& channels);

/// An n×n analysis window: the periodic Hann weight, peaking at offset (n/2, n/2), and the ring of every bin
/// of the n×n DFT (ring r holds the bins with |k| in [r − ½, r + ½) cycles per window).
class SpectrumWindow {
public:
    explicit SpectrumWindow(int n);  ///< n a power of two
    static int ringsFor(int n);      ///< rings of an n×n DFT: 0 to its corner, ⌈n/√2⌉
    int size() const { return n_; }
    int rings() const { return rings_; }
    double weight(int i, int j) const { return hann_[size_t(i)] * hann_[size_t(j)]; }
    int ring(int kx, int ky) const { return ring_[size_t(ky) * n_ + kx]; }
    /// The window's 2-D transform: the fft method's FftPlan (math/fft_float.h), made once per window.
    const FftPlan& fft() const { return *fft_; }

private:
    int n_, rings_;
    std::vector<double> hann_;
    std::vector<int> ring_;
    std::shared_ptr<const FftPlan> fft_;
};

/// Power per ring, normalised (Parseval) so that the rings sum to the Hann²-weighted variance of the window's
/// pixels, averaged over channels: ring r is r/n cycles per pixel.
struct RadialSpectrum {
    int window_px = 0;
    std::vector<double> power;

    double acPower() const;  ///< rings r ≥ 1, negative ones (cross spectra) counted as 0
};

/// The spectrum of the pixels of the window whose corner is (x0, y0) and whose window-local mask (n×n,
/// row-major) is set; each channel's Hann-weighted mean over them is removed and the other pixels stand at that
/// mean, so they add no power of their own. Pixels outside the image must be masked out.
RadialSpectrum maskedPowerSpectrum(const PixelPlanes& image, const SpectrumWindow& window, int x0, int y0,
                                   const std::vector<uint8_t>& mask);

/// The cross-power spectrum Re(A·B̄) of two independent renders `a` and `b` of one image over the window at
/// (x0, y0), which must lie inside both, normalised as above: its expectation is the power of what the
/// renders share, since their Monte Carlo noise is uncorrelated and averages out.
RadialSpectrum crossPowerSpectrum(const PixelPlanes& a, const PixelPlanes& b, const SpectrumWindow& window, int x0,
                                  int y0);

/// The spectrum of the radiance itself rather than of its pixels: ring r's power over the box filter's sinc²(r/n)
/// (at most ½ cycle per pixel, where it is (2/π)²). A rendered pixel is the mean of the radiance over its area,
/// which at the top octave keeps as little as 40 % of the power, while the lens rays of a pixel (§3.4.2) each
/// see the radiance at a point: without this, fine texture varies over the lens more than the pixels show.
RadialSpectrum withoutPixelFilter(const RadialSpectrum& spectrum);

/// `spectrum` with what its pixels could not hold: the power of its top octave (¼–½ cycle per pixel) again,
/// spread ∝ 1/ω from the Nyquist frequency to `maxFrequency` (cycles per pixel), in rings added as needed. An
/// antialiased image has lost what lay past its pixels' Nyquist frequency; texture whose power reaches the
/// pixel scale most likely goes on past it, and with the fall-off of a discontinuity (the 1/ω the occluders
/// take, §3.3.2) each octave holds as much as the last. Texture smooth at the pixel scale gets nothing.
RadialSpectrum withPowerPastNyquist(const RadialSpectrum& spectrum, double maxFrequency);

/// The spectrum of an occluder's visibility (§3.3.2): `blocker`'s with ring r's power times r, one order of
/// ω slower. The paper takes ∝ 1/ω for a step whose true fall-off is 1/ω², one order slower to stay
/// conservative; the same tilt applied to the blocker's own spectrum keeps its shape (a point's is flat in 2-D)
/// and, being an increasing likelihood ratio, stays the heavier-tailed after any aperture cut-off (§3.3.3).
RadialSpectrum withSlowerFallOff(const RadialSpectrum& blocker);

/// The frequency, cycles per pixel, below which `fraction` of the AC power lies (rings r ≥ 1, linear within a
/// ring); 0 when there is none.
double powerPercentile(const RadialSpectrum& spectrum, double fraction);

}  // namespace focus::detail
