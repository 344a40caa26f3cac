#pragma once
// Internal: reading text from a file as UTF-8 one character at a time, for the escapes that make it safe
// where it is shown (a terminal, a log, XML).
#include <cstddef>
#include <string_view>

namespace retime {

// Length of the valid UTF-8 sequence at s[i] (0 when the bytes there are not one: a stray continuation
// byte, a cut or overlong sequence, a surrogate, a code point past U+10FFFF), and its code point.
inline std::size_t utf8At(std::string_view s, std::size_t i, char32_t* cp) {
    const auto u = [&](std::size_t k) { return static_cast<unsigned char>(s[k]); };
    const unsigned char c = u(i);
    if (c < 0x80) return *cp = c, 1;
    const std::size_t n = c >= 0xC2 && c <= 0xDF ? 2 : c >= 0xE0 && c <= 0xEF ? 3 : c >= 0xF0 && c <= 0xF4 ? 4 : 0;
    if (!n || i + n > s.size()) return 0;
    char32_t v = c & (n == 2 ? 0x1F : n == 3 ? 0x0F : 0x07);
    for (std::size_t k = 1; k < n; ++k) {
        if ((u(i + k) & 0xC0) != 0x80) return 0;
        v = v << 6 | (u(i + k) & 0x3F);
    }
    if ((n == 3 && (v < 0x800 || (v >= 0xD800 && v <= 0xDFFF))) || (n == 4 && (v < 0x10000 || v > 0x10FFFF))) return 0;
    return *cp = v, n;
}

}  // namespace retime
