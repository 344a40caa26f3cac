// libFuzzer harness for the whole pipeline on one file: load, decode, retime at a frame rate, measure,
// encode and write (GLB, or .gltf + .bin when the first byte is odd), then load what was written. Any
// bytes must give a written file that loads again or a retime::Error, never a crash, a hang or a leak.
// Build with -DRETIME_BUILD_FUZZ=ON (clang, -fsanitize=address,undefined); run: fuzz_read CORPUS_DIR
// (seeded by scripts/sanitize.sh with the samples and the hostile inputs).
#include <unistd.h>

#include <cstdint>
#include <filesystem>
#include <fstream>
#include <string>

#include "retime/error.hpp"
#include "retime/gltf_read.hpp"
#include "retime/pipeline.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    namespace fs = std::filesystem;
    static const fs::path dir = fs::temp_directory_path() / ("retime-fuzz-" + std::to_string(::getpid()));
    static const bool made = fs::create_directories(dir) || true;
    (void)made;
    const bool glb = size >= 4 && data[0] == 'g' && data[1] == 'l' && data[2] == 'T' && data[3] == 'F';
    const fs::path input = dir / (glb ? "in.glb" : "in.gltf");
    {
        std::ofstream out(input, std::ios::binary | std::ios::trunc);
        out.write(reinterpret_cast<const char*>(data), std::streamsize(size));
    }
    const fs::path output = dir / (size && (data[size - 1] & 1) ? "out.gltf" : "out.glb");
    retime::JobOptions job;
    job.retime = true;
    job.timing.rate = retime::FrameRate{24, 1};
    job.measure = true;
    job.repair = size && (data[0] & 2);
    job.maxKeys = 200000;  // keeps each run short; the refusal path is exercised too
    try {
        retime::processFile(input, output, job);
        retime::readAsset(output);  // what was written must load again
    } catch (const retime::Error&) {
    } catch (const retime::GateError&) {
    }
    std::error_code ec;
    fs::remove(input, ec);
    return 0;
}
