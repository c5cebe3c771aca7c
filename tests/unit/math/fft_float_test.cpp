// FftPlan against the DFT's definition, for each engine this build holds (the built-in one always, FFTW where
// found), and the two engines against each other.
#include "math/fft_float.h"

#include <gtest/gtest.h>

#include <cmath>
#include <complex>
#include <vector>

namespace {

using focus::detail::Cf;
using focus::detail::FftEngine;
using focus::detail::FftPlan;

std::vector<FftEngine> engines()
{
    std::vector<FftEngine> all{FftEngine::Builtin};
    if (focus::detail::haveFftw())
        all.push_back(FftEngine::Fftw);
    return all;
}

class FftFloat : public testing::TestWithParam<FftEngine> {};

INSTANTIATE_TEST_SUITE_P(Engines, FftFloat, testing::ValuesIn(engines()),
                         [](const testing::TestParamInfo<FftEngine>& info) {
                             return info.param == FftEngine::Fftw ? "Fftw" : "Builtin";
                         });

TEST_P(FftFloat, MatchesTheDefinitionAtMixedRadixSizes)
{
    for (int n : {1, 2, 3, 5, 12, 60, 64, 90}) {
        std::vector<Cf> data(static_cast<size_t>(n)), scratch(static_cast<size_t>(n));
        for (int j = 0; j < n; ++j)
            data[size_t(j)] = {float(std::sin(1.3 * j)), float(std::cos(0.7 * j * j))};
        const std::vector<Cf> input = data;
        FftPlan::make(n, GetParam())->forward(data.data(), scratch.data());
        for (int k = 0; k < n; ++k) {
            std::complex<double> sum;
            for (int j = 0; j < n; ++j)
                sum += std::complex<double>(input[size_t(j)].re, input[size_t(j)].im)
                       * std::polar(1.0, -2.0 * M_PI * j * k / n);
            EXPECT_NEAR(data[size_t(k)].re, sum.real(), 1e-4 * n) << "n " << n << " k " << k;
            EXPECT_NEAR(data[size_t(k)].im, sum.imag(), 1e-4 * n) << "n " << n << " k " << k;
        }
    }
}

TEST_P(FftFloat, TwoDimensionalTransformsMatchTheDefinition)
{
    // Sizes that leave rows and columns over after the built-in batches of four, one that does not, and odd
    // sizes, whose rows start off FFTW's SIMD alignment.
    for (int n : {15, 18, 20, 25}) {
        const auto plan = FftPlan::make(n, GetParam());
        std::vector<Cf> data(size_t(n) * n), scratch(8 * size_t(n));
        for (size_t j = 0; j < data.size(); ++j)
            data[j] = {float(std::sin(0.9 * double(j))), float(std::cos(0.013 * double(j * j)))};
        const std::vector<Cf> input = data;
        plan->forward2d(data.data(), scratch.data());
        for (int ky = 0; ky < n; ++ky)
            for (int kx = 0; kx < n; ++kx) {
                std::complex<double> sum;
                for (int y = 0; y < n; ++y)
                    for (int x = 0; x < n; ++x) {
                        const Cf v = input[size_t(y) * n + size_t(x)];
                        sum += std::complex<double>(v.re, v.im) * std::polar(1.0, -2.0 * M_PI * (x * kx + y * ky) / n);
                    }
                const Cf got = data[size_t(ky) * n + size_t(kx)];
                EXPECT_NEAR(got.re, sum.real(), 1e-5 * n * n) << "n " << n << " k " << kx << "," << ky;
                EXPECT_NEAR(got.im, sum.imag(), 1e-5 * n * n) << "n " << n << " k " << kx << "," << ky;
            }
    }
}

TEST_P(FftFloat, PrunedTransformsEqualTheFullOne)
{
    const int n = 30;
    const auto plan = FftPlan::make(n, GetParam());
    std::vector<Cf> full(size_t(n) * n), scratch(8 * size_t(n));
    std::vector<uint8_t> rowNonzero(size_t(n), 0);
    for (int y = 7; y < 19; ++y) {
        rowNonzero[size_t(y)] = 1;
        for (int x = 0; x < n; ++x)
            full[size_t(y) * n + size_t(x)] = {float(std::sin(0.3 * x + y)), float(std::cos(0.11 * x * y))};
    }
    std::vector<Cf> masked = full, rows = full;
    plan->forward2d(full.data(), scratch.data());
    plan->forward2d(masked.data(), scratch.data(), rowNonzero.data());
    plan->forward2dRows(rows.data(), scratch.data(), 4, 21);
    for (int y = 0; y < n; ++y)
        for (int x = 0; x < n; ++x) {
            const Cf f = full[size_t(y) * n + size_t(x)], m = masked[size_t(y) * n + size_t(x)];
            EXPECT_NEAR(f.re, m.re, 1e-5 * n) << x << "," << y;  // zeros skipped, the same sums otherwise
            EXPECT_NEAR(f.im, m.im, 1e-5 * n) << x << "," << y;
            if (y < 4 || y >= 21)
                continue;
            const Cf r = rows[size_t(y) * n + size_t(x)];
            EXPECT_NEAR(f.re, r.re, 1e-4 * n) << x << "," << y;
            EXPECT_NEAR(f.im, r.im, 1e-4 * n) << x << "," << y;
        }
}

TEST(FftSize, IsTheNextProductOfTwosThreesAndFives)
{
    EXPECT_EQ(focus::detail::fftSize(97), 100);
    EXPECT_EQ(focus::detail::fftSize(257), 270);
    EXPECT_THROW(FftPlan::make(7, FftEngine::Builtin), std::invalid_argument);
    EXPECT_TRUE(focus::detail::isPowerOfTwo(64));
    EXPECT_FALSE(focus::detail::isPowerOfTwo(48));
}

TEST(FftEngines, ThisBuildUsesFftwWhereItWasFound)
{
    EXPECT_EQ(focus::detail::defaultFftEngine(), focus::detail::haveFftw() ? FftEngine::Fftw : FftEngine::Builtin);
    if (!focus::detail::haveFftw())
        EXPECT_THROW(FftPlan::make(8, FftEngine::Fftw), std::invalid_argument);
    else
        EXPECT_EQ(std::string(focus::detail::fftEngineName(FftEngine::Fftw)).rfind("FFTW 3.", 0), 0u);
}

}  // namespace
