#pragma once
// The text of messages and summaries: numbers as short as they can be while keeping `significant` digits
// ("1.5", not "1.500000"; "0.000123"; "2.5e+07"), names from a file escaped for a terminal, and "Did you
// mean ...?": the one rule for which known word a mistyped one was meant to be, shared by the library's
// lookups of animations and nodes and by the command line's commands and options.
#include <cstdio>
#include <string>
#include <string_view>
#include <vector>

namespace retime {

inline std::string formatNumber(double v, int significant = 6) {
    char b[40];
    std::snprintf(b, sizeof b, "%.*g", significant, v);
    return b;
}

// Byte counts for people: "812 B", "41 KB", "5.64 MB" (powers of 1024).
inline std::string formatBytes(double bytes) {
    if (bytes < 1024) return formatNumber(bytes, 4) + " B";
    if (bytes < 1024.0 * 1024.0) return formatNumber(bytes / 1024.0, 3) + " KB";
    return formatNumber(bytes / (1024.0 * 1024.0), 3) + " MB";
}

// Text from a file (a name, a URI, a path, a message quoting them) as it may stand in a line on a terminal
// or in a log: characters a terminal would act on instead of showing, which could recolour, retitle,
// erase or forge lines, are written as escapes. A byte that is not part of valid UTF-8 and a C0 control
// or DEL become "\xNN" (ESC is "\x1b", LF "\x0a"); a C1 control, U+2028/U+2029 and the bidi
// overrides and isolates (U+202A..U+202E, U+2066..U+2069) become "\u{NNNN}"; a backslash is doubled, so
// that an escape can always be told from the same characters spelled out in a name. The result holds no line break.
// JSON output needs none of this: its strings escape themselves.
std::string escapeForTerminal(std::string_view text);

// The edit distance (insertions, deletions, substitutions and swaps of neighbours, each 1) between a
// and b, ignoring ASCII case: "WAVE" is "wave", "idel" is one swap from "idle".
std::size_t typoDistance(const std::string& a, const std::string& b);

// The one of `known` that `word` most likely stands for, or "" when none is close enough to be a typo:
// for a one-letter option ("-v") the long one it starts ("--version"); for a word of three or more
// characters a longer known one it starts; else the nearest within a third of the word's length (at
// least 2) and less than half the longer one's, so that short words do not "suggest" unrelated ones.
// Ties go to the earlier known word.
std::string closestName(const std::string& word, const std::vector<std::string>& known);

// "; did you mean 'walk'?" for closestName, or "".
std::string didYouMean(const std::string& word, const std::vector<std::string>& known);

}  // namespace retime
