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
        if (on_) faults_ = faults(), cpu_ = cpuMs();
    }
    // The stage's wall time, CPU time (user + system, all threads: over the wall time, how parallel it ran), page faults (this machine's costliest event), the resident set after it.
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
        const double cpu = cpuMs();
        std::fprintf(stderr, "[trace] %-10s %8.2f ms  cpu %8.2f ms  rss %7.1f MB  peak %7.1f MB  page faults %6ld\n",
                     stage, std::chrono::duration<double, std::milli>(now - last_).count(), cpu - cpu_, rss / 1024.0,
                     peak / 1024.0, f - faults_);
        faults_ = f, cpu_ = cpu;
        last_ = std::chrono::steady_clock::now();
    }

private:
    static long faults() {
        struct rusage usage;
        getrusage(RUSAGE_SELF, &usage);
        return usage.ru_minflt + usage.ru_majflt;
    }

    static double cpuMs() {
        struct rusage usage;
        getrusage(RUSAGE_SELF, &usage);
        auto ms = [](const timeval& t) { return double(t.tv_sec) * 1e3 + double(t.tv_usec) * 1e-3; };
        return ms(usage.ru_utime) + ms(usage.ru_stime);
    }

    bool on_;
    long faults_ = 0;
    double cpu_ = 0.0;
    std::chrono::steady_clock::time_point last_;
};

}  // namespace retime
