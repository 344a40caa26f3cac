#pragma once
// URI helpers for relative glTF references (internal).
#include <cctype>
#include <cstdint>
#include <cstring>
#include <string>
#include <vector>

namespace retime {

inline bool isDataUri(const std::string& uri) { return uri.rfind("data:", 0) == 0; }

// Percent-encoding of a path string into a relative URI reference (unreserved and sub-delimiter
// characters, '/', ':' and '@' stay as they are).
inline std::string encodeUri(const std::string& s) {
    static const char* hex = "0123456789ABCDEF";
    std::string out;
    for (unsigned char c : s) {
        if (std::isalnum(c) || std::strchr("-._~/!$&'()*+,;=:@", c)) out += char(c);
        else out += '%', out += hex[c >> 4], out += hex[c & 15];
    }
    return out;
}

// Percent-decoding of a relative URI reference into a path string.
inline std::string decodeUri(const std::string& uri) {
    std::string out;
    out.reserve(uri.size());
    auto hex = [](char c) { return c >= '0' && c <= '9' ? c - '0' : c >= 'a' && c <= 'f' ? c - 'a' + 10 : c >= 'A' && c <= 'F' ? c - 'A' + 10 : -1; };
    for (std::size_t i = 0; i < uri.size(); ++i) {
        if (uri[i] == '%' && i + 2 < uri.size() && hex(uri[i + 1]) >= 0 && hex(uri[i + 2]) >= 0) {
            out += char(hex(uri[i + 1]) * 16 + hex(uri[i + 2]));
            i += 2;
        } else {
            out += uri[i];
        }
    }
    return out;
}

// data:[<media type>][;base64],<data>. False when malformed.
inline bool decodeDataUri(const std::string& uri, std::vector<std::uint8_t>* out) {
    auto comma = uri.find(',');
    if (uri.rfind("data:", 0) != 0 || comma == std::string::npos) return false;
    std::string meta = uri.substr(5, comma - 5), data = uri.substr(comma + 1);
    out->clear();
    if (meta.size() < 7 || meta.compare(meta.size() - 7, 7, ";base64") != 0) {
        std::string text = decodeUri(data);
        out->assign(text.begin(), text.end());
        return true;
    }
    auto value = [](char c) -> int {
        if (c >= 'A' && c <= 'Z') return c - 'A';
        if (c >= 'a' && c <= 'z') return c - 'a' + 26;
        if (c >= '0' && c <= '9') return c - '0' + 52;
        if (c == '+' || c == '-') return 62;
        if (c == '/' || c == '_') return 63;
        return -1;
    };
    out->reserve(data.size() / 4 * 3);
    std::uint32_t acc = 0;
    int bits = 0;
    for (char c : data) {
        if (c == '=') break;
        if (c == '\n' || c == '\r' || c == ' ') continue;
        int v = value(c);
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

inline std::string encodeBase64(const std::uint8_t* d, std::size_t n) {
    static const char* t = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
    std::string s;
    s.reserve((n + 2) / 3 * 4);
    for (std::size_t i = 0; i < n; i += 3) {
        const std::uint32_t v = std::uint32_t(d[i]) << 16 | (i + 1 < n ? std::uint32_t(d[i + 1]) << 8 : 0) | (i + 2 < n ? d[i + 2] : 0);
        s += t[v >> 18 & 63], s += t[v >> 12 & 63];
        s += i + 1 < n ? t[v >> 6 & 63] : '=';
        s += i + 2 < n ? t[v & 63] : '=';
    }
    return s;
}

}  // namespace retime
