// Work the studio runs off the UI thread, so the window keeps drawing while it runs: observing a
// recording (seconds on a long one), sending a plan to ROS (up to the master's and the subscriber's
// timeouts). The UI thread polls done() each frame, shows progress(), may cancel(), and takes the
// result on its own thread; the work itself must touch nothing the UI thread uses.
#pragma once

#include <atomic>
#include <chrono>
#include <exception>
#include <functional>
#include <future>
#include <string>
#include <utility>

namespace grasp::studio {

template <class Result>
class BackgroundTask {
public:
    /// The work gets a progress callback (frames done, of total); it returns false once cancel()
    /// was called, and the work should then stop early.
    using Progress = std::function<bool(int done, int total)>;
    using Work = std::function<Result(const Progress&)>;

    BackgroundTask(std::string what, Work work) : what_(std::move(what)) {
        future_ = std::async(std::launch::async, [this, work = std::move(work)]() {
            return work([this](int done, int total) {
                done_.store(done);
                total_.store(total);
                return !cancelled_.load();
            });
        });
    }
    /// Cancels and waits: the work never outlives what it was started for.
    ~BackgroundTask() {
        cancel();
        if (future_.valid()) future_.wait();
    }
    BackgroundTask(const BackgroundTask&) = delete;
    BackgroundTask& operator=(const BackgroundTask&) = delete;

    const std::string& what() const { return what_; }
    bool done() const { return future_.wait_for(std::chrono::seconds(0)) == std::future_status::ready; }
    void wait() const { future_.wait(); }
    std::pair<int, int> progress() const { return {done_.load(), total_.load()}; }
    void cancel() { cancelled_.store(true); }
    bool cancelled() const { return cancelled_.load(); }
    /// The result, once done(); rethrows what the work threw. Only once.
    Result take() { return future_.get(); }

private:
    std::string what_;
    std::atomic<int> done_{0}, total_{0};
    std::atomic<bool> cancelled_{false};
    std::future<Result> future_;
};

}  // namespace grasp::studio
