#include "read/glb.hpp"

#include <algorithm>
#include <stdexcept>

#include "retime/boundary.hpp"

#define XXH_INLINE_ALL
#include <xxhash.h>

namespace retime {

static void put32(std::ostream& out, std::uint32_t v) {
    char b[4] = {char(v), char(v >> 8), char(v >> 16), char(v >> 24)};
    out.write(b, 4);
}

void writeSegments(std::ostream& out, const BinLayout& bin, std::size_t paddedSize) {
    static const char zeros[4] = {0, 0, 0, 0};
    if (auto* fd = dynamic_cast<FdStreamBuf*>(out.rdbuf())) {
        // A file: the segments (a buffer's pieces, thousands of them) go to the kernel as they lie.
        static const char gap[4096] = {};
        std::vector<FdStreamBuf::Run> runs;
        runs.reserve(2 * bin.segments.size() + 1);
        std::size_t at = 0;
        auto pad = [&](std::size_t n) {
            for (std::size_t k; n; n -= k) runs.push_back({gap, k = std::min(n, sizeof gap)});
        };
        for (const BinLayout::Segment& s : bin.segments) {
            if (s.offset > at) pad(s.offset - at);
            runs.push_back({s.data, s.size});
            at = s.offset + s.size;
        }
        if (paddedSize > at) pad(paddedSize - at);
        if (!fd->putRuns(runs)) out.setstate(std::ios::badbit);
        return;
    }
    std::size_t at = 0;
    for (const BinLayout::Segment& s : bin.segments) {
        if (s.offset > at) out.write(zeros, std::streamsize(s.offset - at));
        out.write(reinterpret_cast<const char*>(s.data), std::streamsize(s.size));
        at = s.offset + s.size;
    }
    if (paddedSize > at) out.write(zeros, std::streamsize(paddedSize - at));
}

std::uint64_t contentHash(const BinLayout& bin, std::size_t paddedSize) {
    static const char zeros[64] = {};
    XXH3_state_t state;
    XXH3_64bits_reset(&state);
    auto pad = [&](std::size_t n) {
        for (std::size_t k; n; n -= k) XXH3_64bits_update(&state, zeros, k = std::min(n, sizeof zeros));
    };
    std::size_t at = 0;
    for (const BinLayout::Segment& s : bin.segments) {
        if (s.offset > at) pad(s.offset - at);
        XXH3_64bits_update(&state, s.data, s.size);
        at = s.offset + s.size;
    }
    if (paddedSize > at) pad(paddedSize - at);
    return XXH3_64bits_digest(&state);
}

void writeGlb(std::ostream& out, const std::string& json, const BinLayout& bin) {
    std::size_t jsonLen = align4(json.size()), binLen = align4(bin.size);
    std::size_t total = 12 + 8 + jsonLen + (bin.size ? 8 + binLen : 0);
    if (total > 0xFFFFFFFFu) throw std::length_error("output exceeds the 4 GiB GLB limit");
    put32(out, kGlbMagic), put32(out, 2), put32(out, std::uint32_t(total));
    put32(out, std::uint32_t(jsonLen)), put32(out, kJsonChunk);
    out << json << std::string(jsonLen - json.size(), ' ');
    if (bin.size) {
        put32(out, std::uint32_t(binLen)), put32(out, kBinChunk);
        writeSegments(out, bin, binLen);
    }
}

}  // namespace retime
