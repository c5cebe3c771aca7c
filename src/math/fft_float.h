// The complex float FFT: the fast layered defocus's per-slab convolutions (Potmesil & Chakravarty §5: a slab of
// one circle of confusion is a convolution, cheapest in the frequency domain) and the frequency estimator's
// windowed spectra (Soler et al. §3.1). Sizes 2^a·3^b·5^c, so that a tile padded by a PSF's radius needs little
// more padding.
#pragma once
#include <cstdint>
#include <memory>

namespace focus::detail {

/// A complex float with plain arithmetic (std::complex's product checks for NaN at every call).
struct Cf {
    float re = 0.0f, im = 0.0f;
};

inline Cf operator+(Cf a, Cf b) { return {a.re + b.re, a.im + b.im}; }
inline Cf operator-(Cf a, Cf b) { return {a.re - b.re, a.im - b.im}; }
inline Cf operator*(Cf a, Cf b) { return {a.re * b.re - a.im * b.im, a.re * b.im + a.im * b.re}; }

/// The smallest n ≥ atLeast whose only prime factors are 2, 3 and 5.
int fftSize(int atLeast);

/// True for 1, 2, 4, 8, …
bool isPowerOfTwo(int n);

/// The transform behind an FftPlan. FFTW (GPL-2+) where the build found it (CMake option FOCUS_WITH_FFTW); the
/// built-in Stockham transform, under the project's own licence, otherwise and always on request.
enum class FftEngine { Builtin, Fftw };

/// True when this build holds FFTW.
bool haveFftw();
/// FFTW when haveFftw(), else Builtin.
FftEngine defaultFftEngine();
/// "FFTW 3.3.10" or "built-in", for --version and the benchmarks.
const char* fftEngineName(FftEngine engine);

/// Forward transforms of one size: data[k] ← Σ_j data[j]·e^(−2πi jk/n), unnormalised. A plan is immutable once
/// made, so threads share it.
class FftPlan {
public:
    /// n must be a product of 2s, 3s and 5s; Fftw needs haveFftw().
    static std::unique_ptr<FftPlan> make(int n, FftEngine engine = defaultFftEngine());
    virtual ~FftPlan() = default;
    FftPlan(const FftPlan&) = delete;
    FftPlan& operator=(const FftPlan&) = delete;

    int size() const { return n_; }
    /// In place over data[0 … n); scratch holds n values.
    virtual void forward(Cf* data, Cf* scratch) const = 0;
    /// In place over an n×n row-major array (rows, then columns); scratch holds 8n values. With rowNonzero,
    /// rows r with rowNonzero[r] == 0 are known to be zeros: their transforms are zeros too and are skipped.
    void forward2d(Cf* data, Cf* scratch, const uint8_t* rowNonzero = nullptr) const;
    /// forward2d when only rows [y0, y1) of the result are read: the columns first, then just those rows.
    void forward2dRows(Cf* data, Cf* scratch, int y0, int y1) const;

protected:
    explicit FftPlan(int n) : n_(n) {}
    /// Rows [y0, y1) of an n×n array (those with rowNonzero, when given), each transformed in place.
    virtual void rows(Cf* data, Cf* scratch, int y0, int y1, const uint8_t* rowNonzero) const = 0;
    /// Every column of an n×n array, in place.
    virtual void columns(Cf* data, Cf* scratch) const = 0;

    int n_;
};

}  // namespace focus::detail
