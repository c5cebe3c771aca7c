#include "math/fft_radix2.h"

#include <cmath>
#include <utility>

namespace focus::detail {

bool isPowerOfTwo(int n) { return n > 0 && (n & (n - 1)) == 0; }

void fft1d(std::complex<double>* data, int n, int stride)
{
    for (int i = 1, j = 0; i < n; ++i) {
        int bit = n >> 1;
        for (; j & bit; bit >>= 1)
            j ^= bit;
        j ^= bit;
        if (i < j)
            std::swap(data[i * stride], data[j * stride]);
    }
    for (int len = 2; len <= n; len <<= 1) {
        const std::complex<double> step = std::polar(1.0, -2.0 * M_PI / len);
        for (int start = 0; start < n; start += len) {
            std::complex<double> w(1.0, 0.0);
            for (int k = 0; k < len / 2; ++k) {
                std::complex<double>& a = data[(start + k) * stride];
                std::complex<double>& b = data[(start + k + len / 2) * stride];
                const std::complex<double> t = w * b;
                b = a - t;
                a += t;
                w *= step;
            }
        }
    }
}

void fft2d(std::vector<std::complex<double>>& data, int n)
{
    for (int row = 0; row < n; ++row)
        fft1d(data.data() + size_t(row) * n, n, 1);
    for (int column = 0; column < n; ++column)
        fft1d(data.data() + column, n, n);
}

}  // namespace focus::detail
