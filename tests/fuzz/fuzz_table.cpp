// libFuzzer harness for `tracks import`: any bytes as a CSV table (or a JSON one when they start with
// '{'), applied to the arm sample (merged, then replacing) and written out, then loaded again. Malformed
// tables and values no file can hold must be an InputError naming the line or path, never a crash, a hang,
// a leak or a file the tool then refuses to read. Seeded by scripts/sanitize.sh
// with tables exported from the samples in every representation.
#include <unistd.h>

#include <cstdint>
#include <cstdio>
#include <cstdlib>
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
    retime::Table table;
    try {
        table = retime::readTable(text, size && data[0] == '{');
    } catch (const retime::InputError&) {
        return 0;
    }
    // Both ways of importing; whatever either writes must load again, as the tool reads it.
    for (retime::ImportMode mode : {retime::ImportMode::Merge, retime::ImportMode::Replace}) {
        try {
            retime::Document doc = arm;
            (void)retime::summaryLine(retime::applyTable(doc, table, mode));
            retime::writeDocument(doc, dir / "out.glb");
        } catch (const retime::InputError&) {
            continue;
        } catch (const retime::Error&) {
            continue;
        }
        try {
            retime::readAsset(dir / "out.glb");
        } catch (const retime::Error& e) {
            std::fprintf(stderr, "fuzz_table: an imported table wrote a file the tool refuses: %s\n", e.what());
            std::abort();
        }
    }
    return 0;
}
