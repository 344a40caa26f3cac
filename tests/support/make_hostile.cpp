// Writes every hostile input (hostile.hpp) into a folder: OUT/NAME/... for inspection and OUT/seeds/NAME.ext
// as a flat fuzzing corpus.
#include <cstdio>

#include "hostile.hpp"

int main(int argc, char** argv) {
    if (argc != 2) {
        std::fprintf(stderr, "usage: %s OUTPUT_DIR\n", argv[0]);
        return 2;
    }
    namespace fs = std::filesystem;
    fs::path out = argv[1];
    fs::create_directories(out / "seeds");
    for (const support::HostileCase& c : support::hostileCases()) {
        fs::path input = c.make(out / c.name);
        // Seeds are single files: a .gltf with an external .bin is fine too, the harness loads it from here.
        std::error_code ec;
        fs::copy_file(input, out / "seeds" / (c.name + input.extension().string()),
                      fs::copy_options::overwrite_existing, ec);
    }
    return 0;
}
