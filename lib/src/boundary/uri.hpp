#pragma once
// URI helpers for relative glTF references and data: URIs (internal).
#include <cctype>
#include <cstdint>
#include <cstring>
#include <string>
#include <string_view>
#include <vector>

#include "boundary/base64.hpp"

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
    auto hex = [](char c) {
        return c >= '0' && c <= '9'   ? c - '0'
               : c >= 'a' && c <= 'f' ? c - 'a' + 10
               : c >= 'A' && c <= 'F' ? c - 'A' + 10
                                      : -1;
    };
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
    const std::string meta = uri.substr(5, comma - 5);
    // a view: a buffer's URI can be hundreds of megabytes, not to be copied before it is decoded
    const std::string_view data = std::string_view(uri).substr(comma + 1);
    out->clear();
    if (meta.size() < 7 || meta.compare(meta.size() - 7, 7, ";base64") != 0) {
        std::string text = decodeUri(std::string(data));
        out->assign(text.begin(), text.end());
        return true;
    }
    return decodeBase64(data, out);
}

}  // namespace retime
