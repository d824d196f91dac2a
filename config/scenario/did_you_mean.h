#pragma once
// "Did you mean": the nearest of a set of known names to a misspelt one, by edit distance,
// for the messages of the scenario loader (unknown keys and names) and the command lines
// (unknown commands, options and formation names). No YAML, no CLI library.

#include <cstddef>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace swarm {

/// The Levenshtein distance: the fewest single-character insertions, deletions and
/// substitutions that turn `a` into `b`.
std::size_t EditDistance(std::string_view a, std::string_view b);

/// The candidate nearest to `word`, if it is near enough to be a misspelling of it: at most
/// 2/5 of the longer name's characters edited (rounded down: "-x" is no "-n"), so "reshap" finds
/// "reshape" and "pentagon" finds "hexagon", but "square" finds nothing among the formation names.
/// Ties go to the first candidate; an exact match is no suggestion (nullopt).
std::optional<std::string> NearestName(std::string_view word,
                                       const std::vector<std::string>& candidates);

/// "; did you mean 'NAME'?" for NearestName, else "".
std::string DidYouMean(std::string_view word, const std::vector<std::string>& candidates);

/// The names joined with ", " (for "known: a, b, c").
std::string JoinNames(const std::vector<std::string>& names);

}  // namespace swarm
