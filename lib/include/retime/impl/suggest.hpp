#pragma once
// "Did you mean ...?": the one rule for which known word a mistyped one was meant to be, shared by the
// library's lookups of animations and nodes and by the command line's commands and options.
#include <string>
#include <vector>

namespace retime {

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
