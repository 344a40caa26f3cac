#pragma once
// Internal: base64 (RFC 4648), the one encoder and decoder for data: URIs the tool writes and reads, the
// preview page's embedded files, and the files tests and the sample generator build.
#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

namespace retime {

// The standard alphabet with '=' padding: what data: URIs in glTF files use.
inline std::string encodeBase64(const std::uint8_t* d, std::size_t n) {
    static const char* t = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
    std::string s;
    s.reserve((n + 2) / 3 * 4);
    for (std::size_t i = 0; i < n; i += 3) {
        const std::uint32_t v =
            std::uint32_t(d[i]) << 16 | (i + 1 < n ? std::uint32_t(d[i + 1]) << 8 : 0) | (i + 2 < n ? d[i + 2] : 0);
        s += t[v >> 18 & 63], s += t[v >> 12 & 63];
        s += i + 1 < n ? t[v >> 6 & 63] : '=';
        s += i + 2 < n ? t[v & 63] : '=';
    }
    return s;
}

inline std::string encodeBase64(const std::vector<std::uint8_t>& d) { return encodeBase64(d.data(), d.size()); }

// Decodes `text` into `out`, false at a character outside base64. Lenient the way files in the wild
// need: both the standard and the URL-safe alphabet, line breaks and spaces skipped (some exporters wrap
// long URIs), and the data ending at the first '=' whether or not the padding is complete.
inline bool decodeBase64(std::string_view text, std::vector<std::uint8_t>* out) {
    auto value = [](char c) -> int {
        if (c >= 'A' && c <= 'Z') return c - 'A';
        if (c >= 'a' && c <= 'z') return c - 'a' + 26;
        if (c >= '0' && c <= '9') return c - '0' + 52;
        if (c == '+' || c == '-') return 62;
        if (c == '/' || c == '_') return 63;
        return -1;
    };
    out->clear();
    out->reserve(text.size() / 4 * 3);
    std::uint32_t acc = 0;
    int bits = 0;
    for (char c : text) {
        if (c == '=') break;
        if (c == '\n' || c == '\r' || c == ' ') continue;
        const int v = value(c);
        if (v < 0) return false;
        acc = (acc << 6) | std::uint32_t(v);
        bits += 6;
        if (bits >= 8) {
            bits -= 8;
            out->push_back(std::uint8_t(acc >> bits));
        }
    }
    return true;
}

}  // namespace retime
