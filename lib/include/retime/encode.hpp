#pragma once
// Tracks back into the document: the replaced animations get new samplers over tightly packed FLOAT
// accessors (inputs carry min/max; equal time grids share one input accessor), and the accessors and
// bufferViews only they used are dropped. Every other object keeps its JSON; when indices of kept
// accessors or bufferViews must move, every reference is renumbered, including those inside extensions.
#include <vector>

#include "retime/document.hpp"
#include "retime/track.hpp"

namespace retime {

// Each clip replaces animations[clip.sourceIndex]; its tracks are that animation's channels, in order.
void encodeAnimations(Document& doc, const std::vector<Clip>& clips);

}  // namespace retime
