#pragma once
// The read boundary's options (--allow-root, --max-resource-bytes), shared by every command that reads
// glTF files.
#include <cstdint>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "retime/boundary.hpp"

namespace cli {

struct BoundaryOptions {
    std::vector<std::string> allowRoots;
    std::string maxResourceBytes;
    bool strict = false;
};

void addBoundaryOptions(CLI::App& cmd, BoundaryOptions& o);
// --strict, for the commands that write what the file's images are needed for (resample, convert, preview).
void addStrictOption(CLI::App& cmd, BoundaryOptions& o);
// Checked: each root an existing folder, the size a byte count ("2G", "512M", "100000"). Usage error otherwise.
retime::ReadBoundary boundaryFrom(const BoundaryOptions& o);

}  // namespace cli
