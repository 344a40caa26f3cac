#include "retime/format.hpp"

#include "core/utf8.hpp"

namespace retime {

namespace {

// Characters a terminal or a log viewer acts on instead of showing: C0 and C1 controls and DEL (cursor
// moves, colours, OSC titles and hyperlinks, bells, CR and LF that start a line a name could forge), the
// Unicode line and paragraph separators, and the bidi embeddings, overrides and isolates that reorder
// the rest of the line as it is displayed.
bool actedOn(char32_t cp) {
    return cp < 0x20 || (cp >= 0x7F && cp <= 0x9F) || cp == 0x2028 || cp == 0x2029 || (cp >= 0x202A && cp <= 0x202E) ||
           (cp >= 0x2066 && cp <= 0x2069);
}

void appendHex(std::string& out, unsigned v, int digits) {
    static const char kHex[] = "0123456789abcdef";
    for (int d = digits - 1; d >= 0; --d) out += kHex[(v >> (4 * d)) & 15];
}

}  // namespace

std::string escapeForTerminal(std::string_view text) {
    std::string out;
    out.reserve(text.size());
    for (std::size_t i = 0; i < text.size();) {
        char32_t cp = 0;
        const std::size_t n = utf8At(text, i, &cp);
        if (n == 0) {
            out += "\\x";
            appendHex(out, static_cast<unsigned char>(text[i]), 2);
            ++i;
            continue;
        }
        if (cp == '\\') out += "\\\\";
        else if (cp < 0x80 && actedOn(cp)) out += "\\x", appendHex(out, unsigned(cp), 2);
        else if (actedOn(cp)) out += "\\u{", appendHex(out, unsigned(cp), 4), out += '}';
        else out.append(text, i, n);
        i += n;
    }
    return out;
}

}  // namespace retime
