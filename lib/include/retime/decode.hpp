#pragma once
// Accessors to tracks. Reads FLOAT and the normalized integer types with the spec's decoding
// (max(c / 127, -1), c / 255, max(c / 32767, -1), c / 65535), sparse accessors and strided bufferViews.
#include <string>
#include <utility>
#include <vector>

#include "retime/document.hpp"
#include "retime/error.hpp"
#include "retime/track.hpp"

namespace retime {

// Bounds of every bufferView and accessor (sparse parts included) against the buffers they read, and
// the indices that point at them. Throws InputError naming the first offender.
void checkReferences(const Document& doc);

// `components` floats per element, `count` elements. Throws InputError on any out-of-bounds reference.
std::vector<float> readAccessor(const Document& doc, int accessor, int* components = nullptr);

// Every animation of the document, one Track per channel. Throws InputError on malformed samplers.
std::vector<Clip> decodeAnimations(const Document& doc);

// The same a channel at a time, so a pipeline can hold one source track in memory at once.
std::size_t animationCount(const Document& doc);
std::size_t channelCount(const Document& doc, std::size_t animation);
std::string animationName(const Document& doc, std::size_t animation);
Track decodeChannel(const Document& doc, std::size_t animation, std::size_t channel);
std::pair<double, double> channelTimeRange(const Document& doc, std::size_t animation, std::size_t channel);

// The accessor indices each channel's sampler reads.
struct SamplerAccessors {
    int input = -1, output = -1;
};
SamplerAccessors samplerAccessors(const Document& doc, int animation, int sampler);

}  // namespace retime
