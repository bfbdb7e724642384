#include "kerf/io/python.hpp"

#include <fcntl.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <map>
#include <mutex>
#include <stdexcept>

extern char** environ;

namespace kerf::io {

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
    // process ends (a kill -9 while a child runs left kerf-proc-* behind).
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

}  // namespace

ProcessResult runProcess(const std::vector<std::string>& argv) {
  ProcessResult result;
  if (argv.empty()) return result;
  // Output goes to files rather than pipes: no deadlock when the child writes a lot.
  TempFile out, err;
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_adddup2(&actions, out.fd, STDOUT_FILENO);
  posix_spawn_file_actions_adddup2(&actions, err.fd, STDERR_FILENO);
  std::vector<char*> args;
  for (const auto& a : argv) args.push_back(const_cast<char*>(a.c_str()));
  args.push_back(nullptr);
  pid_t pid = 0;
  const int rc = posix_spawnp(&pid, args[0], &actions, nullptr, args.data(), environ);
  posix_spawn_file_actions_destroy(&actions);
  if (rc != 0) {
    result.err = "cannot run '" + argv[0] + "': " + std::strerror(rc);
    return result;
  }
  int status = 0;
  while (::waitpid(pid, &status, 0) < 0) {
    if (errno != EINTR) {
      result.err = std::string("waitpid failed: ") + std::strerror(errno);
      return result;
    }
  }
  if (WIFEXITED(status))
    result.exitCode = WEXITSTATUS(status);
  else if (WIFSIGNALED(status))
    result.exitCode = 128 + WTERMSIG(status);
  result.out = out.contents();
  result.err = err.contents();
  // posix_spawnp reports a missing program as exit code 127 from the child on glibc.
  return result;
}

std::string findPython(const std::vector<std::string>& modules) {
  static std::mutex mutex;
  static std::map<std::vector<std::string>, std::string> cache;
  std::lock_guard lock(mutex);
  if (auto it = cache.find(modules); it != cache.end()) return it->second;

  std::vector<std::string> candidates;
  if (const char* env = std::getenv("KERF_PYTHON"); env && *env) candidates.emplace_back(env);
  candidates.emplace_back("/usr/bin/python3");
  candidates.emplace_back("python3");
  std::string imports = "import sys";
  std::string names;
  for (const auto& m : modules) {
    imports += "; import " + m;
    names += (names.empty() ? "" : ", ") + m;
  }
  std::string tried;
  for (const auto& py : candidates) {
    if (py.find('/') != std::string::npos && !std::filesystem::exists(py)) continue;
    const ProcessResult r = runProcess({py, "-c", imports});
    if (r.exitCode == 0) {
      cache[modules] = py;
      return py;
    }
    std::string why = r.err;
    if (const auto pos = why.rfind('\n', why.size() > 1 ? why.size() - 2 : 0);
        pos != std::string::npos) {
      why = why.substr(pos + 1);  // the last line: the ImportError
    }
    while (!why.empty() && why.back() == '\n') why.pop_back();
    tried += "\n  " + py + ": " + (why.empty() ? "exit " + std::to_string(r.exitCode) : why);
  }
  throw std::runtime_error("no Python 3 interpreter imports [" + names + "]; tried:" + tried +
                           "\n(install the Debian packages, e.g. python3-matplotlib python3-vtk9,"
                           " or set KERF_PYTHON to an interpreter that has them)");
}

}  // namespace kerf::io
