#pragma once
// URI helpers for relative glTF references (internal).
#include <string>

namespace retime {

inline bool isDataUri(const std::string& uri) { return uri.rfind("data:", 0) == 0; }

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

}  // namespace retime
