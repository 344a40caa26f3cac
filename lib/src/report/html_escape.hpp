#pragma once
// Text from a file (names, paths, messages) as it may stand in HTML or SVG, inside elements and inside
// attribute values quoted either way: what plot, the report page and the preview page all write.
#include <string>

#include "core/utf8.hpp"

namespace retime {

// The characters XML 1.0 allows (its Char production): an SVG or XHTML reader refuses a document holding
// any other, even as a character reference, so those are replaced rather than escaped.
inline bool allowedInXml(char32_t cp) {
    return cp == 0x9 || cp == 0xA || cp == 0xD || (cp >= 0x20 && cp <= 0xD7FF) || (cp >= 0xE000 && cp <= 0xFFFD) ||
           (cp >= 0x10000 && cp <= 0x10FFFF);
}

// Markup characters become entities; a character XML forbids (C0 controls other than TAB, LF and CR,
// U+FFFE, U+FFFF) and each byte that is not part of valid UTF-8 (a lone surrogate among them) becomes
// U+FFFD, the replacement character, so that every page and plot is well-formed whatever the names hold.
inline std::string escapeHtml(const std::string& s) {
    static const char kReplacement[] = "\xEF\xBF\xBD";
    std::string o;
    o.reserve(s.size());
    for (std::size_t i = 0; i < s.size();) {
        char32_t cp = 0;
        const std::size_t n = utf8At(s, i, &cp);
        if (n == 0 || !allowedInXml(cp)) {
            o += kReplacement;
            i += n ? n : 1;
            continue;
        }
        switch (cp) {
            case '&': o += "&amp;"; break;
            case '<': o += "&lt;"; break;
            case '>': o += "&gt;"; break;
            case '"': o += "&quot;"; break;
            case '\'': o += "&#39;"; break;
            default: o.append(s, i, n);
        }
        i += n;
    }
    return o;
}

}  // namespace retime
