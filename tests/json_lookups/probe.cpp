// Must not compile against the checking header (tests/json_lookups/json_lookups.cmake): a const key lookup.
#include <nlohmann/json.hpp>

bool hasName(const nlohmann::ordered_json& node) { return node["name"].is_string(); }
