#pragma once
// The shape of the glTF JSON (internal): every property gltf-retime reads has the JSON type the spec gives
// it, and every index it follows points at an existing object. Run once at load, so that the stages after
// it can read the JSON without meeting a string where a number belongs. Failures are InputError naming
// the JSON pointer: "/animations/0/channels/1/target/node: expected an index, got a string".
#include "core/json_parse.hpp"
#include "retime/document.hpp"

namespace retime {

// Integers written with a zero fraction (4.0) where the spec wants an integer become integers in place.
void checkStructure(Json& gltf);

// `object`'s member `key`, which the structure check made sure is there. nlohmann's const operator[] leaves
// a missing member undefined (an assert only debug builds check), so the library reads members through this:
// a gap in the structure check becomes an InputError naming the member, and no header of ours has to change
// what nlohmann's headers mean (a JSON_ASSERT defined differently in two translation units breaks the ODR).
// A test compiles lib/ and cli/ against a copy of nlohmann's header whose const key lookups are deprecated.
const Json& required(const Json& object, const std::string& key);

// How many elements the array member `key` has; 0 when it is missing (or, unchecked, not an array).
std::size_t arraySize(const Json& object, const char* key);

// The JSON pointer's value type in words ("a string", "an object", ...), for messages.
const char* jsonTypeName(const Json& j);

}  // namespace retime
