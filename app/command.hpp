#pragma once
// The kerf command line: each command lives in its own app/cmd_<name>.cpp and registers
// itself with KERF_REGISTER_COMMAND, so main.cpp never changes when one is added.
#include <CLI/CLI.hpp>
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

/// A command adds its subcommand to `root`; its callback stores its exit code in `*code`.
using CommandSetup = void (*)(CLI::App& root, int* code);
bool registerCommand(int order, CommandSetup setup);

}  // namespace kerf::app

#define KERF_REGISTER_COMMAND(order, fn) \
  static const bool kerf_registered_##fn = ::kerf::app::registerCommand(order, &fn)
