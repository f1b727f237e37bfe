#pragma once
// "Did you mean ...?" for a misspelled key or command: the candidate with the smallest edit
// distance (Levenshtein: insertions, deletions, substitutions), if it is close enough to be a
// typo (at most 2 edits, or a third of the name's length for long names).
#include <optional>
#include <string>
#include <vector>

namespace vine::io {

std::size_t editDistance(const std::string& a, const std::string& b);

std::optional<std::string> closestName(const std::string& name, const std::vector<std::string>& candidates);

/// " (did you mean 'X'?)" or "" when nothing is close.
std::string didYouMean(const std::string& name, const std::vector<std::string>& candidates);

}  // namespace vine::io
