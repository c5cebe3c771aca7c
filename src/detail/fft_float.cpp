#include "detail/fft_float.h"

#include <algorithm>
#include <cmath>
#include <utility>

namespace focus::detail {

namespace {

int withoutFactors(int n)
{
    for (int p : {2, 3, 5})
        while (n % p == 0)
            n /= p;
    return n;
}

Cf unitRoot(double turns) { return {float(std::cos(2.0 * M_PI * turns)), float(std::sin(2.0 * M_PI * turns))}; }

/// v ← the length-R DFT of v (forward sign).
void smallDft(Cf* v, int R)
{
    if (R == 2) {
        const Cf a = v[0], b = v[1];
        v[0] = a + b, v[1] = a - b;
    } else if (R == 4) {
        const Cf t0 = v[0] + v[2], t1 = v[0] - v[2], t2 = v[1] + v[3], d = v[1] - v[3];
        const Cf t3{d.im, -d.re};  // −i·d
        v[0] = t0 + t2, v[1] = t1 + t3, v[2] = t0 - t2, v[3] = t1 - t3;
    } else {  // 3 or 5: directly
        static const Cf roots3[3] = {unitRoot(0.0), unitRoot(-1.0 / 3), unitRoot(-2.0 / 3)};
        static const Cf roots5[5] = {unitRoot(0.0), unitRoot(-0.2), unitRoot(-0.4), unitRoot(-0.6), unitRoot(-0.8)};
        const Cf* root = R == 3 ? roots3 : roots5;
        Cf in[5];
        std::copy(v, v + R, in);
        for (int m = 0; m < R; ++m) {
            Cf sum;
            for (int r = 0; r < R; ++r)
                sum = sum + in[r] * root[(r * m) % R];
            v[m] = sum;
        }
    }
}

}  // namespace

int fftSize(int atLeast)
{
    int n = std::max(1, atLeast);
    while (withoutFactors(n) != 1)
        ++n;
    return n;
}

FftPlan::FftPlan(int n) : n_(n)
{
    for (int rest = n; rest > 1;)
        for (int R : {4, 2, 3, 5})
            if (rest % R == 0) {
                radices_.push_back(R);
                rest /= R;
                break;
            }
    int Ns = 1;
    for (int R : radices_) {
        for (int k = 0; k < Ns; ++k)
            for (int r = 0; r < R; ++r)
                twiddles_.push_back(unitRoot(-double(r) * k / (double(Ns) * R)));
        Ns *= R;
    }
}

void FftPlan::forward(Cf* data, Cf* scratch) const
{
    // Stockham: stage with radix R after sub-transforms of size Ns reads x[j + r·n/R] and writes the R outputs
    // of butterfly j (k = j mod Ns) to y[(j/Ns)·Ns·R + k + r·Ns].
    Cf* x = data;
    Cf* y = scratch;
    const Cf* tw = twiddles_.data();
    int Ns = 1;
    for (int R : radices_) {
        const int stride = n_ / R;
        Cf v[5];
        for (int b = 0; b < stride / Ns; ++b)
            for (int k = 0; k < Ns; ++k) {
                const int j = b * Ns + k;
                for (int r = 0; r < R; ++r)
                    v[r] = x[j + r * stride] * tw[k * R + r];
                smallDft(v, R);
                Cf* out = y + b * Ns * R + k;
                for (int r = 0; r < R; ++r)
                    out[r * Ns] = v[r];
            }
        tw += size_t(Ns) * R;
        Ns *= R;
        std::swap(x, y);
    }
    if (x != data)
        std::copy(x, x + n_, data);
}

void FftPlan::forward2d(Cf* data, Cf* scratch, const uint8_t* rowNonzero) const
{
    for (int row = 0; row < n_; ++row)
        if (!rowNonzero || rowNonzero[row])
            forward(data + size_t(row) * n_, scratch);
    columns(data, scratch);
}

void FftPlan::forward2dRows(Cf* data, Cf* scratch, int y0, int y1) const
{
    columns(data, scratch);
    for (int row = std::max(0, y0); row < std::min(n_, y1); ++row)
        forward(data + size_t(row) * n_, scratch);
}

void FftPlan::columns(Cf* data, Cf* scratch) const
{
    const int n = n_;
    // Columns seven at a time through contiguous copies: one pass over the rows' cache lines per seven.
    constexpr int kBlock = 7;  // seven columns + one transform's scratch fill the 8n values
    Cf* column = scratch + n;
    for (int c0 = 0; c0 < n; c0 += kBlock) {
        const int cn = std::min(kBlock, n - c0);
        for (int row = 0; row < n; ++row)
            for (int c = 0; c < cn; ++c)
                column[size_t(c) * n + row] = data[size_t(row) * n + c0 + c];
        for (int c = 0; c < cn; ++c)
            forward(column + size_t(c) * n, scratch);
        for (int row = 0; row < n; ++row)
            for (int c = 0; c < cn; ++c)
                data[size_t(row) * n + c0 + c] = column[size_t(c) * n + row];
    }
}

}  // namespace focus::detail
