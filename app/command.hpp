#pragma once
// The kerf command line: each command lives in its own app/cmd_<name>.cpp and registers
// itself with KERF_REGISTER_COMMAND, so main.cpp never changes when one is added.
#include <CLI/CLI.hpp>
#include <charconv>
#include <stdexcept>
#include <string>

namespace kerf::app {

/// Exit codes shared by every command (issue 5): 0 done, 1 the run failed,
/// 2 bad input, 130 interrupted after saving a checkpoint.
enum ExitCode : int { kOk = 0, kFailed = 1, kBadInput = 2, kInterrupted = 130 };

/// Thrown for bad user input; main prints it and exits with kBadInput.
struct BadInput : std::runtime_error {
  using std::runtime_error::runtime_error;
};

/// A CLI11 check that an integer option lies in [lo, hi], with a readable message
/// ("--jobs: 0 is out of range; allowed: an integer from 1 to 4096"): CLI11's own
/// NonNegativeNumber printed its upper bound, DBL_MAX, with all 309 digits.
inline CLI::Validator integerIn(long long lo, long long hi) {
  const std::string allowed = "an integer from " + std::to_string(lo) + " to " + std::to_string(hi);
  return CLI::Validator(
      [lo, hi, allowed](std::string& text) -> std::string {
        long long v = 0;
        const char* end = text.data() + text.size();
        const auto [ptr, ec] = std::from_chars(text.data(), end, v);
        if (text.empty() || ec != std::errc{} || ptr != end || v < lo || v > hi)
          return text + " is out of range; allowed: " + allowed;
        return {};
      },
      "INT in [" + std::to_string(lo) + ".." + std::to_string(hi) + "]");
}
/// A CLI11 check that a number lies in (lo, hi] (`loOpen`) or [lo, hi], readably.
inline CLI::Validator numberIn(double lo, double hi, bool loOpen) {
  const std::string allowed = (loOpen ? "a number > " : "a number >= ") +
                              CLI::detail::to_string(lo) + " and <= " + CLI::detail::to_string(hi);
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

/// A command adds its subcommand to `root`; its callback stores its exit code in `*code`.
using CommandSetup = void (*)(CLI::App& root, int* code);
bool registerCommand(int order, CommandSetup setup);

}  // namespace kerf::app

#define KERF_REGISTER_COMMAND(order, fn) \
  static const bool kerf_registered_##fn = ::kerf::app::registerCommand(order, &fn)
