#pragma once
// Child processes, the one place kerf starts them: the Python figure scripts (runProcess),
// the cases of a sweep (startProcess + reapFinished) and the tests' `kerf` runs. No shell
// is involved: arguments reach the child exactly as given.
#include <signal.h>
#include <sys/types.h>

#include <filesystem>
#include <string>
#include <vector>

namespace kerf::platform {

/// Installs `handler` for SIGINT and SIGTERM while it lives and puts the handlers that were
/// there before back when it ends (a program may run more than one run or sweep in its
/// process: the Python module does). The caller resets its own flag before.
class SignalScope {
 public:
  explicit SignalScope(void (*handler)(int));
  ~SignalScope();
  SignalScope(const SignalScope&) = delete;
  SignalScope& operator=(const SignalScope&) = delete;

 private:
  struct sigaction previousInt_ {};
  struct sigaction previousTerm_ {};
};

/// Where a child's stdout and stderr go.
struct ChildOutput {
  std::filesystem::path log;  // non-empty: both appended to this file (created if missing)
  int outFd = -1;             // else these descriptors where >= 0, else inherited
  int errFd = -1;
  /// >= 0: a descriptor handed on to the child as descriptor kPassedFd (the others it does
  /// not get: kerf opens its files close-on-exec), e.g. a run directory's lock.
  int passFd = -1;
  /// "NAME=VALUE" entries added to the child's environment.
  std::vector<std::string> env;
};
/// The number the child sees ChildOutput::passFd as.
inline constexpr int kPassedFd = 3;

/// Starts `argv` (argv[0] a path, or a name looked up on PATH) without waiting; `program`,
/// when given, is the file executed instead of argv[0] (argv[0] is still what the child
/// sees). Throws std::runtime_error naming the program and the system error when it
/// cannot be started.
pid_t startProcess(const std::vector<std::string>& argv, const ChildOutput& output = {},
                   const std::filesystem::path& program = {});

/// The exit code a wait status stands for: the child's exit status, or 128 + the signal
/// that ended it (as a shell reports it).
int exitCodeOf(int waitStatus);

/// Waits for `pid` (through EINTR) and returns exitCodeOf its status; -1 when waitpid fails.
int waitProcess(pid_t pid);

/// A child of this process that has ended, without blocking: its pid and exit code, or
/// pid 0 when none has ended (or there are no children).
struct Finished {
  pid_t pid = 0;
  int exitCode = 0;
};
Finished reapFinished();

/// Result of a child process: its exit code (-1 when it could not be run; 128 + signal
/// when killed) and what it wrote to stdout and stderr.
struct ProcessResult {
  int exitCode = -1;
  std::string out;
  std::string err;
};
/// Runs argv (argv[0] looked up on PATH) to its end, capturing stdout and stderr.
ProcessResult runProcess(const std::vector<std::string>& argv);

}  // namespace kerf::platform
