#pragma once
// The data model every stage shares: plain structs, no glTF library types.
#include <cstddef>
#include <string>
#include <vector>

namespace retime {

enum class Interpolation { Step, Linear, CubicSpline };
// How an output's values are to be stored: float32, or normalized SHORT / BYTE (rotations, quantize.hpp).
enum class ValueStorage { Float, Short, Byte };
enum class TargetPath { Translation, Rotation, Scale, Weights, Pointer };
// The EXT_meshopt_compression filter a track's values are stored through (meshopt_encode.hpp): its values
// are then exactly what a reader decodes, so measuring them measures what plays.
enum class MeshoptFilter { None, Quaternion, Exponential };
// How a file's new animation data is stored (encode.hpp): plain accessors, or EXT_meshopt_compression
// bufferViews.
enum class Compression { None, Meshopt };

const char* toString(Interpolation);
const char* toString(TargetPath);

// One animation channel with its sampler's keys. Values are floats as glTF stores them, `components` per
// element; CUBICSPLINE tracks hold (in-tangent, value, out-tangent) per key, so 3 elements a key.
// Quaternions stay in glTF order (x, y, z, w).
struct Track {
    int node = -1;  // target node; -1 for KHR_animation_pointer channels
    TargetPath path = TargetPath::Translation;
    std::string pointer;  // the KHR_animation_pointer JSON pointer, empty for plain channels
    Interpolation interpolation = Interpolation::Linear;
    int components = 3;
    bool rotation = false;   // unit quaternions (a node rotation, directly or by pointer): slerp, hemispheres
    int sourceSampler = -1;  // the sampler it was decoded from, so the writer can keep that sampler's extras
    ValueStorage storage = ValueStorage::Float;
    bool dropped = false;     // the writer removes this channel (a constant channel equal to the rest pose)
    bool keepSource = false;  // the writer keeps this channel's sampler and accessors exactly as stored
    // Set by applyMeshoptFilter: the compressed writer stores the values through this filter at these bits
    // (None: as they are, losslessly).
    MeshoptFilter meshoptFilter = MeshoptFilter::None;
    int meshoptBits = 0;
    std::vector<float> times;
    std::vector<float> values;

    std::size_t keyCount() const { return times.size(); }
    int elementsPerKey() const { return interpolation == Interpolation::CubicSpline ? 3 : 1; }
    // The key's value (not a tangent): `components` floats.
    const float* value(std::size_t key) const {
        return values.data() + (key * elementsPerKey() + (elementsPerKey() == 3 ? 1 : 0)) * components;
    }
    float* value(std::size_t key) {
        return values.data() + (key * elementsPerKey() + (elementsPerKey() == 3 ? 1 : 0)) * components;
    }
    double startTime() const { return times.empty() ? 0.0 : times.front(); }
    double endTime() const { return times.empty() ? 0.0 : times.back(); }
};

// One glTF animation: a track per channel, in channel order.
struct Clip {
    std::string name;
    int sourceIndex = -1;  // index of the animation in the file it came from
    std::vector<Track> tracks;

    double startTime() const;  // earliest first key over the tracks (0 when there are none)
    double endTime() const;    // latest last key
};

}  // namespace retime
