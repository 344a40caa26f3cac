#pragma once
// Stage timings on stderr when RETIME_TRACE is set, with the resident set after each stage and its peak so
// far: for profiling the pipeline, off otherwise.
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>

namespace retime {

class StageTimer {
public:
    StageTimer() : on_(std::getenv("RETIME_TRACE") != nullptr), last_(std::chrono::steady_clock::now()) {}
    void lap(const char* stage) {
        if (!on_) return;
        auto now = std::chrono::steady_clock::now();
        long rss = 0, peak = 0;
        if (std::FILE* f = std::fopen("/proc/self/status", "r")) {
            char line[256];
            while (std::fgets(line, sizeof line, f)) {
                if (!std::strncmp(line, "VmRSS:", 6)) rss = std::atol(line + 6);
                if (!std::strncmp(line, "VmHWM:", 6)) peak = std::atol(line + 6);
            }
            std::fclose(f);
        }
        std::fprintf(stderr, "[trace] %-10s %8.2f ms  rss %7.1f MB  peak %7.1f MB\n", stage,
                     std::chrono::duration<double, std::milli>(now - last_).count(), rss / 1024.0, peak / 1024.0);
        last_ = std::chrono::steady_clock::now();
    }

private:
    bool on_;
    std::chrono::steady_clock::time_point last_;
};

}  // namespace retime
