// A share of work done, counted by whichever threads do the work and reported to one callback: by one thread at
// a time, at most once a percent, and 1 when the last item is done (a command's progress bar, Session::progress).
#pragma once
#include <algorithm>
#include <atomic>
#include <cstdint>
#include <functional>
#include <mutex>

namespace focus::detail {

class Progress {
public:
    /// `report` may be empty: then nothing is counted. `total`: the items of work.
    Progress(const std::function<void(float)>& report, int64_t total) : report_(report), total_(std::max<int64_t>(total, 1))
    {
    }

    /// `items` more are done; from any thread.
    void add(int64_t items)
    {
        if (!report_)
            return;
        const int64_t done = done_ += items;
        const int percent = int(std::min<int64_t>(done, total_) * 100 / total_);
        if (percent <= reported_.load())
            return;
        std::lock_guard<std::mutex> hold(reporting_);
        if (percent <= reported_.load())
            return;
        reported_ = percent;
        report_(percent == 100 ? 1.0f : float(done) / float(total_));
    }

private:
    const std::function<void(float)>& report_;
    const int64_t total_;
    std::atomic<int64_t> done_{0};
    std::atomic<int> reported_{-1};
    std::mutex reporting_;
};

}  // namespace focus::detail
