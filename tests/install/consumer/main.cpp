// Resamples a file at 30 fps through the library and prints the worst rotation deviation.
#include <cstdio>

#include "retime/pipeline.hpp"

std::size_t animationsIn(const char* path);  // nlohmann_first.cpp

int main(int argc, char** argv) {
    if (argc != 3) return 2;
    if (animationsIn(argv[1]) == 0) return std::puts("no animations read"), 1;
    retime::JobOptions job;
    job.retime = true;
    job.timing.rate = retime::parseFrameRate("30");
    retime::FileReport report = retime::processFile(argv[1], argv[2], job);
    double worst = 0;
    for (const auto& a : report.animations)
        for (const auto& c : a.channels)
            if (c.deviation && c.path == retime::TargetPath::Rotation) worst = std::max(worst, c.deviation->max);
    std::printf("written %d, worst rotation deviation %.6f degrees\n", int(report.written), worst);
    return report.written ? 0 : 1;
}
