// Text helpers of the config code: names close to a typo, TOML strings and numbers.
#include <fmt/format.h>
#include <toml++/toml.h>

#include <algorithm>
#include <cctype>
#include <sstream>
#include <utility>

#include "kerf/config/registry.hpp"

namespace kerf::config::detail {
namespace {
std::size_t editDistance(std::string_view a, std::string_view b) {
  std::vector<std::size_t> prev(b.size() + 1), cur(b.size() + 1);
  for (std::size_t j = 0; j <= b.size(); ++j) prev[j] = j;
  for (std::size_t i = 1; i <= a.size(); ++i) {
    cur[0] = i;
    for (std::size_t j = 1; j <= b.size(); ++j) {
      const std::size_t sub = prev[j - 1] + (a[i - 1] == b[j - 1] ? 0 : 1);
      cur[j] = std::min({prev[j] + 1, cur[j - 1] + 1, sub});
    }
    std::swap(prev, cur);
  }
  return prev[b.size()];
}
}  // namespace

std::string lower(std::string_view s) {
  std::string out(s);
  for (auto& ch : out) ch = static_cast<char>(std::tolower(static_cast<unsigned char>(ch)));
  return out;
}

/// Closest of `candidates` (case-insensitive edit distance; a candidate that extends the
/// typed name, as "wire.speed" -> "wire.speed_m_s" when the unit was left off, counts as
/// closest). "" when nothing is within about a third of the name.
std::string closest(std::string_view typed, const std::vector<std::string>& candidates) {
  const std::string t = lower(typed);
  std::string best;
  std::size_t bestDist = std::numeric_limits<std::size_t>::max();
  for (const auto& c : candidates) {
    const std::string lc = lower(c);
    // Doubled distances, so that an extension (distance 1/2) beats an equal edit distance.
    std::size_t d = 2 * editDistance(t, lc);
    if (t.size() >= 3 && lc.rfind(t, 0) == 0) d = std::min<std::size_t>(d, 1);
    if (d < bestDist) bestDist = d, best = c;
  }
  // A name of one or two letters is too short to guess from: only an exact match.
  const std::size_t limit = t.size() < 3 ? 0 : 2 * std::max<std::size_t>(2, t.size() / 3);
  return bestDist <= limit ? best : std::string{};
}

std::string joined(const std::vector<std::string>& v, std::string_view sep) {
  return fmt::format("{}", fmt::join(v, sep));
}

/// TOML basic string with escapes: toml++'s formatter with no literal, multi-line or
/// real-tab strings, so every string is a basic string ("..."), UTF-8 kept as it is and
/// control characters escaped (\n, \t, \u001F, ...).
std::string tomlString(std::string_view s) {
  std::ostringstream out;
  out << toml::toml_formatter{toml::value<std::string>{std::string(s)},
                              toml::format_flags::allow_unicode_strings};
  return std::move(out).str();
}

/// Shortest text that reads back as the same double ("0.3", "2e-06", "10").
std::string numberText(double v) {
  return fmt::format("{}", v);
}

/// The same, but always a TOML float ("10.0", not "10").
std::string tomlFloat(double v) {
  std::string s = numberText(v);
  if (s.find_first_of(".eEni") == std::string::npos) s += ".0";  // n, i: nan, inf
  return s;
}

std::string listText(const std::vector<std::string>& v) {
  std::vector<std::string> q;
  for (const auto& s : v) q.push_back(tomlString(s));
  std::string out = "[";  // appended piecewise: GCC 12 warns (-Wrestrict) on "[" + s + "]"
  out += joined(q);
  out += ']';
  return out;
}

}  // namespace kerf::config::detail
