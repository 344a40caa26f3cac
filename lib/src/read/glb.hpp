#pragma once
// The GLB container (internal): chunk constants, and one writer used for output files and for the
// in-memory GLB handed to tinygltf.
#include <cstdint>
#include <ostream>
#include <string>
#include <vector>

#include "retime/document.hpp"

namespace retime {

constexpr std::uint32_t kGlbMagic = 0x46546C67, kJsonChunk = 0x4E4F534A, kBinChunk = 0x004E4942;

inline std::size_t align4(std::size_t n) { return (n + 3) & ~std::size_t(3); }

// A BIN chunk (or .bin file) as byte ranges laid out back to back, each 4-byte aligned; nothing is copied.
struct BinLayout {
    struct Segment {
        std::size_t offset;
        const std::uint8_t* data;
        std::size_t size;
    };
    std::vector<Segment> segments;
    std::size_t size = 0;

    std::size_t place(const std::uint8_t* data, std::size_t n) {
        size = align4(size);
        segments.push_back({size, data, n});
        size += n;
        return segments.back().offset;
    }
    // `length` bytes given as runs at their places in them (Bytes::runs), zeros between.
    std::size_t place(const std::vector<Bytes::Run>& runs, std::size_t length) {
        const std::size_t start = align4(size);
        for (const Bytes::Run& r : runs) segments.push_back({start + r.at, r.data, r.size});
        size = start + length;
        return start;
    }
};

// The segments with zero bytes between them, then zeros up to paddedSize.
void writeSegments(std::ostream& out, const BinLayout& bin, std::size_t paddedSize);

// XXH3-64 of exactly the bytes writeSegments writes: what names a .gltf's buffer file.
std::uint64_t contentHash(const BinLayout& bin, std::size_t paddedSize);

// Header, JSON chunk padded with spaces, BIN chunk (when bin has bytes) padded with zeros.
// Throws std::length_error past the format's 4 GiB.
void writeGlb(std::ostream& out, const std::string& json, const BinLayout& bin);

}  // namespace retime
