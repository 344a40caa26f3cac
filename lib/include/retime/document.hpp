#pragma once
// A glTF file as the writer patches it: the source JSON with its key order, and the bytes of each buffer.
#include <cstdint>
#include <filesystem>
#include <vector>

#include <nlohmann/json.hpp>

namespace retime {

using Json = nlohmann::ordered_json;

struct Document {
    Json json;
    std::vector<std::vector<std::uint8_t>> buffers;  // one per json["buffers"] entry, resolved (GLB, file, data:)
    std::filesystem::path baseDir;                   // where relative image URIs resolve
};

}  // namespace retime
