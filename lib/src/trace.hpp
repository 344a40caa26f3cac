#pragma once
// Stage timings on stderr when RETIME_TRACE is set, with the resident set after each stage and its peak so
// far: for profiling the pipeline, off otherwise.
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>

#include <sys/resource.h>

namespace retime {

class StageTimer {
public:
    StageTimer() : on_(std::getenv("RETIME_TRACE") != nullptr), last_(std::chrono::steady_clock::now()) {
        if (on_) faults_ = faults();
    }
    // The stage's wall time and page faults (this machine's costliest event), the resident set after it.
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
        const long f = faults();
        std::fprintf(stderr, "[trace] %-10s %8.2f ms  rss %7.1f MB  peak %7.1f MB  page faults %6ld\n", stage,
                     std::chrono::duration<double, std::milli>(now - last_).count(), rss / 1024.0, peak / 1024.0, f - faults_);
        faults_ = f;
        last_ = std::chrono::steady_clock::now();
    }

private:
    static long faults() {
        struct rusage usage;
        getrusage(RUSAGE_SELF, &usage);
        return usage.ru_minflt + usage.ru_majflt;
    }

    bool on_;
    long faults_ = 0;
    std::chrono::steady_clock::time_point last_;
};

}  // namespace retime
