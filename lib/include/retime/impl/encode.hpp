#pragma once
// Tracks back into the document: the replaced animations get new samplers over tightly packed
// accessors (inputs carry min/max; equal time grids share one input accessor), and the accessors and
// bufferViews only they used are dropped. Every other object keeps its JSON; when indices of kept
// accessors or bufferViews must move, every reference is renumbered, including those inside extensions.
#include <vector>

#include "retime/document.hpp"
#include "retime/impl/track.hpp"

namespace retime {

struct EncodeOptions {
    Compression compression = Compression::None;
};

// Each clip replaces animations[clip.sourceIndex]; its tracks are that animation's channels, in order.
// Tracks marked `dropped` lose their channel; those marked `keepSource` keep their sampler and its
// accessors byte for byte (renumbered only); rotation values with ValueStorage Short or Byte are stored
// as normalized integers. Returns the bytes of animation data written (the new accessors' blob; compressed,
// the compressed streams).
//
// With Compression::Meshopt the new accessors lie in bufferViews of EXT_meshopt_compression (ATTRIBUTES
// mode, vertex codec version 0), one per kind of element (times; values by byte size and filter; each accessor at its bits),
// whose compressed streams make one new buffer and whose decoded bytes lie in a fallback buffer without
// data (`extensions.EXT_meshopt_compression.fallback`), so the extension is added to extensionsUsed and
// extensionsRequired. Tracks are stored through the filter the compact stage rounded them to
// (ReduceOptions::compression, lib/src/transform/meshopt_encode.hpp), so a reader decodes exactly the values that
// were measured; a track without one is stored losslessly. Each stream is decoded again before it is
// kept: one that does not give back the values is Error(Internal).
//
// The clips are taken (moved in by a caller done with them, else copied): uncompressed, the new buffer is
// made of their tracks' own arrays, written out from there rather than copied into a block of its own.
std::size_t encodeAnimations(Document& doc, std::vector<Clip> clips, const EncodeOptions& options = {});

// The bytes one clip's tracks take with Compression::Meshopt: the streams encodeAnimations would write for
// them alone (grouped, filtered and deduplicated as it does) and their accessors' JSON. What the compact
// stage weighs one layout of a clip against another by.
std::size_t compressedBytes(const std::vector<Track>& tracks);

}  // namespace retime
