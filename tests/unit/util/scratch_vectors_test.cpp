// The parallel loops' vectors: a PrivateVector's storage is whole cache lines of its own (what keeps one
// thread's per-sample writes from slowing the others), and an UninitialisedVector still constructs what it is
// given a value for.
#include <gtest/gtest.h>

#include <cstdint>

#include "util/private_vector.h"
#include "util/uninitialised_vector.h"

namespace {

TEST(PrivateVector, StorageStartsOnACacheLine)
{
    for (size_t n = 1; n <= 40; ++n) {
        focus::detail::PrivateVector<float> a(n, 1.0f), b(n, 2.0f);
        EXPECT_EQ(reinterpret_cast<uintptr_t>(a.data()) % 64, 0u) << n;
        EXPECT_EQ(reinterpret_cast<uintptr_t>(b.data()) % 64, 0u) << n;
        // Two blocks allocated one after the other share no line.
        const auto lineOf = [](const float* p) { return reinterpret_cast<uintptr_t>(p) / 64; };
        EXPECT_TRUE(lineOf(a.data() + n - 1) < lineOf(b.data()) || lineOf(b.data() + n - 1) < lineOf(a.data()));
        EXPECT_EQ(a.back(), 1.0f);
        EXPECT_EQ(b.front(), 2.0f);
    }
}

TEST(UninitialisedVector, ConstructsWhatItIsGiven)
{
    focus::detail::UninitialisedVector<int32_t> v;
    v.resize(1000);  // left for the writer
    for (size_t i = 0; i < v.size(); ++i)
        v[i] = int32_t(i);
    v.resize(2000, 7);
    EXPECT_EQ(v[999], 999);
    EXPECT_EQ(v[1000], 7);
    EXPECT_EQ(v[1999], 7);
    const focus::detail::UninitialisedVector<float> w(3, 0.5f);
    EXPECT_EQ(w[2], 0.5f);
}

}  // namespace
