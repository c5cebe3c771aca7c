// A mixed-radix complex FFT in float for the fast layered defocus's per-slab convolutions (Potmesil &
// Chakravarty §5: a slab of one circle of confusion is a convolution, cheapest in the frequency domain). Sizes
// 2^a·3^b·5^c, so that a tile padded by a PSF's radius needs little more padding; freq_fft.h's radix-2 double
// transform serves the small windows of the frequency estimator.
#pragma once
#include <cstdint>
#include <vector>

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

/// Forward transforms of one size: data[k] ← Σ_j data[j]·e^(−2πi jk/n), unnormalised. Stockham autosort
/// (no bit reversal), radices 4, 2, 3, 5; the twiddles are computed once per plan. A 2-D transform takes its
/// rows and columns four at a time, each of the four a lane of the stages' innermost loops.
class FftPlan {
public:
    /// n must be a product of 2s, 3s and 5s.
    explicit FftPlan(int n);

    int size() const { return n_; }
    /// In place over data[0 … n); scratch holds n values.
    void forward(Cf* data, Cf* scratch) const;
    /// In place over an n×n row-major array (rows, then columns); scratch holds 8n values. With rowNonzero,
    /// rows r with rowNonzero[r] == 0 are known to be zeros: their transforms are zeros too and are skipped.
    void forward2d(Cf* data, Cf* scratch, const uint8_t* rowNonzero = nullptr) const;
    /// forward2d when only rows [y0, y1) of the result are read: the columns first, then just those rows.
    void forward2dRows(Cf* data, Cf* scratch, int y0, int y1) const;

private:
    /// B transforms at once, element i of transform b at data[i·B + b]; scratch holds B·n values.
    template <int B>
    void batch(Cf* data, Cf* scratch) const;
    /// Rows [y0, y1) of an n×n array (those with rowNonzero, when given), each transformed in place.
    void rows(Cf* data, Cf* scratch, int y0, int y1, const uint8_t* rowNonzero) const;
    /// Every column of an n×n array, in place.
    void columns(Cf* data, Cf* scratch) const;

    int n_;
    std::vector<int> radices_;
    std::vector<Cf> twiddles_;  ///< per stage, e^(−2πi r k / (Ns R)) at [k R + r]
};

}  // namespace focus::detail
