#pragma once
// Internal: the one answer to "which animation (or node) does this text mean", for every option and
// table column that takes a name or an index, and the one way a message says what a file has instead.
#include <cstddef>
#include <optional>
#include <string>
#include <vector>

namespace retime {

// The entry of `names` that `text` picks: the one entry called exactly `text`; else `text` as a plain
// decimal index in range ("0", "12": no sign, no leading zero, no spaces). A name that several entries
// share picks none of them by that name (which one was meant is a guess), so such entries are reached by
// their index; an index is never read as a name's typo.
std::optional<std::size_t> findEntry(const std::string& text, const std::vector<std::string>& names);

// Why findEntry found nothing, as one line: "no animation named or numbered 'WAVE'; did you mean
// 'wave'? (the file has 0 'idle', 1 'wave')", or for a shared name that it is not unique and which
// entries have it. `kind` is the singular noun ("animation", "node").
std::string noSuchEntry(const std::string& kind, const std::string& text, const std::vector<std::string>& names);

// findEntry's entry, else Error(Usage, file, noSuchEntry(...)): for options a person typed.
std::size_t lookupEntry(const std::string& kind, const std::string& text, const std::vector<std::string>& names,
                        const std::string& file = "");

// The text that stands for each entry where one must be written for findEntry to read back (a table's
// animation and node columns): the name when it is not empty and no other entry has it, else the index;
// "" for the rare entry no text reads back as, an unnamed entry 3 beside an entry named "3".
std::vector<std::string> entryLabels(const std::vector<std::string>& names);

// An entry as messages list it: "0 'idle'", or "3" when it has no name.
std::string describeEntry(std::size_t index, const std::string& name);

// The one way a message names an animation, node, skin or mesh: "animation 0 'idle'", "node 3" when it has no
// name; the name cut at 40 characters (describeEntry), so that a crafted name cannot stretch the line.
std::string entryLabel(const std::string& kind, std::size_t index, const std::string& name);

// The entries as messages list them, "0 'idle', 1 'walk'": the first 20, each name cut at 40
// characters, then how many more there are, so that a file with thousands of nodes still gets a line
// a person can read.
std::string listEntries(const std::vector<std::string>& names);

}  // namespace retime
