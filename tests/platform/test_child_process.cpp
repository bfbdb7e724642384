// Child processes (src/kerf/platform/child_process.hpp): kerf's one way of starting them.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <csignal>
#include <filesystem>

#include "kerf/output/table.hpp"
#include "kerf/platform/child_process.hpp"

namespace fs = std::filesystem;
using namespace kerf;
using namespace kerf::platform;

namespace {

fs::path scratch(const char* name) {
  const fs::path p = fs::temp_directory_path() /
                     (std::string("kerf-proc-test-") + std::to_string(::getpid()) + "-" + name);
  fs::remove(p);
  return p;
}

TEST(Process, RunCapturesBothStreamsAndTheExitCode) {
  const ProcessResult r = runProcess({"/bin/sh", "-c", "echo out; echo err >&2; exit 3"});
  EXPECT_EQ(r.exitCode, 3);
  EXPECT_EQ(r.out, "out\n");
  EXPECT_EQ(r.err, "err\n");
}

TEST(Process, AMissingProgramIsReportedNotRun) {
  const ProcessResult r = runProcess({"kerf-no-such-program-here"});
  EXPECT_EQ(r.exitCode, -1);
  EXPECT_NE(r.err.find("kerf-no-such-program-here"), std::string::npos) << r.err;
  EXPECT_THROW(startProcess({"x"}, {}, "/nonexistent/kerf"), std::runtime_error);
}

TEST(Process, StartAppendsBothStreamsToTheLog) {
  // A sweep's case: started without waiting, its output appended to its log.
  const fs::path log = scratch("log");
  writeFileAtomic(log, "before\n");
  ChildOutput out;
  out.log = log;
  const pid_t pid = startProcess({"/bin/sh", "-c", "echo one; echo two >&2; exit 4"}, out);
  EXPECT_EQ(waitProcess(pid), 4);
  EXPECT_EQ(readFile(log), "before\none\ntwo\n");
  fs::remove(log);
}

TEST(Process, ProgramReplacesArgvZero) {
  // `kerf sweep` runs its own executable under the name "kerf" (as /proc/self/exe).
  const fs::path log = scratch("argv0");
  ChildOutput out;
  out.log = log;
  const pid_t pid = startProcess({"kerf-name", "-c", "echo $0"}, out, "/bin/sh");
  EXPECT_EQ(waitProcess(pid), 0);
  EXPECT_EQ(readFile(log), "kerf-name\n");
  fs::remove(log);
}

TEST(Process, ASignalIsReportedAsAShellDoes) {
  EXPECT_EQ(runProcess({"/bin/sh", "-c", "kill -TERM $$"}).exitCode, 128 + SIGTERM);
  // Reaping without blocking: the finished child is reported once, with its code.
  const pid_t pid = startProcess({"/bin/sh", "-c", "exit 7"});
  siginfo_t info{};
  ASSERT_EQ(::waitid(P_PID, static_cast<id_t>(pid), &info, WEXITED | WNOWAIT),
            0);  // ended, not reaped
  const Finished f = reapFinished();
  EXPECT_EQ(f.pid, pid);
  EXPECT_EQ(f.exitCode, 7);
  EXPECT_EQ(reapFinished().pid, 0);  // nothing left
}

}  // namespace
