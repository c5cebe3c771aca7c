#include "math/fftw/fftw_plan.h"

#include <fftw3.h>

#include <map>
#include <mutex>
#include <string>

namespace focus::detail {

namespace {

static_assert(sizeof(Cf) == sizeof(fftwf_complex), "Cf must be laid out as FFTW's complex float");

fftwf_complex* asFftw(Cf* data) { return reinterpret_cast<fftwf_complex*>(data); }

/// FFTW's planner is not thread-safe (its execute functions are), so every plan is made under this lock.
std::mutex& plannerLock()
{
    static std::mutex lock;
    return lock;
}

/// howmany contiguous in-place transforms of size n, n apart, planned twice: for arrays with FFTW's SIMD alignment
/// and for any other (a row of an n×n array starts aligned only when n is even). FFTW_ESTIMATE: on contiguous
/// transforms its plans run as fast as FFTW_MEASURE's (bench/fft_bench), which take 0.1–0.4 s per size to time;
/// strided ones are where estimates go wrong, so columns are transposed into rows first.
class Shape {
public:
    Shape(int n, int howmany)
    {
        // A buffer of the plans' own: FFTW may write to the arrays it plans on.
        fftwf_complex* buffer = fftwf_alloc_complex(size_t(n) * size_t(howmany));
        for (unsigned flags : {0u, unsigned(FFTW_UNALIGNED)})
            plans_[flags ? 1 : 0] = fftwf_plan_many_dft(1, &n, howmany, buffer, nullptr, 1, n, buffer, nullptr, 1, n,
                                                        FFTW_FORWARD, FFTW_ESTIMATE | flags);
        fftwf_free(buffer);
    }
    ~Shape()
    {
        for (fftwf_plan plan : plans_)
            fftwf_destroy_plan(plan);
    }
    Shape(const Shape&) = delete;
    Shape& operator=(const Shape&) = delete;

    void run(Cf* data) const
    {
        fftwf_complex* at = asFftw(data);
        fftwf_execute_dft(plans_[fftwf_alignment_of(reinterpret_cast<float*>(data)) == 0 ? 0 : 1], at, at);
    }

private:
    fftwf_plan plans_[2] = {nullptr, nullptr};
};

/// Columns travel in blocks of this many, transposed into contiguous rows of a per-thread buffer.
constexpr int kColumnBlock = 16;

/// One row, and a block of kColumnBlock columns laid out as rows.
struct Shapes {
    Shape row, block;
    explicit Shapes(int n) : row(n, 1), block(n, kColumnBlock) {}
};

const Shapes& shapesOf(int n)
{
    std::lock_guard<std::mutex> hold(plannerLock());
    static std::map<int, std::unique_ptr<Shapes>> made;  // kept for the process: plans are small, sizes few
    std::unique_ptr<Shapes>& shapes = made[n];
    if (!shapes)
        shapes = std::make_unique<Shapes>(n);
    return *shapes;
}

/// A thread's column block, aligned for FFTW's SIMD.
Cf* columnBlock(size_t values)
{
    struct Block {
        fftwf_complex* data = nullptr;
        size_t size = 0;
        ~Block() { fftwf_free(data); }
    };
    thread_local Block block;
    if (block.size < values) {
        fftwf_free(block.data);
        block.data = fftwf_alloc_complex(values);
        block.size = values;
    }
    return reinterpret_cast<Cf*>(block.data);
}

class FftwPlan final : public FftPlan {
public:
    explicit FftwPlan(int n) : FftPlan(n), shapes_(shapesOf(n)) {}

    void forward(Cf* data, Cf*) const override { shapes_.row.run(data); }

private:
    void rows(Cf* data, Cf*, int y0, int y1, const uint8_t* rowNonzero) const override
    {
        for (int row = y0; row < y1; ++row)
            if (!rowNonzero || rowNonzero[row])
                shapes_.row.run(data + size_t(row) * size_t(n_));
    }

    void columns(Cf* data, Cf*) const override
    {
        const size_t n = size_t(n_);
        Cf* block = columnBlock(kColumnBlock * n);
        size_t c0 = 0;
        for (; c0 + kColumnBlock <= n; c0 += kColumnBlock) {
            for (size_t i = 0; i < n; ++i)
                for (size_t b = 0; b < kColumnBlock; ++b)
                    block[b * n + i] = data[i * n + c0 + b];
            shapes_.block.run(block);
            for (size_t i = 0; i < n; ++i)
                for (size_t b = 0; b < kColumnBlock; ++b)
                    data[i * n + c0 + b] = block[b * n + i];
        }
        for (; c0 < n; ++c0) {  // the last few alone
            for (size_t i = 0; i < n; ++i)
                block[i] = data[i * n + c0];
            shapes_.row.run(block);
            for (size_t i = 0; i < n; ++i)
                data[i * n + c0] = block[i];
        }
    }

    const Shapes& shapes_;
};

}  // namespace

std::unique_ptr<FftPlan> makeFftwPlan(int n) { return std::make_unique<FftwPlan>(n); }

const char* fftwVersion()
{
    static const std::string name = [] {
        std::string v = fftwf_version;  // "fftw-3.3.10-sse2-avx"
        if (v.rfind("fftw-", 0) == 0)
            v = v.substr(5);
        return "FFTW " + v.substr(0, v.find('-'));
    }();
    return name.c_str();
}

}  // namespace focus::detail
