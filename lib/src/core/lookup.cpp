#include "core/lookup.hpp"

#include <algorithm>
#include <cctype>
#include <unordered_map>

#include "retime/error.hpp"
#include "retime/format.hpp"

namespace retime {

namespace {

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
