#include "retime/format.hpp"

#include <algorithm>
#include <cctype>

#include "core/utf8.hpp"
#include "retime/error.hpp"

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

// --- did you mean ----------------------------------------------------------------------------------------

namespace {

char folded(char c) { return char(std::tolower(static_cast<unsigned char>(c))); }

bool startsFolded(const std::string& s, const std::string& prefix) {
    if (prefix.size() > s.size()) return false;
    for (std::size_t i = 0; i < prefix.size(); ++i)
        if (folded(s[i]) != folded(prefix[i])) return false;
    return true;
}

}  // namespace

std::size_t typoDistance(const std::string& a, const std::string& b) {
    // Optimal string alignment over three rows: a swap of neighbours looks two rows back.
    std::vector<std::size_t> before(b.size() + 1), previous(b.size() + 1), row(b.size() + 1);
    for (std::size_t j = 0; j <= b.size(); ++j) previous[j] = j;
    for (std::size_t i = 1; i <= a.size(); ++i) {
        row[0] = i;
        for (std::size_t j = 1; j <= b.size(); ++j) {
            const bool same = folded(a[i - 1]) == folded(b[j - 1]);
            row[j] = std::min({previous[j] + 1, row[j - 1] + 1, previous[j - 1] + (same ? 0 : 1)});
            if (i > 1 && j > 1 && folded(a[i - 1]) == folded(b[j - 2]) && folded(a[i - 2]) == folded(b[j - 1]))
                row[j] = std::min(row[j], before[j - 2] + 1);
        }
        std::swap(before, previous);
        std::swap(previous, row);
    }
    return previous[b.size()];
}

std::string closestName(const std::string& word, const std::vector<std::string>& known) {
    // "-v" for "--version": a one-letter option names the long one it starts.
    if (word.size() == 2 && word[0] == '-' && word[1] != '-')
        for (const std::string& k : known)
            if (k.size() > 3 && k.compare(0, 3, std::string("--") + word[1]) == 0) return k;
    // A prefix is how people abbreviate ("--rep" for "--repair"); too short a prefix starts everything.
    if (word.size() >= 3)
        for (const std::string& k : known)
            if (k.size() > word.size() + 1 && startsFolded(k, word)) return k;
    std::string best;
    std::size_t bestDistance = std::max<std::size_t>(2, word.size() / 3) + 1;
    for (const std::string& k : known) {
        const std::size_t d = typoDistance(word, k);
        if (d < bestDistance && 2 * d < std::max(word.size(), k.size())) bestDistance = d, best = k;
    }
    return best;
}

std::string didYouMean(const std::string& word, const std::vector<std::string>& known) {
    const std::string c = closestName(word, known);
    return c.empty() ? "" : "; did you mean '" + literalText(c) + "'?";
}

}  // namespace retime
