/// \file
/// The name of a list closest to a mistyped one, for "did you mean" in messages.
#pragma once

#include <algorithm>
#include <numeric>
#include <string>
#include <vector>

namespace flexlink::tools {

/// Optimal string alignment distance (Levenshtein with adjacent transpositions) of a and b.
inline std::size_t editDistance(const std::string& a, const std::string& b) {
  const std::size_t n = a.size(), m = b.size();
  std::vector<std::size_t> prev2(m + 1), prev(m + 1), row(m + 1);
  std::iota(prev.begin(), prev.end(), std::size_t{0});
  for (std::size_t i = 1; i <= n; ++i) {
    row[0] = i;
    for (std::size_t j = 1; j <= m; ++j) {
      const std::size_t cost = a[i - 1] == b[j - 1] ? 0 : 1;
      row[j] = std::min({prev[j] + 1, row[j - 1] + 1, prev[j - 1] + cost});
      if (i > 1 && j > 1 && a[i - 1] == b[j - 2] && a[i - 2] == b[j - 1])
        row[j] = std::min(row[j], prev2[j - 2] + 1);
    }
    prev2.swap(prev);
    prev.swap(row);
  }
  return prev[m];
}

/// "; did you mean 'NAME'?" for the candidate nearest to `word`, when it is within a third of
/// the word's length (at least one edit, at most three); "" when none is that close.
template <class Names>
std::string didYouMean(const std::string& word, const Names& candidates) {
  if (word.size() > 64) return "";
  const std::size_t limit = std::clamp<std::size_t>(word.size() / 3, 1, 3);
  std::string best;
  std::size_t bestDistance = limit + 1;
  for (const std::string& c : candidates) {
    const std::size_t d = editDistance(word, c);
    if (d < bestDistance) {
      best = c;
      bestDistance = d;
    }
  }
  return best.empty() ? "" : "; did you mean '" + best + "'?";
}

}  // namespace flexlink::tools
