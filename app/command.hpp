#pragma once
// The kerf command line: each command lives in its own app/cmd_<name>.cpp and registers
// itself with KERF_REGISTER_COMMAND, so main.cpp never changes when one is added.
#include <CLI/CLI.hpp>
#include <stdexcept>
#include <string>

#include "kerf/platform/exit_codes.hpp"

namespace kerf::app {

/// Exit codes shared by every command: kOk, kFailed, kBadInput, kInterrupted.
using platform::ExitCode;
using enum platform::ExitCode;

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
