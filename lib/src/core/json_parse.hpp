#pragma once
// Bounded JSON parsing (internal), for every JSON the tool reads: a glTF's, a table's, a manifest's, and
// the glTFs of an output folder that the writer checks for references before it removes a buffer file.
#include <cstddef>
#include <cstdint>
#include <string>

#include "retime/document.hpp"

namespace retime {

// Arrays and objects may nest this deep in any JSON the tool reads (glTF, manifests, tables): deeper
// nesting is refused before parsing, so that no walk over the parsed value (the serializer, the
// extension-reference walk) can run out of stack.
constexpr std::size_t kMaxJsonDepth = 512;

// Parses JSON text (a UTF-8 byte-order mark and trailing NULs of a GLB chunk allowed), refusing nesting
// past kMaxJsonDepth. Throws InputError ("JSON syntax error: ...").
Json parseJson(const std::uint8_t* text, std::size_t size);
inline Json parseJson(const std::string& text) {
    return parseJson(reinterpret_cast<const std::uint8_t*>(text.data()), text.size());
}

}  // namespace retime
