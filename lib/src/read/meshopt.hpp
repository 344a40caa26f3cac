#pragma once
// EXT_meshopt_compression and KHR_meshopt_compression (internal): bufferViews whose bytes are stored
// compressed elsewhere. At load, every compressed view whose own buffer has no data (the fallback
// buffer, `extensions.EXT_meshopt_compression.fallback: true`, no uri) is decoded with meshoptimizer
// into that buffer, which then holds the decoded bytes (Document::bufferDecoded), so every reader sees
// plain bufferViews. The writer keeps the compressed bytes of the views it writes back and never writes
// a decoded buffer's bytes.
#include "retime/document.hpp"

namespace retime {

// The view's compression object (either extension), or nullptr.
const Json* meshoptOf(const Json& bufferView);
Json* meshoptOf(Json& bufferView);

// Throws InputError naming the view for data that cannot be decoded faithfully: bad mode, filter or
// stride, sizes that do not fit, compressed bytes outside their buffer, corrupt data, or a codec version
// or filter newer than this build's meshoptimizer knows.
void decodeMeshoptViews(Document& doc);

}  // namespace retime
