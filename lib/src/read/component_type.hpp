#pragma once
// glTF accessor component types (internal): their codes, sizes and how a normalized integer reads as a real
// number, for every stage that reads or writes accessor bytes.
#include <algorithm>
#include <cstdint>

namespace retime {

constexpr int kByte = 5120, kUByte = 5121, kShort = 5122, kUShort = 5123, kUInt = 5125, kFloat = 5126;

// Bytes per component; 0 for a code the spec does not have.
constexpr int componentSize(int type) {
    switch (type) {
        case kByte:
        case kUByte: return 1;
        case kShort:
        case kUShort: return 2;
        case kUInt:
        case kFloat: return 4;
        default: return 0;
    }
}

// The value a normalized integer `raw` of `type` stands for (glTF 2.0, "Animations" and KHR_mesh_quantization:
// max(c / 127, -1) for bytes, c / 255 unsigned, and likewise for 16 bits). The division is done in `Real`, so
// the float path (accessor decoding) and the double path (positions, Draco values) each round once. The spec
// allows no normalized 32-bit integers; a file that has them anyway reads them the same way.
template <class Real>
Real normalizedValue(Real raw, int type) {
    switch (type) {
        case kByte: return std::max(raw / Real(127), Real(-1));
        case kUByte: return raw / Real(255);
        case kShort: return std::max(raw / Real(32767), Real(-1));
        case kUShort: return raw / Real(65535);
        case kUInt: return Real(double(raw) / 4294967295.0);
        default: return raw;
    }
}

}  // namespace retime
