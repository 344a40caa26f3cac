// libFuzzer harness for the loader and decoder: any bytes must give an asset or a retime::Error, never a
// crash. Build with -DRETIME_BUILD_FUZZ=ON (clang); run: fuzz_read CORPUS_DIR (seed it with samples/*.glb).
#include <unistd.h>

#include <cstdint>
#include <fstream>
#include <string>

#include "retime/decode.hpp"
#include "retime/encode.hpp"
#include "retime/error.hpp"
#include "retime/gltf_read.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    static const std::string path = "/tmp/retime-fuzz-" + std::to_string(::getpid()) + ".glb";
    {
        std::ofstream out(path, std::ios::binary | std::ios::trunc);
        out.write(reinterpret_cast<const char*>(data), std::streamsize(size));
    }
    try {
        retime::Asset a = retime::readAsset(path);
        retime::encodeAnimations(a.document, a.clips);  // re-encoding what was decoded must hold too
    } catch (const retime::Error&) {
    }
    return 0;
}
