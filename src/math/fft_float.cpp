#include "math/fft_float.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#ifdef FOCUS_WITH_FFTW
#include "math/fftw/fftw_plan.h"
#endif

namespace focus::detail {

namespace {

/// Transforms handled together: the stages' inner loops run across them, which the compiler vectorises. Four
/// keep a block's two buffers within the plan's 8n of scratch.
constexpr int kBatch = 4;

int withoutFactors(int n)
{
    for (int p : {2, 3, 5})
        while (n % p == 0)
            n /= p;
    return n;
}

Cf unitRoot(double turns) { return {float(std::cos(2.0 * M_PI * turns)), float(std::sin(2.0 * M_PI * turns))}; }

Cf minusI(Cf v) { return {v.im, -v.re}; }
Cf scaled(float s, Cf v) { return {s * v.re, s * v.im}; }

/// v[0 … R) ← their length-R DFT (forward sign), lane by lane: v[r] holds B lanes.
template <int B>
void butterfly(Cf (*v)[B], int R)
{
    constexpr float kSin60 = 0.8660254037844386f;
    const float c1 = 0.30901699437494745f, c2 = -0.8090169943749475f;  // cos 72°, cos 144°
    const float s1 = 0.9510565162951535f, s2 = 0.5877852522924731f;    // sin 72°, sin 144°
    for (int b = 0; b < B; ++b) {
        if (R == 2) {
            const Cf a = v[0][b], c = v[1][b];
            v[0][b] = a + c, v[1][b] = a - c;
        } else if (R == 4) {
            const Cf t0 = v[0][b] + v[2][b], t1 = v[0][b] - v[2][b], t2 = v[1][b] + v[3][b];
            const Cf t3 = minusI(v[1][b] - v[3][b]);
            v[0][b] = t0 + t2, v[1][b] = t1 + t3, v[2][b] = t0 - t2, v[3][b] = t1 - t3;
        } else if (R == 3) {
            const Cf sum = v[1][b] + v[2][b], mid = v[0][b] - scaled(0.5f, sum);
            const Cf turn = minusI(scaled(kSin60, v[1][b] - v[2][b]));
            v[0][b] = v[0][b] + sum, v[1][b] = mid + turn, v[2][b] = mid - turn;
        } else {  // 5
            const Cf a1 = v[1][b] + v[4][b], b1 = v[1][b] - v[4][b], a2 = v[2][b] + v[3][b], b2 = v[2][b] - v[3][b];
            const Cf m1 = v[0][b] + scaled(c1, a1) + scaled(c2, a2), m2 = v[0][b] + scaled(c2, a1) + scaled(c1, a2);
            const Cf n1 = minusI(scaled(s1, b1) + scaled(s2, b2)), n2 = minusI(scaled(s2, b1) - scaled(s1, b2));
            v[0][b] = v[0][b] + a1 + a2;
            v[1][b] = m1 + n1, v[4][b] = m1 - n1, v[2][b] = m2 + n2, v[3][b] = m2 - n2;
        }
    }
}

/// The built-in transform: Stockham autosort (no bit reversal), radices 4, 2, 3, 5, the twiddles computed once
/// per plan. A 2-D transform takes its rows and columns four at a time, each of the four a lane of the stages'
/// innermost loops.
class StockhamFft final : public FftPlan {
public:
    explicit StockhamFft(int n);
    void forward(Cf* data, Cf* scratch) const override { batch<1>(data, scratch); }

private:
    /// B transforms at once, element i of transform b at data[i·B + b]; scratch holds B·n values.
    template <int B>
    void batch(Cf* data, Cf* scratch) const;
    void rows(Cf* data, Cf* scratch, int y0, int y1, const uint8_t* rowNonzero) const override;
    void columns(Cf* data, Cf* scratch) const override;

