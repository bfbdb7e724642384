#include "kerf/platform/child_process.hpp"

#include <fcntl.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <stdexcept>
#include <string_view>

extern char** environ;

namespace kerf::platform {

SignalScope::SignalScope(void (*handler)(int)) {
  struct sigaction action {};
  action.sa_handler = handler;
  sigemptyset(&action.sa_mask);
  sigaction(SIGINT, &action, &previousInt_);
  sigaction(SIGTERM, &action, &previousTerm_);
}

SignalScope::~SignalScope() {
  sigaction(SIGINT, &previousInt_, nullptr);
  sigaction(SIGTERM, &previousTerm_, nullptr);
}

namespace {

// A temporary file that is removed when it goes out of scope.
struct TempFile {
  std::string path;
  int fd = -1;
  TempFile() {
    path = (std::filesystem::temp_directory_path() / "kerf-proc-XXXXXX").string();
    fd = ::mkostemp(path.data(), O_CLOEXEC);  // the child gets only the dup2 copies
    if (fd < 0)
      throw std::runtime_error(std::string("cannot create a temporary file: ") +
                               std::strerror(errno));
    // Unlinked at once, used through its descriptor: nothing stays in /tmp however this
    // process ends (a kill -9 while a child runs would leave kerf-proc-* behind).
    ::unlink(path.c_str());
  }
  ~TempFile() {
    if (fd >= 0) ::close(fd);
  }
  TempFile(const TempFile&) = delete;
  TempFile& operator=(const TempFile&) = delete;
  std::string contents() const {
    std::string s;
    char buf[4096];
    ::lseek(fd, 0, SEEK_SET);
    for (;;) {
      const ssize_t n = ::read(fd, buf, sizeof buf);
      if (n < 0 && errno == EINTR) continue;
      if (n <= 0) break;
      s.append(buf, static_cast<std::size_t>(n));
    }
    return s;
  }
};

// posix_spawn's file actions, destroyed on every path out.
struct FileActions {
  posix_spawn_file_actions_t a;
  FileActions() { posix_spawn_file_actions_init(&a); }
  ~FileActions() { posix_spawn_file_actions_destroy(&a); }
  FileActions(const FileActions&) = delete;
  FileActions& operator=(const FileActions&) = delete;
};

}  // namespace

pid_t startProcess(const std::vector<std::string>& argv, const ChildOutput& output,
                   const std::filesystem::path& program) {
  if (argv.empty()) throw std::runtime_error("startProcess: no program given");
  FileActions actions;
  if (!output.log.empty()) {
    posix_spawn_file_actions_addopen(&actions.a, STDOUT_FILENO, output.log.c_str(),
                                     O_WRONLY | O_CREAT | O_APPEND, 0644);
    posix_spawn_file_actions_adddup2(&actions.a, STDOUT_FILENO, STDERR_FILENO);
  } else {
    if (output.outFd >= 0)
      posix_spawn_file_actions_adddup2(&actions.a, output.outFd, STDOUT_FILENO);
    if (output.errFd >= 0)
      posix_spawn_file_actions_adddup2(&actions.a, output.errFd, STDERR_FILENO);
  }
  // dup2 onto the same number would keep close-on-exec: a copy under another number first.
  int passCopy = -1;
  if (output.passFd >= 0) {
    passCopy = output.passFd == kPassedFd ? ::fcntl(output.passFd, F_DUPFD_CLOEXEC, kPassedFd + 1)
                                          : output.passFd;
    if (passCopy < 0)
      throw std::runtime_error(std::string("cannot pass a descriptor: ") + std::strerror(errno));
    posix_spawn_file_actions_adddup2(&actions.a, passCopy, kPassedFd);
  }
  std::vector<char*> args;
  for (const auto& a : argv) args.push_back(const_cast<char*>(a.c_str()));
  args.push_back(nullptr);
  std::vector<char*> envp;
  for (char** e = environ; *e != nullptr; ++e) {
    const std::string_view have(*e);
    bool replaced = false;  // by an entry of output.env of the same name
    for (const auto& mine : output.env)
      replaced =
          replaced || have.substr(0, have.find('=') + 1) == mine.substr(0, mine.find('=') + 1);
    if (!replaced) envp.push_back(*e);
  }
  for (const auto& e : output.env) envp.push_back(const_cast<char*>(e.c_str()));
  envp.push_back(nullptr);
  pid_t pid = 0;
  const int rc =
      program.empty()
          ? posix_spawnp(&pid, args[0], &actions.a, nullptr, args.data(), envp.data())
          : posix_spawn(&pid, program.c_str(), &actions.a, nullptr, args.data(), envp.data());
  if (passCopy >= 0 && passCopy != output.passFd) ::close(passCopy);
  if (rc != 0) {
    const std::string what = program.empty() ? argv[0] : program.string();
    throw std::runtime_error("cannot run '" + what + "': " + std::strerror(rc));
  }
  return pid;
}

int exitCodeOf(int waitStatus) {
  if (WIFEXITED(waitStatus)) return WEXITSTATUS(waitStatus);
  if (WIFSIGNALED(waitStatus)) return 128 + WTERMSIG(waitStatus);
  return -1;
}

int waitProcess(pid_t pid) {
  int status = 0;
  while (::waitpid(pid, &status, 0) < 0) {
    if (errno != EINTR) return -1;
  }
  return exitCodeOf(status);
}

Finished reapFinished() {
  int status = 0;
  const pid_t pid = ::waitpid(-1, &status, WNOHANG);
  if (pid <= 0) return {};
  return {pid, exitCodeOf(status)};
}

ProcessResult runProcess(const std::vector<std::string>& argv) {
  ProcessResult result;
  if (argv.empty()) return result;
  // Output goes to files rather than pipes: no deadlock when the child writes a lot.
  TempFile out, err;
  pid_t pid = 0;
  try {
    ChildOutput to;
    to.outFd = out.fd;
    to.errFd = err.fd;
    pid = startProcess(argv, to);
  } catch (const std::runtime_error& e) {
    result.err = e.what();  // e.g. a candidate interpreter that is not installed
    return result;
  }
  result.exitCode = waitProcess(pid);
  if (result.exitCode < 0) {
    result.err = std::string("waitpid failed: ") + std::strerror(errno);
    return result;
  }
  result.out = out.contents();
  result.err = err.contents();
  return result;
}

}  // namespace kerf::platform
