// Included in the order a program that already uses nlohmann::json has them: nlohmann first, then the
// library. The library's headers must build after it, and their JSON type be the one the program has.
#include <nlohmann/json.hpp>

#include <type_traits>

#include "retime/document.hpp"
#include "retime/gltf_read.hpp"

static_assert(std::is_same_v<retime::Json, nlohmann::ordered_json>);

std::size_t animationsIn(const char* path) {
    const nlohmann::ordered_json& j = retime::readDocument(path).json;
    return j.contains("animations") ? j.at("animations").size() : 0;
}
