// FftPlan over FFTW (libfftw3f, GPL-2+): compiled only when the build found it (CMake option FOCUS_WITH_FFTW).
// A binary holding it is distributed under the GPL; the source stays Apache-2.0, and the built-in transform is
// the permissive fallback (README, "Licence").
#pragma once
#include <memory>

#include "math/fft_float.h"

namespace focus::detail {

/// A plan of size n over FFTW; plans of one size are made once per process and shared.
std::unique_ptr<FftPlan> makeFftwPlan(int n);

/// FFTW's own version string, "fftw-3.3.10-…", shortened to "FFTW 3.3.10".
const char* fftwVersion();

}  // namespace focus::detail
