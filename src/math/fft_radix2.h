// A small radix-2 FFT for the windowed spectra of the frequency estimator and its validation (windows of at
// most 64×64 pixels, where a library's planning would cost more than the transform).
#pragma once
#include <complex>
#include <vector>

namespace focus::detail {

/// True for 1, 2, 4, 8, …
bool isPowerOfTwo(int n);

/// In place: data[k] ← Σ_j data[j]·e^(−2πi jk/n) over the n values data[0], data[stride], …, unnormalised
/// (Cooley–Tukey, decimation in time after a bit-reversal permutation). n must be a power of two.
void fft1d(std::complex<double>* data, int n, int stride = 1);

/// In place: the 2-D forward DFT of an n×n row-major array (rows, then columns), unnormalised.
void fft2d(std::vector<std::complex<double>>& data, int n);

}  // namespace focus::detail
