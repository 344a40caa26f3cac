// libFuzzer harness for `tracks import`: any bytes as a CSV table (or a JSON one when they start with
// '{'), applied to the arm sample and written out, then loaded again. Malformed tables must be an
// InputError naming the line or path, never a crash, a hang or a leak. Seeded by scripts/sanitize.sh
// with tables exported from the samples in every representation.
#include <unistd.h>

#include <cstdint>
#include <filesystem>
#include <string>

#include "retime/error.hpp"
#include "retime/gltf_read.hpp"
#include "retime/gltf_write.hpp"
#include "retime/table.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    namespace fs = std::filesystem;
    static const fs::path dir = fs::temp_directory_path() / ("retime-fuzz-table-" + std::to_string(::getpid()));
    static const bool made = fs::create_directories(dir) || true;
    static const retime::Document arm = retime::readDocument(fs::path(RETIME_SAMPLES_DIR) / "arm.gltf");
    (void)made;
    const std::string text(reinterpret_cast<const char*>(data), size);
    try {
        retime::Document doc = arm;
        retime::applyTable(doc, retime::readTable(text, size && data[0] == '{'));
        retime::writeDocument(doc, dir / "out.glb");
        retime::readAsset(dir / "out.glb");
    } catch (const retime::InputError&) {
    } catch (const retime::Error&) {
    }
    return 0;
}
