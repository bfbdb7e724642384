#pragma once
// Range checks of command-line options with readable messages:
// CLI11's NonNegativeNumber printed its upper bound, DBL_MAX, with all 309 digits, and
// PositiveNumber said "--jobs: Value 0 not in range 0 to ...".
#include <CLI/CLI.hpp>
#include <charconv>
#include <sstream>
#include <string>

namespace kerf::app {

/// A CLI11 check that an integer option lies in [lo, hi], with a readable message
/// ("--jobs: 0 is out of range; allowed: an integer from 1 to 4096").
inline CLI::Validator integerIn(long long lo, long long hi) {
  const std::string allowed = "an integer from " + std::to_string(lo) + " to " + std::to_string(hi);
  return CLI::Validator(
      [lo, hi, allowed](std::string& text) -> std::string {
        long long v = 0;
        const char* end = text.data() + text.size();
        const auto [ptr, ec] = std::from_chars(text.data(), end, v);
        // "abc", " 0", "0x1", "1e0": no integer at all, which is not a range problem.
        if (text.empty() || (ec != std::errc{} && ec != std::errc::result_out_of_range) ||
            ptr != end)
          return "'" + text +
                 "' is not an integer (decimal digits, an optional '-'); allowed: " + allowed;
        if (ec != std::errc{} || v < lo || v > hi)
          return text + " is out of range; allowed: " + allowed;
        return {};
      },
      "INT in [" + std::to_string(lo) + ".." + std::to_string(hi) + "]");
}
/// A CLI11 check that a number lies in (lo, hi] (`loOpen`) or [lo, hi], readably.
inline CLI::Validator numberIn(double lo, double hi, bool loOpen) {
  std::ostringstream limits;  // shortest form: "0", "10", "1e+12"
  limits << (loOpen ? "a number > " : "a number >= ") << lo << " and <= " << hi;
  const std::string allowed = limits.str();
  return CLI::Validator(
      [lo, hi, loOpen, allowed](std::string& text) -> std::string {
        double v = 0;
        const char* end = text.data() + text.size();
        const auto [ptr, ec] = std::from_chars(text.data(), end, v);
        if (text.empty() || ec != std::errc{} || ptr != end || !(loOpen ? v > lo : v >= lo) ||
            !(v <= hi))
          return text + " is out of range; allowed: " + allowed;
        return {};
      },
      "NUMBER");
}
/// The most OpenMP threads or parallel jobs an option accepts (far above any machine).
inline constexpr long long kMaxThreads = 4096;

}  // namespace kerf::app
