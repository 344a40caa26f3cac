// libFuzzer harness for the whole pipeline on one file: load, decode, retime at a frame rate, measure,
// encode and write (GLB, or .gltf + .bin when the last byte is odd), then load what was written. The
// input's size picks the job, so each shape meets every path: resample at 24 fps; reduce and quantize;
// convert plus inspect; resample at 30000/1001 fps on two threads. Any bytes must give a written file
// that loads again or a retime::Error, never a crash, a hang or a leak.
// Build with -DRETIME_BUILD_FUZZ=ON (clang, -fsanitize=address,undefined); run: fuzz_read CORPUS_DIR
// (seeded by scripts/sanitize.sh with the samples and the hostile inputs).
#include <unistd.h>

#include <cstdint>
#include <filesystem>
#include <fstream>
#include <string>

#include "retime/error.hpp"
#include "retime/gltf_read.hpp"
#include "retime/inspect.hpp"
#include "retime/table.hpp"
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
    job.repair = size & 32;
    job.maxKeys = 200000;  // keeps each run short; the refusal path is exercised too
    const int mode = int(size % 4);
    if (mode == 1) {
        job.reduce.enabled = true;
        job.reduce.quantizeBits = size & 4 ? 16 : 8;
        if (size & 8) job.reduce.vertexTolerance = 0.001, job.reduce.vertexRelative = true;
        job.reduce.dropRestChannels = size & 16;
    } else if (mode == 2) {
        job.retime = false;
    } else if (mode == 3) {
        job.timing.rate = retime::FrameRate{30000, 1001};
        job.threads = 2;
    }
    if (mode == 2) try {
            retime::Document doc = retime::readDocument(input);
            (void)retime::toJson(retime::inspectDocument(doc), true);
            retime::ExportOptions as;
            as.format.representation = size & 4 ? retime::Representation::Euler : retime::Representation::Matrix;
            as.format.order = retime::EulerOrder::ZXY;
            if (size & 8) as.at = retime::FrameRate{25, 1};
            const retime::Table table = retime::exportTable(doc, {}, as);
            retime::applyTable(
                doc, retime::readTable(size & 16 ? retime::writeJson(table) : retime::writeCsv(table), size & 16));
        } catch (const retime::InputError&) {  // animation data that does not decode, as the CLI reports it
        } catch (const retime::Error&) {}
    try {
        retime::processFile(input, output, job);
        retime::readAsset(output);    // what was written must load again
    } catch (const retime::Error&) {  // GateError included
    }
    std::error_code ec;
    fs::remove(input, ec);
    return 0;
}
