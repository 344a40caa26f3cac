#pragma once
// Work spread over threads inside one file (internal): f(i) for every i in [0, n), taken in order by
// `threads` workers. Results must go to per-index slots so that they do not depend on the thread count.
// An exception is rethrown on the caller's thread: the one of the lowest index, so the error a user
// sees does not depend on timing either.
#include <algorithm>
#include <atomic>
#include <exception>
#include <mutex>
#include <thread>
#include <vector>

#include "core/memory_internal.hpp"

namespace retime {

template <class F>
void parallelFor(std::size_t n, int threads, F&& f) {
    threads = int(std::min<std::size_t>(std::size_t(std::max(threads, 1)), n));
    if (threads <= 1) {
        for (std::size_t i = 0; i < n; ++i) f(i);
        return;
    }
    std::atomic<std::size_t> next{0};
    std::atomic<bool> failed{false};
    std::mutex lock;
    std::size_t failedAt = n;
    std::exception_ptr error;
    auto worker = [&] {
        adviseThreadHeap();
        for (std::size_t i; !failed && (i = next++) < n;) {
            try {
                f(i);
            } catch (...) {
                std::lock_guard<std::mutex> g(lock);
                if (i < failedAt) failedAt = i, error = std::current_exception();
                failed = true;
            }
        }
    };
    std::vector<std::thread> pool;
    for (int t = 1; t < threads; ++t) pool.emplace_back(worker);
    worker();
    for (std::thread& t : pool) t.join();
    if (error) std::rethrow_exception(error);
}

}  // namespace retime
