#pragma once
// Stage timings on stderr when RETIME_TRACE is set: for profiling the pipeline, off otherwise.
#include <chrono>
#include <cstdio>
#include <cstdlib>

namespace retime {

class StageTimer {
public:
    StageTimer() : on_(std::getenv("RETIME_TRACE") != nullptr), last_(std::chrono::steady_clock::now()) {}
    void lap(const char* stage) {
        if (!on_) return;
        auto now = std::chrono::steady_clock::now();
        std::fprintf(stderr, "[trace] %-10s %8.2f ms\n", stage, std::chrono::duration<double, std::milli>(now - last_).count());
        last_ = now;
    }

private:
    bool on_;
    std::chrono::steady_clock::time_point last_;
};

}  // namespace retime
