#pragma once
// "Did you mean ...?" for mistyped commands and options: the closest known word by edit distance.
#include <algorithm>
#include <string>
#include <vector>

namespace cli {

inline std::size_t editDistance(const std::string& a, const std::string& b) {
    std::vector<std::size_t> row(b.size() + 1);
    for (std::size_t j = 0; j <= b.size(); ++j) row[j] = j;
    for (std::size_t i = 1; i <= a.size(); ++i) {
        std::size_t diagonal = row[0];
        row[0] = i;
        for (std::size_t j = 1; j <= b.size(); ++j) {
            const std::size_t above = row[j];
            row[j] = std::min({row[j] + 1, row[j - 1] + 1, diagonal + (a[i - 1] == b[j - 1] ? 0 : 1)});
            diagonal = above;
        }
    }
    return row[b.size()];
}

// The closest of `known` to `word` when it is close enough to be a typo (or a prefix), else "".
inline std::string closest(const std::string& word, const std::vector<std::string>& known) {
    // "-v" for "--version": a one-letter option names the long one it starts.
    if (word.size() == 2 && word[0] == '-' && word[1] != '-')
        for (const std::string& k : known)
            if (k.size() > 3 && k.compare(0, 3, std::string("--") + word[1]) == 0) return k;
    std::string best;
    std::size_t bestDistance = std::max<std::size_t>(2, word.size() / 3) + 1;
    for (const std::string& k : known) {
        if (k.size() > word.size() + 1 && k.compare(0, word.size(), word) == 0 && word.size() >= 3) return k;
        const std::size_t d = editDistance(word, k);
        if (d < bestDistance) bestDistance = d, best = k;
    }
    return best;
}

inline std::string didYouMean(const std::string& word, const std::vector<std::string>& known) {
    const std::string c = closest(word, known);
    return c.empty() ? "" : "; did you mean '" + c + "'?";
}

}  // namespace cli
