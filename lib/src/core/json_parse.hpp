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
// past kMaxJsonDepth. Throws InputError naming the byte offset of the error in the file ("JSON syntax
// error at byte offset 118: parse error at line 7, column 3: syntax error while parsing object - ..."):
// `fileOffset` is where the text starts in its file (20 for a GLB's JSON chunk, after the header and the
// chunk's header), so that the offset is one a hex dump of the file shows; nlohmann's line and column
// count within the text.
Json parseJson(const std::uint8_t* text, std::size_t size, std::size_t fileOffset = 0);
inline Json parseJson(const std::string& text) {
    return parseJson(reinterpret_cast<const std::uint8_t*>(text.data()), text.size());
}

}  // namespace retime
