#pragma once
// The run's file-system boundary for what a glTF names by URI. A crafted asset must not make the tool
// read outside the folders the run was given, nor read anything but regular files: a resource URI is
// resolved against the referring file's folder and opened beneath one of the read roots (that folder,
// plus any the caller allows), with symlinks followed only where the kernel keeps them beneath the root.
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

namespace retime {

struct ReadBoundary {
    // Folders besides the referring file's own that resources may be read from (layouts such as
    // "../textures/"). Each is resolved (symlinks and all) when the document is read.
    std::vector<std::filesystem::path> allowRoots;
    // A resource (buffer or image file) larger than this is refused before it is read.
    std::uint64_t maxResourceBytes = std::uint64_t(2) << 30;
};

}  // namespace retime
