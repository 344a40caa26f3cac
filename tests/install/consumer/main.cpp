// Resamples a file at 30 fps through the library's in-memory entry (bytes in, bytes out) and prints the
// worst rotation deviation.
#include <cstdio>
#include <fstream>
#include <iterator>
#include <vector>

#include "retime/retime.hpp"

std::size_t animationsIn(const char* path);  // nlohmann_first.cpp

int main(int argc, char** argv) {
    if (argc != 3) return 2;
    if (animationsIn(argv[1]) == 0) return std::puts("no animations read"), 1;
    std::ifstream in(argv[1], std::ios::binary);
    const std::vector<char> chars((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    const std::vector<std::byte> bytes(reinterpret_cast<const std::byte*>(chars.data()),
                                       reinterpret_cast<const std::byte*>(chars.data()) + chars.size());
    retime::Document doc = retime::readDocument(bytes);
    retime::JobOptions job;
    job.retime = true;
    job.timing.rate = retime::parseFrameRate("30");
    const retime::FileReport report = retime::run(doc, job);
    const std::vector<std::byte> glb = retime::writeGlb(doc);
    std::ofstream(argv[2], std::ios::binary)
        .write(reinterpret_cast<const char*>(glb.data()), std::streamsize(glb.size()));
    std::printf("written %d, worst rotation deviation %.6f degrees\n", int(!glb.empty()),
                report.totals().maxRotationDegrees);
    return glb.empty() ? 1 : 0;
}
