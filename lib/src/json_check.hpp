#pragma once
// The shape of the glTF JSON (internal): every property gltf-retime reads has the JSON type the spec gives
// it, and every index it follows points at an existing object. Run once at load, so that the stages after
// it can read the JSON without meeting a string where a number belongs. Failures are InputError naming
// the JSON pointer: "/animations/0/channels/1/target/node: expected an index, got a string".
#include "retime/document.hpp"

namespace retime {

void checkStructure(const Json& gltf);

// The JSON pointer's value type in words ("a string", "an object", ...), for messages.
const char* jsonTypeName(const Json& j);

}  // namespace retime
