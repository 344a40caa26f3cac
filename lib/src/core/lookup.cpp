#include "core/lookup.hpp"

#include <algorithm>
#include <cctype>
#include <unordered_map>

#include "retime/error.hpp"
#include "retime/impl/suggest.hpp"

namespace retime {

namespace {

char folded(char c) { return char(std::tolower(static_cast<unsigned char>(c))); }

bool startsFolded(const std::string& s, const std::string& prefix) {
    if (prefix.size() > s.size()) return false;
    for (std::size_t i = 0; i < prefix.size(); ++i)
        if (folded(s[i]) != folded(prefix[i])) return false;
    return true;
}

// How many entries have each name: counted once, as files can have thousands of nodes.
std::unordered_map<std::string, std::size_t> nameCounts(const std::vector<std::string>& names) {
    std::unordered_map<std::string, std::size_t> counts;
    for (const std::string& n : names) ++counts[n];
    return counts;
}

// The index `text` spells, when it spells one the way findEntry reads indices; "0" but not "00" or
// "+1", so that each index has one spelling and a name like "007" is never taken for 7.
std::optional<std::size_t> plainIndex(const std::string& text) {
    if (text.empty() || text.size() > 19 || (text.size() > 1 && text[0] == '0')) return std::nullopt;
    std::size_t v = 0;
    for (char c : text) {
        if (c < '0' || c > '9') return std::nullopt;
        v = v * 10 + std::size_t(c - '0');
    }
    return v;
}

// A name as a message quotes it: long ones cut (at a UTF-8 character boundary) so the line stays short, and
// its backticks made literal (literalText), cut first so that the cut cannot split a doubled one.
std::string quoted(const std::string& name) {
    constexpr std::size_t kLongest = 40;
    if (name.size() <= kLongest) return "'" + literalText(name) + "'";
    std::size_t cut = kLongest;
    while (cut > 0 && (static_cast<unsigned char>(name[cut]) & 0xC0) == 0x80) --cut;
    return "'" + literalText(name.substr(0, cut)) + "...'";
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

std::optional<std::size_t> findEntry(const std::string& text, const std::vector<std::string>& names) {
    // An entry without a name is not called "": it has no name to be reached by.
    auto named = text.empty() ? names.end() : std::find(names.begin(), names.end(), text);
    if (named != names.end() && std::find(named + 1, names.end(), text) == names.end())
        return std::size_t(named - names.begin());
    const std::optional<std::size_t> index = plainIndex(text);
    if (index && *index < names.size()) return index;
    return std::nullopt;
}

std::string describeEntry(std::size_t index, const std::string& name) {
    return std::to_string(index) + (name.empty() ? "" : " " + quoted(name));
}

std::string entryLabel(const std::string& kind, std::size_t index, const std::string& name) {
    return kind + " " + describeEntry(index, name);
}

std::string listEntries(const std::vector<std::string>& names) {
    constexpr std::size_t kListed = 20;
    std::string list;
    for (std::size_t i = 0; i < names.size() && i < kListed; ++i) list += (i ? ", " : "") + describeEntry(i, names[i]);
    if (names.size() > kListed) list += ", and " + std::to_string(names.size() - kListed) + " more";
    return list;
}

std::string noSuchEntry(const std::string& kind, const std::string& text, const std::vector<std::string>& names) {
    const std::string has = " (the file has " + (names.empty() ? "no " + kind + "s" : listEntries(names)) + ")";
    const auto counts = nameCounts(names);
    if (!text.empty() && counts.count(text) && counts.at(text) > 1) {
        std::string which;
        for (std::size_t i = 0, seen = 0; i < names.size(); ++i)
            if (names[i] == text) which += (seen++ ? ", " : "") + std::to_string(i);
        return kind + " name " + quoted(text) + " is not unique (" + kind + "s " + which +
               " have it): give the number of the one meant" + has;
    }
    // Suggested from the names findEntry would take: a shared one would only fail again.
    std::vector<std::string> unique;
    for (const std::string& n : names)
        if (!n.empty() && counts.at(n) == 1) unique.push_back(n);
    return "no " + kind + " named or numbered '" + literalText(text) + "'" + didYouMean(text, unique) + has;
}

std::size_t lookupEntry(const std::string& kind, const std::string& text, const std::vector<std::string>& names,
                        const std::string& file) {
    if (auto i = findEntry(text, names)) return *i;
    throw Error(ExitCode::Usage, file, noSuchEntry(kind, text, names));
}

std::vector<std::string> entryLabels(const std::vector<std::string>& names) {
    const auto counts = nameCounts(names);
    std::vector<std::string> out(names.size());
    for (std::size_t i = 0; i < names.size(); ++i) {
        if (!names[i].empty() && counts.at(names[i]) == 1) {
            out[i] = names[i];
            continue;
        }
        // The index, unless another entry is named exactly that: findEntry reads a name first.
        const std::string index = std::to_string(i);
        const auto other = counts.find(index);
        if (other == counts.end() || other->second != 1) out[i] = index;
    }
    return out;
}

}  // namespace retime
