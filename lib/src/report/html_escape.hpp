#pragma once
// Text from a file (names, paths, messages) as it may stand in HTML or SVG, inside elements and inside
// attribute values quoted either way: what plot, the report page and the preview page all write.
#include <string>

namespace retime {

inline std::string escapeHtml(const std::string& s) {
    std::string o;
    o.reserve(s.size());
    for (char c : s) {
        switch (c) {
            case '&': o += "&amp;"; break;
            case '<': o += "&lt;"; break;
            case '>': o += "&gt;"; break;
            case '"': o += "&quot;"; break;
            case '\'': o += "&#39;"; break;
            default: o += c;
        }
    }
    return o;
}

}  // namespace retime