    std::vector<int> radices_;
    std::vector<Cf> twiddles_;  ///< per stage, e^(−2πi r k / (Ns R)) at [k R + r]
};

}  // namespace

int fftSize(int atLeast)
{
    int n = std::max(1, atLeast);
    while (withoutFactors(n) != 1)
        ++n;
    return n;
}

bool isPowerOfTwo(int n) { return n > 0 && (n & (n - 1)) == 0; }

bool haveFftw()
{
#ifdef FOCUS_WITH_FFTW
    return true;
#else
    return false;
#endif
}

FftEngine defaultFftEngine() { return haveFftw() ? FftEngine::Fftw : FftEngine::Builtin; }

const char* fftEngineName(FftEngine engine)
{
#ifdef FOCUS_WITH_FFTW
    if (engine == FftEngine::Fftw)
        return fftwVersion();
#endif
    return engine == FftEngine::Fftw ? "FFTW (not in this build)" : "built-in";
}

std::unique_ptr<FftPlan> FftPlan::make(int n, FftEngine engine)
{
    if (withoutFactors(n) != 1)
        throw std::invalid_argument("FftPlan: size " + std::to_string(n) + " is not a product of 2s, 3s and 5s");
#ifdef FOCUS_WITH_FFTW
    if (engine == FftEngine::Fftw)
        return makeFftwPlan(n);
#endif
    if (engine == FftEngine::Fftw)
        throw std::invalid_argument("FftPlan: this build has no FFTW");
    return std::make_unique<StockhamFft>(n);
}

StockhamFft::StockhamFft(int n) : FftPlan(n)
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

template <int B>
void StockhamFft::batch(Cf* data, Cf* scratch) const
{
    // Stockham: stage with radix R after sub-transforms of size Ns reads x[j + r·n/R] and writes the R outputs
    // of butterfly j (k = j mod Ns) to y[(j/Ns)·Ns·R + k + r·Ns]; element i of lane b lies at [i·B + b].
    Cf* x = data;
    Cf* y = scratch;
    const Cf* tw = twiddles_.data();
    int Ns = 1;
    for (int R : radices_) {
        const int stride = n_ / R;
        Cf v[5][B];
        for (int g = 0; g < stride / Ns; ++g)
            for (int k = 0; k < Ns; ++k) {
                const int j = g * Ns + k;
                for (int r = 0; r < R; ++r) {
                    const Cf* in = x + size_t(j + r * stride) * B;
                    if (k == 0)  // the twiddles of k = 0 are 1
                        std::copy_n(in, B, v[r]);
                    else
                        for (int b = 0; b < B; ++b)
                            v[r][b] = in[b] * tw[k * R + r];
                }
                butterfly<B>(v, R);
                Cf* out = y + size_t(g * Ns * R + k) * B;
                for (int r = 0; r < R; ++r)
                    std::copy_n(v[r], B, out + size_t(r * Ns) * B);
            }
        tw += size_t(Ns) * R;
        Ns *= R;
        std::swap(x, y);
    }
    if (x != data)
        std::copy(x, x + size_t(n_) * B, data);
}

void FftPlan::forward2d(Cf* data, Cf* scratch, const uint8_t* rowNonzero) const
{
    rows(data, scratch, 0, n_, rowNonzero);
    columns(data, scratch);
}

void FftPlan::forward2dRows(Cf* data, Cf* scratch, int y0, int y1) const
{
    columns(data, scratch);
    rows(data, scratch, std::max(0, y0), std::min(n_, y1), nullptr);
}

void StockhamFft::rows(Cf* data, Cf* scratch, int y0, int y1, const uint8_t* rowNonzero) const
{
    const size_t n = size_t(n_);
    // kBatch rows at a time, each gathered as a lane of the block (a transpose), transformed and put back.
    int picked[kBatch];
    Cf* block = scratch + kBatch * n;
    for (int row = y0; row < y1;) {
        int lanes = 0;
        for (; row < y1 && lanes < kBatch; ++row)
            if (!rowNonzero || rowNonzero[row])
                picked[lanes++] = row;
        if (lanes < kBatch) {  // the last few alone
            for (int l = 0; l < lanes; ++l)
                batch<1>(data + size_t(picked[l]) * n, scratch);
            break;
        }
        for (size_t i = 0; i < n; ++i)
            for (int b = 0; b < kBatch; ++b)
                block[i * kBatch + size_t(b)] = data[size_t(picked[b]) * n + i];
        batch<kBatch>(block, scratch);
        for (size_t i = 0; i < n; ++i)
            for (int b = 0; b < kBatch; ++b)
                data[size_t(picked[b]) * n + i] = block[i * kBatch + size_t(b)];
    }
}

void StockhamFft::columns(Cf* data, Cf* scratch) const
{
    const size_t n = size_t(n_);
    // kBatch neighbouring columns at a time: a row's kBatch values are one lane each, copied contiguously.
    Cf* block = scratch + kBatch * n;
    size_t c0 = 0;
    for (; c0 + kBatch <= n; c0 += kBatch) {
        for (size_t i = 0; i < n; ++i)
            std::copy_n(data + i * n + c0, kBatch, block + i * kBatch);
        batch<kBatch>(block, scratch);
        for (size_t i = 0; i < n; ++i)
            std::copy_n(block + i * kBatch, kBatch, data + i * n + c0);
    }
    for (; c0 < n; ++c0) {  // the last few alone
        for (size_t i = 0; i < n; ++i)
            block[i] = data[i * n + c0];
        batch<1>(block, scratch);
        for (size_t i = 0; i < n; ++i)
            data[i * n + c0] = block[i];
    }
}

}  // namespace focus::detail
