#pragma once
// Overflow-checked size arithmetic (internal). Every size, offset, count and stride read from a file
// goes through these before a pointer is formed or memory is reserved.
#include <cstdint>
#include <optional>

namespace retime {

inline std::optional<std::uint64_t> checkedAdd(std::uint64_t a, std::uint64_t b) {
    std::uint64_t r;
    if (__builtin_add_overflow(a, b, &r)) return std::nullopt;
    return r;
}

inline std::optional<std::uint64_t> checkedMul(std::uint64_t a, std::uint64_t b) {
    std::uint64_t r;
    if (__builtin_mul_overflow(a, b, &r)) return std::nullopt;
    return r;
}

// offset + stride * (count - 1) + elementSize: the end of `count` elements; nothing on overflow.
inline std::optional<std::uint64_t> elementsEnd(std::uint64_t offset, std::uint64_t count, std::uint64_t stride,
                                                std::uint64_t elementSize) {
    if (count == 0) return offset;
    auto span = checkedMul(stride, count - 1);
    if (!span) return std::nullopt;
    auto end = checkedAdd(offset, *span);
    if (!end) return std::nullopt;
    return checkedAdd(*end, elementSize);
}

}  // namespace retime
