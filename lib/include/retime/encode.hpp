#pragma once
// Tracks back into the document: the replaced animations get new samplers over tightly packed
// accessors (inputs carry min/max; equal time grids share one input accessor), and the accessors and
// bufferViews only they used are dropped. Every other object keeps its JSON; when indices of kept
// accessors or bufferViews must move, every reference is renumbered, including those inside extensions.
#include <vector>

#include "retime/document.hpp"
#include "retime/track.hpp"

namespace retime {

// Each clip replaces animations[clip.sourceIndex]; its tracks are that animation's channels, in order.
// Tracks marked `dropped` lose their channel; those marked `keepSource` keep their sampler and its
// accessors byte for byte (renumbered only); rotation values with ValueStorage Short or Byte are stored
// as normalized integers. Returns the bytes of animation data written (the new accessors' blob).
std::size_t encodeAnimations(Document& doc, const std::vector<Clip>& clips);

}  // namespace retime
