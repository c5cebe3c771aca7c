// The progress every long library call reports: counted from many threads, told to one callback at a time.
#include "util/progress.h"

#include <gtest/gtest.h>

#include <OpenImageIO/parallel.h>

#include <mutex>
#include <vector>

namespace {

TEST(Progress, ThreadsCountedTellOneCallbackRisingToOne)
{
    std::vector<float> told;
    int inside = 0, mostInside = 0;
    const std::function<void(float)> report = [&](float done) {
        mostInside = std::max(mostInside, ++inside);  // the lock: never two at once
        told.push_back(done);
        --inside;
    };
    focus::detail::Progress progress(report, 5000);
    OIIO::parallel_for(int64_t(0), int64_t(5000), [&](int64_t) { progress.add(1); });
    ASSERT_FALSE(told.empty());
    EXPECT_LE(told.size(), 101u);  // at most once a percent
    EXPECT_EQ(told.back(), 1.0f);
    EXPECT_EQ(mostInside, 1);
    for (size_t i = 1; i < told.size(); ++i)
        EXPECT_GT(told[i], told[i - 1]);
    const std::function<void(float)> none;
    focus::detail::Progress silent(none, 10);
    silent.add(10);  // no callback: nothing to call
}

}  // namespace
